#!/usr/bin/env bash
# System packages needed by the third-party co-simulation hosts (`orthoglide host-run`):
#   libtbb12   Intel oneTBB runtime, linked by ecospy's native `ecos` / `proxyfmu` binaries.
# Idempotent and fast when everything is present (one dpkg query, no network). Installs with apt-get
# only when running as root on a Debian/Ubuntu system; otherwise prints what to install and exits 0,
# so that `make test` still runs (the ecos tests then skip and say why).
set -euo pipefail

PACKAGES=(libtbb12)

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
    echo "install-system-deps: missing ${missing[*]} and no apt-get here; install the oneTBB runtime" \
         "(libtbb.so.12) with your package manager to run the ecos host" >&2
    exit 0
fi

if [ "$(id -u)" -ne 0 ]; then
    echo "install-system-deps: missing ${missing[*]} (needed by the ecos host); as root run:" >&2
    echo "    apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends ${missing[*]}" >&2
    exit 0
fi

echo "install-system-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
