"""The FMI 3.0 builds of the native FMUs: packaging (validation, sources with buildDescription.xml,
the FMI 2 twins' platforms), the same interface as the FMI 2 native twins (names, value references,
types, units, ranges, descriptions, start values, output dependencies), and `fmpy simulate` of
each FMU alone giving the FMI 2 twin's samples."""

from __future__ import annotations

import shutil
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.model_description import read_build_description
from fmpy.validation import validate_fmu

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus import NATIVE_MODELS
from native_fmus.compiler import MINGW

MODELS = [m.model_identifier for m in NATIVE_MODELS]
FMI3_TYPE = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
# a controller alone with its start inputs rests; a 1 mm reference step on axis x moves it [m]
ALONE_START = {c: {"q_ref_preview_1": 0.31158} for c in ("CtcController", "GpcController", "RgpcController")}


@pytest.mark.parametrize("model", MODELS)
def test_validates_without_problems(native_fmi3_fmu_dir, model):
    fmu = native_fmi3_fmu_dir / f"{model}.fmu"
    assert validate_fmu(str(fmu)) == []
    assert read_model_description(str(fmu)).fmiVersion == "3.0"


@pytest.mark.parametrize("model", MODELS)
def test_carries_sources_and_both_platforms(native_fmi3_fmu_dir, model):
    fmu = native_fmi3_fmu_dir / f"{model}.fmu"
    with zipfile.ZipFile(fmu) as archive:
        names = set(archive.namelist())
    assert f"binaries/x86_64-linux/{model}.so" in names
    assert (f"binaries/x86_64-windows/{model}.dll" in names) == (shutil.which(MINGW) is not None)
    assert "sources/buildDescription.xml" in names and "sources/fmi3_layer.c" in names
    assert "sources/fmi2_layer.c" not in names  # one layer per build
    (configuration,) = read_build_description(str(fmu))
    assert configuration.modelIdentifier == model
    listed = {f for s in configuration.sourceFileSets for f in s.sourceFiles}
    assert listed == {n.removeprefix("sources/") for n in names if n.startswith("sources/") and n.endswith(".c")}


def _variables(path):
    return {v.name: v for v in read_model_description(str(path)).modelVariables}


@pytest.mark.parametrize("model", MODELS)
def test_same_variables_as_the_fmi2_twin(native_fmu_dir, native_fmi3_fmu_dir, model):
    fmi2 = _variables(native_fmu_dir / f"{model}.fmu")
    fmi3 = _variables(native_fmi3_fmu_dir / f"{model}.fmu")
    time = fmi3.pop("time")  # FMI 3.0 requires the independent variable
    assert (time.causality, time.variability, time.unit, time.valueReference) == \
        ("independent", "continuous", "s", len(fmi2))
    assert fmi3.keys() == fmi2.keys()
    for name, v2 in fmi2.items():
        v3 = fmi3[name]
        assert v3.type == FMI3_TYPE[v2.type], name
        for attribute in ("valueReference", "causality", "variability", "initial", "description", "unit",
                          "min", "max"):
            assert getattr(v3, attribute) == getattr(v2, attribute), (name, attribute)
        assert (v3.start is None) == (v2.start is None) and str(v3.start) == str(v2.start), name


def _dependencies(path, kind):
    md = read_model_description(str(path))
    unknowns = md.outputs if kind == "outputs" else md.initialUnknowns
    return {u.variable.name: None if u.dependencies is None else sorted(d.name for d in u.dependencies)
            for u in unknowns}


@pytest.mark.parametrize("model", MODELS)
@pytest.mark.parametrize("kind", ["outputs", "initial unknowns"])
def test_same_declared_dependencies(native_fmu_dir, native_fmi3_fmu_dir, model, kind):
    fmi2 = _dependencies(native_fmu_dir / f"{model}.fmu", kind)
    assert fmi2  # every model has outputs
    assert _dependencies(native_fmi3_fmu_dir / f"{model}.fmu", kind) == fmi2


def test_controllers_declare_their_feedthrough(native_fmi3_fmu_dir):
    deps = _dependencies(native_fmi3_fmu_dir / "GpcController.fmu", "outputs")
    assert "q_meas_1" in deps["force_1"]  # direct feedthrough: the master orders the exchange on it
    plant = _dependencies(native_fmi3_fmu_dir / "OrthoglidePlant.fmu", "outputs")
    assert all(d == [] for d in plant.values())  # the plant's outputs depend on its state only


@pytest.mark.parametrize("model", MODELS)
def test_fmpy_simulate_runs_it_alone_like_the_fmi2_twin(native_fmu_dir, native_fmi3_fmu_dir, model):
    start = ALONE_START.get(model, {})  # each runs its default experiment (the plant rests, held)
    fmi2 = simulate_fmu(str(native_fmu_dir / f"{model}.fmu"), start_values=start)
    fmi3 = simulate_fmu(str(native_fmi3_fmu_dir / f"{model}.fmu"), start_values=start)
    assert fmi3.dtype.names == fmi2.dtype.names and len(fmi3) == len(fmi2) > 10
    for name in fmi2.dtype.names:
        assert np.array_equal(fmi3[name], fmi2[name]), name
    moving = [n for n in fmi2.dtype.names[1:] if np.ptp(fmi2[n]) > 0]
    assert moving  # something changed over the run: not two constant records compared


def test_fmpy_command_line_simulates_it(native_fmi3_fmu_dir, tmp_path):
    out = tmp_path / "trajectory.csv"
    result = subprocess.run([sys.executable, "-m", "fmpy", "simulate",
                             str(native_fmi3_fmu_dir / "TrajectoryGenerator.fmu"), "--output-file", str(out)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    rows = np.genfromtxt(out, delimiter=",", names=True)
    assert rows["time"][-1] == pytest.approx(1.0) and np.ptp(rows["q_ref_1"]) > 1e-3  # [m]
