"""Every FMU of the build runs alone on its own DefaultExperiment, as a user's first
``fmpy simulate <FMU>`` does: the five pythonfmu FMUs, their native FMI 2.0 and FMI 3.0 twins, with
every input at its start value. The run reaches the stop time and every output is finite; the
plant rests at the isotropic point, held by the start values of its force inputs."""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)

MODELS = ("OrthoglidePlant", "CtcController", "GpcController", "RgpcController", "TrajectoryGenerator")
FLAVOURS = ("python", "native", "native-fmi3")


def _fmu(folder_of, flavour, model):
    return folder_of[flavour] / f"{model}.fmu"


@pytest.fixture(scope="module")
def folder_of(fmu_dir, native_fmu_dir, native_fmi3_fmu_dir):
    return {"python": fmu_dir, "native": native_fmu_dir, "native-fmi3": native_fmi3_fmu_dir}


@pytest.mark.parametrize("flavour", FLAVOURS)
@pytest.mark.parametrize("model", MODELS)
def test_runs_alone_to_the_stop_time_with_finite_outputs(folder_of, flavour, model):
    fmu = _fmu(folder_of, flavour, model)
    experiment = read_model_description(str(fmu)).defaultExperiment
    result = simulate_fmu(str(fmu))  # FMPy takes start, stop and step size from the DefaultExperiment
    stop, step = float(experiment.stopTime), float(experiment.stepSize)
    assert result["time"][-1] == pytest.approx(stop, abs=1e-9)
    assert len(result) == round(stop / step) + 1
    outputs = [name for name in result.dtype.names if name != "time"]
    assert outputs
    not_finite = [name for name in outputs if not np.all(np.isfinite(result[name]))]
    assert not_finite == []


@pytest.mark.parametrize("flavour", FLAVOURS)
def test_the_plant_alone_rests_at_the_isotropic_point(folder_of, flavour):
    result = simulate_fmu(str(_fmu(folder_of, flavour, "OrthoglidePlant")),
                          start_values={"position_noise_variance": 0.0})
    for axis in ("x", "y", "z"):
        assert np.abs(result[axis]).max() < 1e-12  # [m]: held by the start forces (0, 72.594, 0) N
    falls = simulate_fmu(str(_fmu(folder_of, flavour, "OrthoglidePlant")), stop_time=0.2,
                         start_values={"force_2": 0.0, "position_noise_variance": 0.0})
    assert falls["y"][-1] < -0.05  # [m]: without the holding force it falls under gravity


def test_the_holding_forces_are_the_models_gravity_compensation(fmu_dir):
    from orthoglide_model import RobotParameters, gravity_compensation

    md = read_model_description(str(fmu_dir / "OrthoglidePlant.fmu"))
    starts = {v.name: float(v.start) for v in md.modelVariables if v.name.startswith("force_")}
    expected = gravity_compensation((0.0, 0.0, 0.0), RobotParameters.nominal())
    assert [starts[f"force_{i}"] for i in (1, 2, 3)] == list(expected)
    assert round(expected[1], 3) == 72.594  # [N]: g · 7.4 kg on the y actuator
