"""pythonfmu's native FMI loader compiled from pythonfmu's own sources with our fixes, and the shim
that lets a host that is not a Python process load it.

pythonfmu 0.7.0 packages every FMU with its prebuilt ``libpythonfmu-export.so``, whose exit path
writes into freed memory: a process that exits with an FMU library still loaded can abort with
glibc's "corrupted double-linked list". ``pythonfmu-loader.patch`` (beside this file) says what it
fixes and why. At build time :func:`loader_library` compiles the patched loader once and caches it;
:func:`install_loader` puts it in place of the stock Linux binary of an FMU that pythonfmu's
``FmuBuilder`` built (pythonfmu stays the packaging tool).

The loader calls the CPython API without linking libpython (a host whose Python is linked
statically would get a second interpreter), so only a Python process could load it. The FMU's
``binaries/linux64/<id>.so`` is therefore our shim (``pythonfmu_shim.c``, built by :mod:`.shim`),
which needs only the C runtime: at the first ``fmi2Instantiate`` it uses the Python already in the
process, or loads the libpython the FMU was built against and starts it, then loads the loader,
shipped beside it as ``libpythonfmu-export.so``. A C host, ecos or libcosim's C tools load the
FMUs with no ``LD_PRELOAD``. The Windows binary (``binaries/win64``) stays pythonfmu's stock DLL.

Where the sources come from: the pythonfmu 0.7.0 sdist carries no loader sources (only the compiled
library), the 0.6.9 sdist does, and the two loaders differ in one call, which the patch brings to
0.7.0's form. The sdist is fetched from PyPI with pip and checked against :data:`SDIST_SHA256`.

The compile needs ``g++`` (C++17), ``gcc``, ``patch`` and the Python headers of the interpreter that
builds (Debian: ``python3-dev`` for the system Python); ``scripts/install-system-deps.sh`` installs
them.
"""

from __future__ import annotations

import hashlib
import os
import platform
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import tempfile
import zipfile
from pathlib import Path

from . import shim
from ..errors import LoaderError

__all__ = ["LoaderError", "SDIST", "SDIST_SHA256", "PATCH", "SHIM", "loader_library", "install_loader",
           "loader_key", "supported", "fmi_headers", "build_shim", "cxx_compiler", "PREFIX_MAP"]

SDIST = "pythonfmu==0.6.9"
SDIST_FILE = "pythonfmu-0.6.9.tar.gz"
SDIST_SHA256 = "13eab981d3c86704ab19b35ebcee9347b2dcc378bbe8d0b43c9ae1fe35bc9fa7"
SOURCES_IN_SDIST = "pythonfmu-0.6.9/pythonfmu/pythonfmu-export/src"
PATCH = Path(__file__).with_name("pythonfmu-loader.patch")
LIBRARY = shim.LOADER_FILE
SHIM = "pythonfmu-shim.so"  # beside LIBRARY in the cache; in an FMU it is binaries/linux64/<id>.so
UNITS = ("pythonfmu/fmi2.cpp", "pythonfmu/PySlaveInstance.cpp")
# as pythonfmu's CMake build: C++17, the stable ABI, position-independent shared library
FLAGS = ("-std=c++17", "-O2", "-fPIC", "-shared", "-pthread", "-DPy_LIMITED_API", "-DNDEBUG")
# no build folder in a binary (the loader's sources are unpacked in a temporary one): both compiles
PREFIX_MAP = "-ffile-prefix-map={folder}=."


def supported() -> tuple[bool, str]:
    """(True, "") where the stock loader has the exit bug and ours is built: Linux; else the reason."""
    if sys.platform.startswith("linux"):
        return True, ""
    return False, (f"{platform.system()}: pythonfmu's stock loader is kept (the exit bug is Linux's: "
                   "static destructors before the library's destructor function)")


def _cache_root() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "orthoglide-fmi"


def cxx_compiler() -> str:
    """The C++ compiler of the loader (``$CXX``, g++ or c++); LoaderError when there is none."""
    for name in (os.environ.get("CXX", ""), "g++", "c++"):
        if name and shutil.which(name):
            return shutil.which(name)
    raise LoaderError("no C++ compiler (g++) found to build pythonfmu's patched loader; run "
                      "scripts/install-system-deps.sh as root or `apt-get install g++`")


def _c_compiler() -> str:
    compiler = shim.c_compiler()
    if compiler is None:
        raise LoaderError("no C compiler (gcc) found to build the pythonfmu FMUs' shim; run "
                          "scripts/install-system-deps.sh as root or `apt-get install gcc`")
    return compiler


def _python_include() -> Path:
    include = Path(sysconfig.get_paths()["include"])
    if not (include / "Python.h").is_file():
        raise LoaderError(f"Python.h not found in {include} (the headers of {sys.executable}); run "
                          "scripts/install-system-deps.sh as root or `apt-get install python3-dev`")
    return include


def loader_key() -> str:
    """Hash of what the compiled libraries depend on: sdist, patch, shim source and what it records,
    compilers, flags, Python ABI."""
    compiler = cxx_compiler()
    version = subprocess.run([compiler, "--version"], capture_output=True, text=True).stdout
    digest = hashlib.sha256()
    for part in (SDIST_SHA256, PATCH.read_text(), version, " ".join(FLAGS), PREFIX_MAP, str(_python_include()),
                 sysconfig.get_config_var("SOABI") or "", shim.SOURCE.read_text(), shim.compiler_version(),
                 " ".join(shim.FLAGS), repr(sorted(shim.shim_inputs().items()))):
        digest.update(part.encode())
        digest.update(b"\0")
    return digest.hexdigest()[:16]


def _run(what: str, command: list[str], cwd: Path | None = None) -> None:
    done = subprocess.run(command, cwd=cwd, capture_output=True, text=True, errors="replace")
    if done.returncode != 0:
        output = (done.stdout + done.stderr).strip()[-3000:]
        raise LoaderError(f"{what} failed (exit {done.returncode}): {' '.join(command)}\n{output}")


def _sdist(cache: Path) -> Path:
    """The pythonfmu sdist, downloaded once with pip and checked against its SHA-256."""
    path = cache / SDIST_FILE
    if not path.is_file():
        cache.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=cache) as tmp:
            _run(f"downloading the {SDIST} sdist", [sys.executable, "-m", "pip", "download", "--quiet",
                                                     "--no-deps", "--no-binary", ":all:", SDIST, "-d", tmp])
            os.replace(Path(tmp) / SDIST_FILE, path)
    found = hashlib.sha256(path.read_bytes()).hexdigest()
    if found != SDIST_SHA256:
        path.unlink()
        raise LoaderError(f"{SDIST_FILE} has SHA-256 {found}, expected {SDIST_SHA256}; removed, "
                          "build again to download it again")
    return path


def _patched_sources(sdist: Path, work: Path) -> Path:
    with tarfile.open(sdist) as archive:
        members = [m for m in archive.getmembers() if m.name.startswith(SOURCES_IN_SDIST + "/")]
        if not members:
            raise LoaderError(f"{sdist.name} has no {SOURCES_IN_SDIST}")
        safe = {"filter": "data"} if hasattr(tarfile, "data_filter") else {}  # Python >= 3.11.4
        archive.extractall(work, members=members, **safe)
    sources = work / SOURCES_IN_SDIST
    patch = shutil.which("patch")
    if patch is None:
        raise LoaderError("`patch` not found; run scripts/install-system-deps.sh as root or "
                          "`apt-get install patch`")
    _run(f"applying {PATCH.name}", [patch, "-p1", "--batch", "--forward", "-i", str(PATCH)], cwd=sources)
    return sources


def fmi_headers(sources: Path) -> Path:
    """The FMI 2.0 headers of the loader's sources (the shim is compiled against them too)."""
    return sources / "fmi"


def loader_library(progress=print) -> Path:
    """The patched ``libpythonfmu-export.so``, compiled on first use and cached under
    ``$XDG_CACHE_HOME/orthoglide-fmi/`` by :func:`loader_key`, with the shim (:data:`SHIM`) beside it."""
    ok, reason = supported()
    if not ok:
        raise LoaderError(reason)
    cache = _cache_root()
    target = cache / f"pythonfmu-loader-{loader_key()}" / LIBRARY
    if target.is_file():
        return target
    progress(f"compiling pythonfmu's loader from the {SDIST} sdist with {PATCH.name}")
    with tempfile.TemporaryDirectory(prefix="pythonfmu_loader_") as tmp:
        sources = _patched_sources(_sdist(cache), Path(tmp))
        built = Path(tmp) / LIBRARY
        _run("compiling the loader", [cxx_compiler(), *FLAGS, PREFIX_MAP.format(folder=sources), f"-I{sources}",
                                      f"-I{_python_include()}",
                                      *(str(sources / unit) for unit in UNITS), "-o", str(built)])
        shim.compile_shim(Path(tmp) / SHIM, _c_compiler(), fmi_headers(sources), _python_include(), _run)
        target.parent.mkdir(parents=True, exist_ok=True)
        for name in (SHIM, LIBRARY):  # the loader last: its presence means both are there
            staged = target.with_name(f".{name}.{os.getpid()}")
            shutil.copyfile(Path(tmp) / name, staged)
            os.replace(staged, target.with_name(name))
    return target


def build_shim(target: Path | str, **inputs) -> Path:
    """Compile the shim alone into ``target``, recording ``inputs`` instead of this interpreter's
    (:func:`.shim.shim_inputs`: ``executable``, ``libpython``, ``soname``), e.g. to try an FMU
    against a Python that lacks numpy or a libpython that is not there."""
    with tempfile.TemporaryDirectory(prefix="pythonfmu_shim_") as tmp:
        sources = _patched_sources(_sdist(_cache_root()), Path(tmp))
        return shim.compile_shim(Path(target), _c_compiler(), fmi_headers(sources), _python_include(), _run,
                                 **inputs)


def install_loader(fmu: Path | str, library: Path | str) -> int:
    """Replace the Linux binaries (``binaries/linux*/<id>.so``) of ``fmu`` by the shim beside
    ``library`` (:func:`loader_library`) and put ``library`` next to each as :data:`LIBRARY`;
    return how many were replaced. The other entries are copied unchanged."""
    fmu, library = Path(fmu), Path(library)
    data, shim_data = library.read_bytes(), library.with_name(SHIM).read_bytes()
    staged = fmu.with_name(f".{fmu.name}.loader")
    replaced = 0
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(staged, "w", zipfile.ZIP_DEFLATED) as target:
        for info in source.infolist():
            parts = info.filename.split("/")
            if len(parts) == 3 and parts[0] == "binaries" and parts[1].startswith("linux") \
                    and parts[2].endswith(".so"):
                if parts[2] == LIBRARY:  # an FMU that has ours already: written again below
                    continue
                target.writestr(info, shim_data)
                loader = zipfile.ZipInfo(f"binaries/{parts[1]}/{LIBRARY}", info.date_time)
                loader.external_attr, loader.compress_type = info.external_attr, zipfile.ZIP_DEFLATED
                target.writestr(loader, data)
                replaced += 1
            else:
                target.writestr(info, source.read(info))
    os.replace(staged, fmu)
    return replaced
