"""Compile a native FMU's ``sources/`` folder into its platform binaries.

One compiler line, documented in every FMU's ``sources/README.txt``; all C files of ``sources/``
are compiled together (flat folder, ``-I.``):

    cc -std=c99 -O2 -fPIC -shared -fvisibility=hidden -ffp-contract=off -I. -o <id>.so *.c -lm

``-fvisibility=hidden`` exports only the ``fmi2*`` functions (FMI2_Export marks them visible);
``-ffp-contract=off`` forbids fused multiply-adds, so the binary computes the same doubles as the
Python flavour. Every compile of the project adds :data:`WARNINGS` (``-Wall -Wextra -Wpedantic
-Werror``). This line is the user's own rebuild with their system compiler (and
:func:`compile_linux64` the tests' builds with it); the shipped binaries are compiled for every
platform by :mod:`native_fmus.platforms` (zig for linux and darwin, mingw-w64 for Windows).
"""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path
from typing import Sequence
from .errors import CompileError

__all__ = ["CompileError", "COMMON_FLAGS", "WARNINGS", "compile_linux64", "MINGW",
           "compiler_line", "find_c_compiler"]

COMMON_FLAGS = ("-std=c99", "-O2", "-ffp-contract=off")
WARNINGS = ("-Wall", "-Wextra", "-Wpedantic", "-Werror")
MINGW = "x86_64-w64-mingw32-gcc"


def find_c_compiler() -> str | None:
    """The system C compiler (``$CC``, cc, gcc or clang), or None."""
    import os

    for name in (os.environ.get("CC"), "cc", "gcc", "clang"):
        if name and shutil.which(name):
            return name
    return None


def compiler_line(model_identifier: str) -> str:
    """The documented line that rebuilds the linux64 binary from ``sources/``."""
    return (f"cc {' '.join(COMMON_FLAGS)} -fPIC -shared -fvisibility=hidden -I. "
            f"-o {model_identifier}.so *.c -lm")


def _run(command: Sequence[str], cwd: Path) -> None:
    result = subprocess.run(list(command), cwd=cwd, capture_output=True, text=True)
    if result.returncode != 0:
        raise CompileError(f"{' '.join(command)} failed (exit {result.returncode}):\n{result.stdout}{result.stderr}")


def _c_files(sources: Path) -> list[str]:
    return sorted(p.name for p in sources.glob("*.c"))


def compile_linux64(sources: Path, output: Path, extra_flags: Sequence[str] = ()) -> Path:
    """Compile every ``*.c`` of ``sources`` into the shared library ``output``."""
    cc = find_c_compiler()
    if cc is None:
        raise CompileError("no C compiler found (cc, gcc or clang; scripts/install-system-deps.sh installs gcc)")
    output.parent.mkdir(parents=True, exist_ok=True)
    _run([cc, *COMMON_FLAGS, *WARNINGS, "-fPIC", "-shared", "-fvisibility=hidden", *extra_flags, "-I.",
          "-o", str(output.resolve()), *_c_files(sources), "-lm"], cwd=sources)
    return output
