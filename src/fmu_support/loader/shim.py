"""The library a host opens in our pythonfmu FMUs on Linux (``binaries/linux64/<id>.so``):
``pythonfmu_shim.c`` (beside this file), which makes the Python C API available and then loads
pythonfmu's patched loader, shipped beside it as ``libpythonfmu-export.so``.

Why a separate library: the loader refers to Python's data objects (``Py_None``, the type
objects), which the dynamic linker must find when it maps the library; in a host that is not a
Python process they are not there, and dlopen fails (``undefined symbol: _Py_NoneStruct``) before
anything could load libpython. The shim needs only the C runtime. It records, at build time, the
libpython of the building interpreter (path and soname) and that interpreter's executable (its
virtual environment gives the FMUs' numpy and scipy); the C file says what it does with them.

The compile needs a C compiler (``$CC``, ``gcc`` or ``cc``) and the Python headers, as the loader's.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

__all__ = ["SOURCE", "LOADER_FILE", "FLAGS", "build_libpython", "c_compiler", "compile_shim", "shim_inputs"]

SOURCE = Path(__file__).with_name("pythonfmu_shim.c")
LOADER_FILE = "libpythonfmu-export.so"  # the loader's name beside the shim (LOADER_FILE in the C file)
FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-pthread", "-Wall", "-Wextra", "-Wpedantic", "-Werror")


def build_libpython() -> tuple[str, str]:
    """(path, soname) of this interpreter's shared libpython (``sysconfig`` LIBDIR and INSTSONAME or
    LDLIBRARY); the path is "" when no such file exists (a Python without a shared library: the FMUs
    then load only in a Python process or where the soname is found)."""
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    names = [n for n in (sysconfig.get_config_var(k) for k in ("INSTSONAME", "LDLIBRARY"))
             if n and ".so" in n]
    soname = names[0] if names else f"libpython{sys.version_info.major}.{sys.version_info.minor}.so.1.0"
    for name in names:
        if (Path(libdir) / name).is_file():
            return str(Path(libdir) / name), soname
    return "", soname


def c_compiler() -> str | None:
    for name in (os.environ.get("CC", ""), "gcc", "cc"):
        if name and shutil.which(name):
            return shutil.which(name)
    return None


def _c_string(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def shim_inputs(executable: str | None = None, libpython: str | None = None, soname: str | None = None
                ) -> dict[str, str]:
    """What a shim records: the Python executable, libpython's path and soname (defaults: this
    interpreter's)."""
    path, default_soname = build_libpython()
    return {"SHIM_PYTHON_EXECUTABLE": sys.executable if executable is None else executable,
            "SHIM_LIBPYTHON": path if libpython is None else libpython,
            "SHIM_LIBPYTHON_SONAME": default_soname if soname is None else soname}


def compile_shim(target: Path, compiler: str, fmi_headers: Path, python_include: Path, run, **inputs) -> Path:
    """Compile the shim into ``target`` with ``compiler`` (:func:`c_compiler`) and ``inputs``
    (:func:`shim_inputs`'s keywords); ``run(what, command)`` runs it and raises the caller's error
    on a failure."""
    defines = [f"-D{name}={_c_string(value)}" for name, value in shim_inputs(**inputs).items()]
    run("compiling the pythonfmu shim", [compiler, *FLAGS, f"-ffile-prefix-map={SOURCE.parent}=.",
                                         f"-ffile-prefix-map={fmi_headers}=fmi", "-isystem", str(python_include),
                                         f"-I{fmi_headers}", *defines, str(SOURCE), "-o", str(target), "-ldl"])
    return target


def compiler_version() -> str:
    compiler = c_compiler()
    if compiler is None:
        return ""
    return subprocess.run([compiler, "--version"], capture_output=True, text=True).stdout
