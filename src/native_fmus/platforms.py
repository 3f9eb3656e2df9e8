"""The platforms a native FMU ships binaries for, and the pinned toolchain that builds them.

Linux and darwin binaries are compiled by zig's C compiler (clang with its own libc stubs), from
PyPI's ``ziglang`` pinned in pyproject.toml, so ``orthoglide build`` installs its toolchain with the
Python packages. ``-target x86_64-linux-gnu.2.17`` links against glibc 2.17's symbol versions: the
binary loads on every distribution with glibc >= 2.17 (the manylinux2014 rule; RHEL 7 and newer).
The Windows DLLs stay with mingw-w64 (Debian's ``gcc-mingw-w64-x86-64``): they import only
KERNEL32.dll and msvcrt.dll, which every Windows has.

FMI 2.0 names no folder for aarch64 binaries (its ``darwin64`` is an x86-64 Mac only): the FMI 2.0
FMUs ship ``linux64`` and ``win64``; an aarch64 user takes the FMI 3.0 build, or rebuilds from
``sources/``. FMI 3.0 FMUs ship every target of :data:`FMI3_TARGETS`; the darwin binaries are
built and checked (Mach-O architecture, exported symbols) but were never run.

No build path or time goes into a binary (:mod:`native_fmus.reproducible`): every compile runs in
``sources/`` on relative file names with ``-ffile-prefix-map=<sources>=.``; mingw-w64's ld writes no
time stamp into the PE header (``-Wl,--no-insert-timestamp``) and is given the DLL's bare name as
output, since its automatic image base is a hash of that name (the DLL is then moved into place).
So the documented mingw-w64 and zig lines of ``sources/README.txt``, run in ``sources/``, rebuild
the shipped binaries byte for byte. :func:`toolchain_versions` goes into the manifests.

Every target is built, or the build fails: ``orthoglide build`` never packs a platform folder it
did not compile. The one exception is chosen before anything is compiled: without mingw-w64 every
FMU of the build goes without its Windows folder (``"win64": false`` in the manifest).
"""

from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from .compiler import COMMON_FLAGS, MINGW, WARNINGS, CompileError
from .reproducible import tool_versions, zlib_version

__all__ = ["Target", "ZIG_VERSION", "GLIBC_FLOOR", "C_RUNTIME", "FMI2_TARGETS", "FMI3_TARGETS", "zig_cc",
           "compile_target", "rebuild_line", "toolchain_versions",
           "binaries_section", "MACOS_FLOOR", "NEVER_RUN"]

ZIG_VERSION = "0.17.1"  # the ziglang pin of pyproject.toml (one compiler, so one set of doubles)
GLIBC_FLOOR = "2.17"
MACOS_FLOOR = "11.0"  # the oldest macOS the darwin binaries declare (zig's own default is its newest)
NEVER_RUN = "built, never run"  # no Mac here: compiled and inspected only
# the C runtime a linux binary may need (manylinux2014's libc part); nothing else is allowed
C_RUNTIME = frozenset({"libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1"})
_SHARED = ("-fPIC", "-shared", "-fvisibility=hidden")  # visibility: only FMIx_Export functions leave
# -s: no debug sections (zig keeps them otherwise); darwin: the library's id is its own name, not
# the build folder's path
_ZIG_EXTRA = ("-s",)
_MINGW_EXTRA = ("-Wl,--no-insert-timestamp",)  # a PE header holds the link time otherwise


@dataclass(frozen=True)
class Target:
    """One binary folder of an FMU: ``binaries/<folder>/<id><suffix>``, compiled by ``toolchain``
    ("zig" with ``-target triple``, or "mingw"); ``run_here`` says how the tests run it."""

    folder: str
    toolchain: str
    triple: str
    suffix: str
    run_here: str

    @property
    def windows(self) -> bool:
        return self.toolchain == "mingw"


_LINUX_X86 = f"x86_64-linux-gnu.{GLIBC_FLOOR}"
FMI2_TARGETS = (
    Target("linux64", "zig", _LINUX_X86, ".so", "FMPy, ecos, libcosim, C hosts"),
    Target("win64", "mingw", MINGW, ".dll", "wine64, a win64 C host"),
)
FMI3_TARGETS = (
    Target("x86_64-linux", "zig", _LINUX_X86, ".so", "FMPy, C hosts"),
    Target("aarch64-linux", "zig", f"aarch64-linux-gnu.{GLIBC_FLOOR}", ".so", "qemu-aarch64, an aarch64 C host"),
    Target("x86_64-windows", "mingw", MINGW, ".dll", "wine64, a win64 C host"),
    Target("x86_64-darwin", "zig", f"x86_64-macos.{MACOS_FLOOR}", ".dylib", NEVER_RUN),
    Target("aarch64-darwin", "zig", f"aarch64-macos.{MACOS_FLOOR}", ".dylib", NEVER_RUN),
)


def zig_cc() -> list[str]:
    """The command of zig's C compiler (this interpreter's ``ziglang``); CompileError naming the
    package and its install command when it is missing or not the pinned version."""
    from importlib import metadata

    install = f"install it with `{sys.executable} -m pip install ziglang=={ZIG_VERSION}` (or `make venv`)"
    if importlib.util.find_spec("ziglang") is None:
        raise CompileError(f"the zig C compiler is missing (PyPI package ziglang=={ZIG_VERSION}, pinned in "
                           f"pyproject.toml): {install}")
    installed = metadata.version("ziglang")
    if installed != ZIG_VERSION:
        raise CompileError(f"ziglang {installed} is installed, the native FMUs are built with ziglang=={ZIG_VERSION} "
                           f"(pinned in pyproject.toml: another compiler may change a last bit): {install}")
    return [sys.executable, "-m", "ziglang", "cc"]


def _zig_flags(target: Target, model_identifier: str) -> tuple[str, ...]:
    if target.suffix == ".dylib":
        return (*_ZIG_EXTRA, f"-Wl,-install_name,@rpath/{model_identifier}.dylib")
    return _ZIG_EXTRA


def _command(target: Target, output: str, c_files: Sequence[str], sources: Path) -> list[str]:
    prefix_map = f"-ffile-prefix-map={sources}=."  # no build folder in a binary
    if target.windows:
        return [MINGW, *COMMON_FLAGS, *WARNINGS, "-shared", "-static-libgcc", *_MINGW_EXTRA, prefix_map, "-I.",
                "-o", output, *c_files]
    return [*zig_cc(), "-target", target.triple, *COMMON_FLAGS, *WARNINGS, *_SHARED,
            *_zig_flags(target, Path(output).stem), prefix_map, "-I.", "-o", output, *c_files, "-lm"]


def compile_target(target: Target, sources: Path, output: Path) -> Path:
    """Compile every ``*.c`` of ``sources`` into ``output`` for ``target``; CompileError on failure.

    mingw-w64 writes the DLL under its bare name into ``sources`` (its image base is a hash of the
    output name: the same name, the same bytes), which is then moved to ``output``.
    """
    c_files = sorted(p.name for p in sources.glob("*.c"))
    output.parent.mkdir(parents=True, exist_ok=True)
    sources = sources.resolve()
    written = sources / output.name if target.windows else output.resolve()
    command = _command(target, output.name if target.windows else str(written), c_files, sources)
    try:
        done = subprocess.run(command, cwd=sources, capture_output=True, text=True)
    except FileNotFoundError:
        raise CompileError(f"{command[0]} is missing: install gcc-mingw-w64-x86-64 "
                           "(apt-get install gcc-mingw-w64-x86-64, or scripts/install-system-deps.sh)") from None
    if done.returncode != 0:
        raise CompileError(f"{target.folder}: {' '.join(command)} failed (exit {done.returncode}):\n"
                           f"{done.stdout}{done.stderr}")
    if written != output.resolve():
        os.replace(written, output)
    return output


def rebuild_line(target: Target, model_identifier: str) -> str:
    """The line of ``sources/README.txt`` that builds ``target``'s binary from ``sources/``."""
    output = f"{model_identifier}{target.suffix}"
    if target.windows:
        return f"{MINGW} {' '.join(COMMON_FLAGS)} -shared -static-libgcc {' '.join(_MINGW_EXTRA)} -I. -o {output} *.c"
    return (f"python3 -m ziglang cc -target {target.triple} {' '.join(COMMON_FLAGS)} {' '.join(_SHARED)} "
            f"{' '.join(_zig_flags(target, model_identifier))} -I. -o {output} *.c -lm")


def binaries_section(targets: Sequence[Target], model_identifier: str) -> str:
    """The part of ``sources/README.txt`` that says how each shipped binary was built."""
    darwin = any(t.suffix == ".dylib" for t in targets)
    lines = ["The shipped binaries were built by `orthoglide build` from this folder with these lines",
             "(plus -Wall -Wextra -Wpedantic -Werror and -ffile-prefix-map=<this folder>=.; the same",
             f"compilers give the same bytes), by zig {ZIG_VERSION} (`pip install ziglang=={ZIG_VERSION}`)",
             f"and mingw-w64; the linux ones need glibc >= {GLIBC_FLOOR} and the C runtime only"
             + (f", the\ndarwin ones macOS >= {MACOS_FLOOR}:" if darwin else ":"), ""]
    for target in targets:
        never_run = f"   ({NEVER_RUN})" if target.run_here == NEVER_RUN else ""
        lines += [f"  binaries/{target.folder}/{model_identifier}{target.suffix}{never_run}",
                  f"    {rebuild_line(target, model_identifier)}"]
    return "\n".join(lines) + "\n"


def toolchain_versions(win64: bool = True) -> dict[str, str]:
    """The versions of the compilers that make the native binaries (zig, and mingw-w64's gcc and ld
    when ``win64``) and of the zlib that zips them, for the manifests and the FMUs' tokens
    (:func:`native_fmus.reproducible.tool_versions`)."""
    commands = {"zig": [sys.executable, "-m", "ziglang", "version"]}
    if win64:
        commands.update({"mingw-w64 gcc": [MINGW, "--version"],
                         "mingw-w64 ld": [MINGW.replace("-gcc", "-ld"), "--version"]})
    return {**tool_versions(commands), "zlib": zlib_version()}
