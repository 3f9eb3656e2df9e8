"""The helpers several test files of tests/native share, defined once: the twin comparisons (a
native FMU against its pythonfmu twin), and the unzipping, zipping and C hosts of the FMI layer,
platform and rebuild tests. Driving one FMU with inputs is native_loop.py's."""

from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description

from native_fmus.compiler import find_c_compiler

#: Sanitizer flags of the C hosts and the libraries they load (address and undefined behaviour)
SANITIZE = ["-fsanitize=address,undefined", "-fno-sanitize-recover=all", "-fno-omit-frame-pointer", "-g"]


# -- twins ---------------------------------------------------------------------------------------
def twins(name: str, fmu_dir: Path, native_fmu_dir: Path) -> tuple[Path, Path]:
    """(pythonfmu FMU, native FMU) of the model ``name``."""
    return fmu_dir / f"{name}.fmu", native_fmu_dir / f"{name}.fmu"


def relative_difference(a, b) -> float:
    """Largest |a - b| / |b| over two arrays (|a - b| where b = 0)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    scale = np.where(b == 0.0, 1.0, np.abs(b))
    return float(np.max(np.abs(a - b) / scale))


def errors(log) -> list[str]:
    """The ERROR lines of an FMU log (FmuComponent.log, FmuError.log)."""
    return [line for line in log if line.startswith("[ERROR]")]


def _dependencies(md) -> list[tuple[str, list[str] | None]]:
    return [(o.variable.name, None if o.dependencies is None else [d.name for d in o.dependencies])
            for o in md.outputs]


def assert_same_interface(python_fmu: Path, native_fmu: Path) -> list[tuple[str, list[str] | None]]:
    """The native FMU declares the twin's variables (every attribute), outputs and their
    dependencies, a fixed communication step and the twin's default step size; returns the
    (output, names of the inputs it depends on) of the native FMU."""
    python, native = (read_model_description(str(p)) for p in (python_fmu, native_fmu))
    fields = ("name", "valueReference", "type", "causality", "variability", "initial", "start", "min", "max",
              "unit", "description")
    assert [[getattr(v, f) for f in fields] for v in native.modelVariables] == \
           [[getattr(v, f) for f in fields] for v in python.modelVariables]
    assert _dependencies(native) == _dependencies(python)
    assert native.coSimulation.canHandleVariableCommunicationStepSize is False
    assert native.defaultExperiment.stepSize == python.defaultExperiment.stepSize
    return _dependencies(native)


# -- archives ------------------------------------------------------------------------------------
def unzip(fmu: Path, folder: Path) -> Path:
    """Extract the whole FMU into ``folder``; returns it."""
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(folder)
    return folder


def zip_folder(folder: Path, fmu: Path) -> Path:
    """Zip an unzipped FMU ``folder`` into ``fmu``; returns it."""
    with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in sorted(folder.rglob("*")):
            if path.is_file():
                archive.write(path, path.relative_to(folder).as_posix())
    return fmu


# -- C hosts -------------------------------------------------------------------------------------
def compile_host(source: Path, out: Path, flags=()) -> Path:
    """Compile the C host ``source`` (fmu_host.c, fmi3_host.c) against FMPy's FMI headers."""
    import fmpy

    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Werror", *flags, f"-I{headers}", "-o",
                    str(out), str(source), "-ldl", "-lm"], check=True, capture_output=True, text=True)
    return out


def run_host(host: Path, *args) -> subprocess.CompletedProcess:
    """Run a (sanitized) C host with ``args``; leaks are reported, not aborted on."""
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0", UBSAN_OPTIONS="print_stacktrace=1")
    return subprocess.run([str(host), *map(str, args)], capture_output=True, text=True, timeout=120, env=env)


def value_reference(md, name: str) -> int:
    """Value reference of the variable ``name`` in FMPy's model description ``md``."""
    return next(v.valueReference for v in md.modelVariables if v.name == name)


def find_wine() -> str | None:
    """The wine64 loader, if installed."""
    return shutil.which("wine64") or next((p for p in ("/usr/lib/wine/wine64",) if os.access(p, os.X_OK)), None)
