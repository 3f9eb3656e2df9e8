"""The helpers the test folders of tests/native share, defined once: the twin comparisons (a native
FMU against its pythonfmu twin), the hostile rst_file values, the unzipping and zipping of FMUs, the
C test hosts of hosts/ (and their builds for linux and, under wine64, for win64), and the PE reader
of the platform checks.
Driving one FMU with inputs is native_loop.py's."""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import tempfile
import zipfile
from pathlib import Path

import numpy as np
from fmpy import read_model_description

from native_fmus.compiler import MINGW, find_c_compiler

#: The C test hosts: fmu_host.c (FMI 2.0), fmi3_host.c (FMI 3.0), thread_host.c (two threads under
#: ThreadSanitizer) and fmi3_loop_host.c (the FMI 3.0 closed loop, for x86_64 and aarch64)
HOSTS = Path(__file__).resolve().parent / "hosts"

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


def row_difference(rows_a, rows_b) -> float:
    """Largest |a - b| / max(|a|, |b|) cell by cell over two tables of samples (0 where both are 0)."""
    return max(abs(a - b) / max(abs(a), abs(b), 1e-300) for ra, rb in zip(rows_a, rows_b) for a, b in zip(ra, rb))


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


# -- hostile rst_file values ------------------------------------------------------------------------
def hostile_rst_files(folder: Path) -> dict:
    """{name: rst_file value} a hostile user could give a controller, made in ``folder``: deep
    nesting, a number out of range, NaN, a bad escape, a truncated object, a long key, 5 MB, binary,
    a FIFO (opening it would block: refused as "not a file" before that), a folder and /dev/zero."""
    from orthoglide_control.designs import design

    valid = design("ctc").to_json()
    files = {"deep": '{"x": ' + "[" * 100000 + "]" * 100000 + "}", "huge_number": valid.replace('"Te": 0.0025', '"Te": 1e999'),
             "nan_literal": '{"R": [NaN], "S": [1.0], "T": [1.0], "Te": 0.0025}', "bad_escape": '{"R\\u12": [1.0]}',
             "unterminated": '{"R": [1.0', "long_key": '{"' + "k" * 100000 + '": 1}', "too_large": " " * (5 << 20) + valid}
    paths = {}
    for name, text in files.items():
        paths[name] = folder / f"{name}.json"
        paths[name].write_text(text)
    paths["binary"] = folder / "binary.json"
    paths["binary"].write_bytes(b'{"R": [1.0]\x00\xff\xfe}')
    paths["fifo"] = folder / "fifo.json"
    os.mkfifo(paths["fifo"])
    return {**paths, "folder": folder, "dev_zero": "/dev/zero"}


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
def fmi_headers() -> Path:
    """FMPy's copy of the standard FMI 2.0 and 3.0 headers, which the C hosts include."""
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def compile_host(source: Path, out: Path, flags=()) -> Path:
    """Compile the C host ``source`` (HOSTS / "fmu_host.c", HOSTS / "fmi3_host.c") for this machine."""
    # FMPy's copy of the FMI headers as system headers: clang's -Wpedantic flags their () prototypes
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", *flags,
                    "-isystem", str(fmi_headers()), "-o", str(out), str(source), "-ldl", "-lm"],
                   check=True, capture_output=True, text=True)
    return out


def compile_win64_host(source: Path, exe: Path) -> Path:
    """Cross-compile the C host ``source`` into the win64 console program ``exe`` with mingw-w64."""
    subprocess.run([MINGW, "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                    "-isystem", str(fmi_headers()), "-o", str(exe), str(source)], check=True, capture_output=True,
                   text=True)
    return exe


def run_host(host: Path, *args) -> subprocess.CompletedProcess:
    """Run a (sanitized) C host with ``args``; leaks are reported, not aborted on."""
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0", UBSAN_OPTIONS="print_stacktrace=1")
    return subprocess.run([str(host), *map(str, args)], capture_output=True, text=True, timeout=120, env=env)


def host_rows(stdout: str) -> list[list[float]]:
    """The samples a C host's ``run`` mode printed, one row per communication point (wine's \\r dropped)."""
    return [list(map(float, line.split())) for line in stdout.replace("\r", "").splitlines()]


def run_misuse(host: Path, *args) -> tuple[dict[str, str], list[str]]:
    """({case: status}, logged lines) of a sanitized C host's ``misuse`` mode; fails on a crash or on
    a sanitizer report."""
    result = run_host(host, "misuse", *args)
    assert result.returncode == 0, result.stderr
    assert "Sanitizer" not in result.stderr and "runtime error" not in result.stderr, result.stderr
    statuses, log = {}, []
    for line in result.stdout.splitlines():
        if line.startswith("log "):
            log.append(line)
        else:
            name, value = line.rsplit(" ", 1)
            statuses[name] = value
    return statuses, log


def value_reference(md, name: str) -> int:
    """Value reference of the variable ``name`` in FMPy's model description ``md``."""
    return next(v.valueReference for v in md.modelVariables if v.name == name)


def find_wine() -> str | None:
    """The wine64 loader, if installed."""
    return shutil.which("wine64") or next((p for p in ("/usr/lib/wine/wine64",) if os.access(p, os.X_OK)), None)


def run_under_wine(wine: str, exe: Path, *args) -> subprocess.CompletedProcess:
    """Run the win64 program ``exe`` with ``args`` under the wine64 loader ``wine``: one wine prefix
    per user in the temporary folder (set up once, seconds), no wine debug output."""
    prefix = Path(tempfile.gettempdir()) / f"orthoglide-wine-{os.getuid()}"
    env = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all")
    return subprocess.run([wine, str(exe), *map(str, args)], capture_output=True, text=True, env=env, timeout=300)


def windows_path(path: Path) -> str:
    """``path`` as wine's Z: drive names it."""
    return "Z:" + str(path).replace("/", "\\")


# -- binaries ------------------------------------------------------------------------------------
def fmi3_functions() -> set[str]:
    """Every function fmi3Functions.h declares (FMPy's copy of the standard header)."""
    header = (fmi_headers() / "fmi3Functions.h").read_text()
    return set(re.findall(r"^FMI3_Export fmi3\w+TYPE\s+(fmi3\w+);", header, flags=re.M))


def _pe(path: Path):
    """(data, machine, optional-header offset, rva -> file offset) of a PE32+ file."""
    data = path.read_bytes()
    pe = struct.unpack_from("<I", data, 0x3C)[0]
    assert data[pe:pe + 4] == b"PE\0\0", f"{path} is not a PE file"
    machine, sections, _, _, _, optional_size, _ = struct.unpack_from("<HHIIIHH", data, pe + 4)
    optional = pe + 24
    assert struct.unpack_from("<H", data, optional)[0] == 0x20B, "not PE32+ (64-bit)"
    table = [struct.unpack_from("<8sIIII", data, optional + optional_size + 40 * i) for i in range(sections)]

    def offset(rva: int) -> int:
        for _, size, address, raw_size, raw in table:
            if address <= rva < address + max(size, raw_size):
                return rva - address + raw
        raise ValueError(f"RVA {rva:#x} in no section")

    return data, machine, optional, offset


def pe_exports(path: Path) -> tuple[int, set[str]]:
    """(machine, exported names) of a PE DLL, read from its export directory."""
    data, machine, optional, offset = _pe(path)
    directory = offset(struct.unpack_from("<I", data, optional + 112)[0])
    count = struct.unpack_from("<I", data, directory + 24)[0]  # NumberOfNames
    names_rva = struct.unpack_from("<I", data, directory + 32)[0]  # AddressOfNames
    names = set()
    for i in range(count):
        name = offset(struct.unpack_from("<I", data, offset(names_rva) + 4 * i)[0])
        names.add(data[name:data.index(b"\0", name)].decode())
    return machine, names


def pe_imports(path: Path) -> set[str]:
    """Names of the DLLs a PE file imports (its import directory)."""
    data, _, optional, offset = _pe(path)
    entry, names = offset(struct.unpack_from("<I", data, optional + 120)[0]), set()
    while True:
        lookup, _, _, name_rva, thunk = struct.unpack_from("<IIIII", data, entry)
        if not (lookup or name_rva or thunk):
            return names
        name = offset(name_rva)
        names.add(data[name:data.index(b"\0", name)].decode())
        entry += 20
