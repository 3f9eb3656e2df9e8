"""The short form of the pythonfmu stress harness (bench/stress_pythonfmu.py): short
processes in every host pattern with glibc's heap checks on, one process under valgrind, and the
FMUs' Linux binary being the patched loader (fmu_support.loader)."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HARNESS = ROOT / "bench" / "stress_pythonfmu.py"
sys.path.insert(0, str(ROOT / "bench"))
import stress_pythonfmu as stress  # noqa: E402

FMUS = stress.FIVE


def _harness(tmp_path: Path, fmu_dir: Path, *args: str) -> tuple[subprocess.CompletedProcess, dict]:
    report = tmp_path / "stress.json"
    done = subprocess.run([sys.executable, str(HARNESS), "--fmus", str(fmu_dir), "--json", str(report),
                           *args], capture_output=True, text=True, timeout=600)
    assert report.is_file(), done.stdout + done.stderr
    return done, json.loads(report.read_text())


def test_every_pattern_without_abort_or_glibc_message(fmu_dir, native_fmu_dir, tmp_path):
    """40 processes, at least two per pattern (FMPy, with a native FMU beside, and the three
    hosts): none aborts, crashes or prints a glibc heap message under MALLOC_CHECK_=3 and
    MALLOC_PERTURB_."""
    assert native_fmu_dir == fmu_dir / "native"  # where the harness looks for the native FMU
    done, report = _harness(tmp_path, fmu_dir, "--processes", "40", "--steps", "200", "--jobs", "2")
    table = report["patterns"]
    assert set(table) == set(stress.PATTERNS)
    assert all(row["processes"] >= 2 for row in table.values()), table
    for name, row in table.items():
        assert row["aborts"] == 0 and row["crashes"] == 0 and row["glibc_messages"] == 0, (name, done.stdout)
    fmpy = [row for name, row in table.items() if stress.PATTERNS[name].host == "fmpy"]
    assert all(row["unavailable"] == 0 for row in fmpy)
    assert report["bad"] == [] and done.returncode == 0, done.stdout


@pytest.mark.skipif(shutil.which("valgrind") is None, reason="valgrind is not installed "
                    "(scripts/install-system-deps.sh installs it)")
def test_exit_with_live_instances_has_no_invalid_access_under_valgrind(fmu_dir, tmp_path):
    """The process exits with every instance alive (no fmi2FreeInstance): memcheck reports no
    invalid read, write or free. pythonfmu 0.7.0's stock loader gives one per FMU library here, in
    finalizePythonInterpreter at exit (see fmu_support/loader/pythonfmu-loader.patch)."""
    done, report = _harness(tmp_path, fmu_dir, "--valgrind", "--processes", "1", "--steps", "20",
                            "--patterns", "fmpy-1set-exit-mismatch")
    row = report["patterns"]["fmpy-1set-exit-mismatch"]
    assert row["processes"] == 1 and row["crashes"] == 0 and row["aborts"] == 0, done.stdout
    assert row["valgrind_errors"] == 0, done.stdout


def test_valgrind_log_parser_counts_the_stock_loaders_exit_error():
    """The harness's memcheck parser keeps a real invalid access and drops the loader's known
    false positive (a log excerpt as memcheck writes it for the stock loader)."""
    log = "\n".join([
        "==7== Invalid read of size 8",
        "==7==    at 0x4023C6C: strncmp (strcmp-sse2.S:160)",
        "==7==    by 0x4004BEE: is_dst (dl-load.c:216)",
        "==7== ",
        "==7== Invalid read of size 4",
        "==7==    at 0x9F60865: finalizePythonInterpreter (in /tmp/x/binaries/linux64/CtcController.so)",
        "==7==    by 0x4001129: _dl_call_fini (dl-call_fini.c:43)",
        "==7==  Address 0x663aef8 is 8 bytes inside a block of size 128 free'd",
        "==7== ",
    ])
    errors = stress.valgrind_errors(log)
    assert len(errors) == 1 and "finalizePythonInterpreter" in errors[0]


def test_fmus_carry_the_patched_loader(fmu_dir):
    """Every FMU's Linux binary is our shim, with the loader compiled from the patched sources (not
    pythonfmu's) beside it; the Windows binary stays pythonfmu's stock DLL."""
    from importlib import resources

    from fmu_support.loader import LIBRARY, SHIM, loader_library, supported

    if not supported()[0]:
        pytest.skip(supported()[1])
    patched = loader_library().read_bytes()
    shim = loader_library().with_name(SHIM).read_bytes()
    stock = resources.files("pythonfmu") / "resources" / "binaries"
    assert patched != (stock / "linux64" / "libpythonfmu-export.so").read_bytes()
    for name in FMUS:
        with zipfile.ZipFile(fmu_dir / f"{name}.fmu") as fmu:
            assert fmu.read(f"binaries/linux64/{name}.so") == shim, name
            assert fmu.read(f"binaries/linux64/{LIBRARY}") == patched, name
            assert fmu.read(f"binaries/win64/{name}.dll") == (stock / "win64" / "pythonfmu-export.dll").read_bytes()
