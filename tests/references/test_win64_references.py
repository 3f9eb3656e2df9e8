"""The win64 DLLs of the native FMI 2.0 FMUs under wine64 against the committed references: a win64
console host (tests/native/hosts/fmu_host.c, cross-compiled with mingw-w64) runs each model's
DefaultExperiment (400 steps of 2.5 ms, inputs at their start values). The trajectory and the
controller give their references bit for bit; the plant within the tolerance references/README.md
states for another C runtime (rtol 1e-12, atol 1e-15: its rest state leaves rounding residues of
about 1e-18 that the two runtimes round differently)."""

from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description

from native_fmus.compiler import MINGW
from native_helpers import HOSTS, compile_win64_host, find_wine, run_under_wine, windows_path
from orthoglide.references import REFERENCES_ROOT

HOST = HOSTS / "fmu_host.c"
WINE = find_wine()
TOLERANCE = {"OrthoglidePlant": (1e-12, 1e-15)}  # (rtol, atol); the others: bit for bit


@pytest.fixture(scope="module")
def host(tmp_path_factory) -> Path:
    if WINE is None or shutil.which(MINGW) is None:  # scripts/install-system-deps.sh installs both
        pytest.skip("wine64 or mingw-w64 is missing: scripts/install-system-deps.sh installs them")
    return compile_win64_host(HOST, tmp_path_factory.mktemp("win64") / "fmu_host.exe")


# the three controllers are one C code with other built-in designs: RGPC, the longest design, stands for them
# (each wine process costs seconds)
@pytest.mark.parametrize("model", ["OrthoglidePlant", "TrajectoryGenerator", "RgpcController"])
def test_the_win64_dll_under_wine_reproduces_the_default_reference(native_fmu_dir, host, model, tmp_path):
    fmu = native_fmu_dir / f"{model}.fmu"
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(tmp_path)
    md = read_model_description(str(fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    reference = np.genfromtxt(REFERENCES_ROOT / model / f"{model}_out.csv", delimiter=",", names=True)
    columns = reference.dtype.names[1:]
    dll = windows_path(tmp_path / "binaries" / "win64" / f"{model}.dll")
    run = run_under_wine(WINE, host, "run", dll, md.guid, (tmp_path / "resources").as_uri(), len(reference) - 1,
                         md.defaultExperiment.stepSize, *(f"o:{vr[c]}" for c in columns))
    assert run.returncode == 0, run.stderr
    rows = np.array([[float(x) for x in line.split()] for line in run.stdout.replace("\r", "").splitlines()])
    expected = np.column_stack([reference[c] for c in columns])
    assert rows.shape == expected.shape
    rtol, atol = TOLERANCE.get(model, (0.0, 0.0))
    bad = np.abs(rows - expected) > atol + rtol * np.abs(expected)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        pytest.fail(f"{model} win64 under wine: column {columns[j]!r} differs by {abs(rows[i, j] - expected[i, j]):.3g} "
                    f"at t = {reference['time'][i]:g} s")
