#!/usr/bin/env bash
# System packages of the project:
#   libtbb12              Intel oneTBB runtime, linked by ecospy's native `ecos` / `proxyfmu` binaries
#                         (third-party co-simulation hosts, `orthoglide host-run`).
#   unzip                 ecos unpacks every SSP and FMU by running `unzip` (docs/hosts/ecos.md).
#   gcc, libc6-dev        the C compiler of the native FMUs (src/native_fmus, native/).
#   cmake                 FMPy's rebuild of an FMU from its sources (fmpy.build, tests/native/builds).
#   gcc-mingw-w64-x86-64  mingw-w64 cross compiler of the native FMUs' win64 DLLs.
#   wine64                runs the win64 test host that checks those DLLs (tests/native/platforms).
#   g++, patch            `orthoglide build` compiles pythonfmu's FMI loader from its sdist with our
#                         fixes (src/fmu_support/loader/).
#   python3-dev           the Python headers of that compile, only when the interpreter that builds
#                         ($PYTHON, default python3) has none (a pyenv or python.org build has its own).
#   valgrind              memcheck in the pythonfmu stress test (tests/fmus/test_stress_pythonfmu.py).
#   qemu-user             qemu-aarch64 runs the aarch64-linux binaries of the FMI 3.0 FMUs in a small
#   libc6-arm64-cross     aarch64 C host (tests/native/platforms/test_aarch64.py); the cross libc is
#                         that host's glibc (qemu-aarch64 -L /usr/aarch64-linux-gnu).
#   diffoscope-minimal    says what differs when two builds of one commit give different FMU bytes
#                         (tests/native/builds/test_reproducible_bytes.py, docs/design.md).
# Idempotent and fast when everything is present (one dpkg query, no network). Installs with apt-get
# only when running as root on a Debian/Ubuntu system; otherwise prints what to install and exits 0,
# so that `make test` still runs (the ecos tests then skip and say why).
set -euo pipefail

PACKAGES=(libtbb12 unzip gcc libc6-dev cmake gcc-mingw-w64-x86-64 wine64 g++ patch valgrind qemu-user
          libc6-arm64-cross diffoscope-minimal)
if ! "${PYTHON:-python3}" -c 'import os, sys, sysconfig
sys.exit(not os.path.isfile(os.path.join(sysconfig.get_paths()["include"], "Python.h")))' 2>/dev/null; then
    PACKAGES+=(python3-dev)
fi

missing=()
for pkg in "${PACKAGES[@]}"; do
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
        missing+=("$pkg")
    fi
done

if [ "${#missing[@]}" -eq 0 ]; then
    exit 0
fi

if ! command -v apt-get >/dev/null 2>&1; then
    echo "install-system-deps: missing ${missing[*]} and no apt-get here; install them (oneTBB runtime" \
         "libtbb.so.12 for the ecos host, a C compiler, mingw-w64 and wine64 for the native FMUs," \
         "g++, patch and the Python headers for the pythonfmu loader, valgrind, qemu-user and an aarch64" \
         "glibc for the aarch64 test host) with your package manager" >&2
    exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
    echo "install-system-deps: missing ${missing[*]} (ecos host, native FMUs, pythonfmu loader); as root run:" >&2
    echo "    apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 0
fi

echo "install-system-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
