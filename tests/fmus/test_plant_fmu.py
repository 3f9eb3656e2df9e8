"""The built OrthoglidePlant FMU, loaded and simulated through FMPy."""

import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu
from scipy.integrate import solve_ivp

from fmu_loop import PLANT_OUTPUTS, run_plant
from orchestration import FmuComponent, FmuError
from orthoglide_model import RobotParameters, gravity_compensation, platform_acceleration

NOMINAL = RobotParameters.nominal()


@pytest.fixture(scope="module")
def plant_fmu(fmu_dir):
    return fmu_dir / "OrthoglidePlant.fmu"


def test_validates_without_problems(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []


def test_model_description_has_units_descriptions_and_no_feedthrough(plant_fmu):
    md = read_model_description(str(plant_fmu))
    for v in md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, v.name
    units = {v.name: v.unit for v in md.modelVariables}
    assert units["force_1"] == "N" and units["q_meas_2"] == "m" and units["qd_3"] == "m/s"
    assert {o.variable.name for o in md.outputs} == set(PLANT_OUTPUTS)
    assert all(o.dependencies == [] for o in md.outputs)  # outputs depend on the state only
    assert md.coSimulation.canHandleVariableCommunicationStepSize is True
    causality = {v.name: v.causality for v in md.modelVariables}
    assert [n for n, c in causality.items() if c == "input"] == ["force_1", "force_2", "force_3"]


def test_gravity_compensation_holds_the_initial_pose(plant_fmu):
    p0 = (0.02, -0.04, 0.03)
    force = gravity_compensation(p0, NOMINAL)
    r = run_plant(plant_fmu, 200, lambda t, y: force, {"initial_x": p0[0], "initial_y": p0[1],
                                                     "initial_z": p0[2], "position_noise_variance": 0.0})
    for axis, value in zip("xyz", p0):
        assert np.abs(r[axis] - value).max() < 1e-9


def test_holding_at_the_isotropic_point_needs_the_weight_without_the_rotor(plant_fmu):
    """g·7.4 kg = 72.594 N on force_2 holds the platform: the reflected rotor mass has no weight."""
    params = {"position_noise_variance": 0.0}
    hold = run_plant(plant_fmu, 200, lambda t, y: (0.0, 72.594, 0.0), params)
    assert np.abs(hold["y"]).max() < 1e-9
    heavy = run_plant(plant_fmu, 200, lambda t, y: (0.0, 72.594, 0.0), {**params, "rotor_mass": 12.0})
    assert np.abs(heavy["y"]).max() < 1e-9  # twice the rotor inertia, same weight
    above = run_plant(plant_fmu, 200, lambda t, y: (0.0, 72.594 + 0.1, 0.0), params)
    below = run_plant(plant_fmu, 200, lambda t, y: (0.0, 72.594 - 0.1, 0.0), params)
    assert above["y"][-1] > 1e-6 and below["y"][-1] < -1e-6  # 0.1 N either way moves it


def test_zero_force_falls_along_y(plant_fmu):
    r = run_plant(plant_fmu, 40, lambda t, y: (0.0, 0.0, 0.0), {"position_noise_variance": 0.0})
    assert np.all(np.diff(r["y"][1:]) < 0)
    assert r["y"][-1] < -0.005  # about g_eff t²/2 after 0.1 s
    assert np.all(np.diff(r["q_2"][1:]) < 0)


def test_constant_force_matches_solve_ivp(plant_fmu):
    force = (40.0, 110.0, -30.0)  # y: 37 N above the 72.6 N weight
    steps, h = 60, 2.5e-3
    r = run_plant(plant_fmu, steps, lambda t, y: force, {"position_noise_variance": 0.0})
    sol = solve_ivp(lambda t, s: [*s[3:], *platform_acceleration(s[:3], s[3:], force, NOMINAL)],
                    (0.0, steps * h), [0.0] * 6, rtol=1e-11, atol=1e-13, t_eval=r["time"])
    for i, axis in enumerate("xyz"):
        assert np.abs(r[axis] - sol.y[i]).max() < 1e-8
    assert np.abs(r["x"]).max() > 1e-3  # the force moved the robot


def test_perturbed_parameters_change_the_motion(plant_fmu):
    force = lambda t, y: (0.0, 80.0, 0.0)  # between the nominal weight 72.6 N and the perturbed 87.3 N
    a = run_plant(plant_fmu, 40, force, {"position_noise_variance": 0.0})
    b = run_plant(plant_fmu, 40, force, {"position_noise_variance": 0.0, "platform_mass_error": 0.5,
                                         "leg_length_error_1": 2e-4})
    assert a["y"][-1] > 0 > b["y"][-1]


def test_noise_is_seeded_per_instance(plant_fmu):
    hold = gravity_compensation((0.0, 0.0, 0.0), NOMINAL)
    with FmuComponent("a", plant_fmu) as a, FmuComponent("b", plant_fmu) as b, \
            FmuComponent("c", plant_fmu) as c:
        series = {}
        for comp, seed in ((a, 1), (b, 2), (c, 1)):
            comp.instantiate()
            comp.set_parameters({"seed": seed})
            comp.initialize(0.0)
        vr = a.value_references(("q_meas_1", "q_meas_2", "q_meas_3"))
        fvr = a.value_references(("force_1", "force_2", "force_3"))
        for comp in (a, b, c):
            values = []
            for k in range(50):
                comp.set_real(fvr, list(hold))
                comp.do_step(k * 2.5e-3, 2.5e-3)
                values.append(comp.get_real(vr))
            series[comp.name] = np.array(values)
    assert np.array_equal(series["a"], series["c"])
    assert not np.allclose(series["a"], series["b"])
    assert np.std(series["a"] - NOMINAL.leg_length_1) == pytest.approx(math.sqrt(1e-9), rel=0.3)


@pytest.mark.parametrize("parameters, pattern", [
    ({"platform_mass": -1.0}, r"platform_mass = -1.0 kg is outside the allowed range"),
    ({"gravity": math.nan}, r"gravity = nan m/s2 must be a finite number"),
    ({"leg_length": 0.15}, r"leg_length_1 = 0.15 m is too short for the workspace"),
    ({"initial_x": 0.1}, r"initial_position_x = 0.1 m is outside the workspace cube"),
    ({"position_noise_variance": -1e-9}, r"position_noise_variance = -1e-09 m2 is outside"),
])
def test_bad_parameters_end_with_a_logged_message(plant_fmu, parameters, pattern):
    with FmuComponent("plant", plant_fmu) as plant:
        plant.instantiate()
        plant.set_parameters(parameters)
        with pytest.raises(FmuError, match=pattern):
            plant.initialize(0.0)
        with pytest.raises(FmuError, match="fmi2DoStep"):  # a failed instance refuses to step
            plant.do_step(0.0, 2.5e-3)


def test_leaving_the_workspace_stops_with_a_message(plant_fmu):
    with pytest.raises(FmuError, match=r"(?s)fmi2DoStep failed at t = .*at t = 0.295 s: the platform left the workspace"):
        run_plant(plant_fmu, 400, lambda t, y: (0.0, 0.0, 0.0))


def test_any_communication_step_size_is_accepted(plant_fmu):
    force = (40.0, 170.0, -30.0)
    fine = run_plant(plant_fmu, 40, lambda t, y: force, {"position_noise_variance": 0.0}, step_size=1e-3)
    coarse = run_plant(plant_fmu, 4, lambda t, y: force, {"position_noise_variance": 0.0}, step_size=1e-2)
    assert coarse["x"][-1] == pytest.approx(fine["x"][-1], abs=1e-9)
