"""The native OrthoglidePlant against its pythonfmu twin: same interface, same samples (with noise,
errors, load and sub-steps), same refusals and messages; both flavours in one closed loop."""

from __future__ import annotations

import dataclasses
import json
import math
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import pytest
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from native_loop import PLANT_OUTPUTS, instance, run_plant

HOLD_Y = 72.594  # [N] holds the platform at rest at the isotropic point (weight of 7.4 kg)


def _forces(k: int):
    """Forces [N] of step k: gravity hold plus slow sines, enough to move all three axes."""
    return (30.0 * math.sin(0.05 * k), HOLD_Y + 40.0 * math.cos(0.03 * k), -20.0 * math.sin(0.07 * k))


CASES = {
    "nominal with paper noise": {},
    "errors, load step, velocity noise, seed": dict(
        seed=12345, velocity_noise_variance=1e-6, position_noise_variance=1e-8, platform_mass_error=0.2,
        carriage_mass_error=-0.1, rotor_mass_error=0.15, leg_mass_error=0.3, viscous_friction_error=-0.25,
        coulomb_friction_error=0.4, leg_length_error_1=3e-4, leg_length_error_2=-2e-4, leg_length_error_3=1e-4,
        load_mass=1.0, load_time=0.2),
    "off-centre start, other model, coarse sub-steps": dict(
        initial_x=0.02, initial_y=-0.03, initial_z=0.01, leg_length=0.32, platform_mass=4.0, gravity=9.0,
        friction_velocity=0.05, max_substep=2.5e-3, seed=2**31 - 1),
}


def _relative_difference(a, b) -> float:
    worst = 0.0
    for row_a, row_b in zip(a, b, strict=True):
        for x, y in zip(row_a, row_b, strict=True):
            if x != y:
                worst = max(worst, abs(x - y) / max(abs(x), abs(y)))
    return worst


def test_native_plant_validates(native_fmu_dir):
    assert validate_fmu(str(native_fmu_dir / "OrthoglidePlant.fmu")) == []


def _description(path: Path) -> ET.Element:
    with zipfile.ZipFile(path) as archive:
        return ET.fromstring(archive.read("modelDescription.xml"))


def test_interface_equals_the_python_twin(fmu_dir, native_fmu_dir):
    python, native = _description(fmu_dir / "OrthoglidePlant.fmu"), _description(native_fmu_dir / "OrthoglidePlant.fmu")
    for section in ("ModelVariables", "ModelStructure", "UnitDefinitions", "DefaultExperiment", "LogCategories"):
        assert ET.tostring(native.find(section)).split() == ET.tostring(python.find(section)).split(), section
    for key in ("modelName", "description", "author", "license", "version", "variableNamingConvention"):
        assert native.get(key) == python.get(key), key
    cs_python, cs_native = python.find("CoSimulation").attrib, native.find("CoSimulation").attrib
    assert {k: v for k, v in cs_native.items() if k != "needsExecutionTool"} == \
        {k: v for k, v in cs_python.items() if k != "needsExecutionTool"}
    assert cs_native["needsExecutionTool"] == "false"
    assert native.get("guid") != python.get("guid")  # another binary, another instantiation token


def test_source_hash_equals_the_python_twin(fmu_dir, native_fmu_dir):
    def info(path):
        with zipfile.ZipFile(path) as archive:
            return json.loads(archive.read("resources/orthoglide_build.json"))

    assert info(native_fmu_dir / "OrthoglidePlant.fmu")["source_hash"] == \
        info(fmu_dir / "OrthoglidePlant.fmu")["source_hash"]


@pytest.mark.parametrize("case", CASES)
def test_samples_equal_the_python_twin(fmu_dir, native_fmu_dir, case):
    steps = 240  # 0.6 s: the load step at 0.2 s is inside
    python = run_plant(fmu_dir / "OrthoglidePlant.fmu", CASES[case], _forces, steps)
    native = run_plant(native_fmu_dir / "OrthoglidePlant.fmu", CASES[case], _forces, steps)
    assert _relative_difference(python, native) <= 1e-12
    moved = [abs(a - b) for a, b in zip(python[-1], python[0])]
    assert max(moved[:3]) > 1e-3  # the platform really moved (m)
    noise = [row[PLANT_OUTPUTS.index("q_meas_1")] - row[0] for row in native]
    assert len(set(noise)) > steps // 2  # and the measurement is noisy


def test_variable_step_sizes_equal_the_python_twin(fmu_dir, native_fmu_dir):
    steps = [1e-3, 2.5e-3, 3.7e-3, 1.25e-3, 0.01, 4e-4] * 10

    def run(path):
        rows, t = [], 0.0
        with instance(path) as plant:
            plant.initialize({"seed": 3})
            for k, h in enumerate(steps):
                plant.set(dict(zip(("force_1", "force_2", "force_3"), _forces(k))))
                plant.slave.doStep(t, h)
                t = math.fsum(steps[: k + 1])
                rows.append(plant.get(PLANT_OUTPUTS))
        return rows

    assert _relative_difference(run(fmu_dir / "OrthoglidePlant.fmu"), run(native_fmu_dir / "OrthoglidePlant.fmu")) <= 1e-12


def _first_error(path: Path, parameters: dict) -> tuple[str, tuple]:
    """(first logged message, statuses of fmi2ExitInitializationMode and of the step after it)
    after initialising with ``parameters``."""
    statuses = []
    with instance(path) as plant:
        plant.set(parameters)
        plant.slave.setupExperiment(startTime=0.0)
        plant.slave.enterInitializationMode()
        for call in (plant.slave.exitInitializationMode, lambda: plant.slave.doStep(0.0, 2.5e-3)):
            try:
                call()
                statuses.append(0)
            except FMICallException as err:
                statuses.append(err.status)
        return plant.log[0] if plant.log else "", tuple(statuses)


BAD_PARAMETERS = {
    "negative mass": ({"platform_mass": -1.0}, "parameter platform_mass = -1.0 kg is outside the allowed range [0.0, 100.0] kg"),
    "NaN friction": ({"viscous_friction": math.nan}, "parameter viscous_friction = nan N.s/m must be a finite number"),
    "seed out of range": ({"seed": -3}, "parameter seed = -3 is outside the allowed range [0, 2147483647]"),
    "zero platform mass": ({"platform_mass": 0.0}, "platform_mass = 0.0 must be > 0"),
    "legs too short": ({"leg_length": 0.15}, "leg_length_1 = 0.15 m is too short for the workspace: it must exceed 0.179294 m"),
    "start outside the cube": ({"initial_y": 0.1}, "initial_position_y = 0.1 m is outside the workspace cube [-0.12678, 0.07322] m"),
    "load time NaN": ({"load_time": math.nan}, "parameter load_time = nan s must be a finite number"),
}


@pytest.mark.parametrize("case", BAD_PARAMETERS)
def test_bad_parameter_same_message_and_no_step(fmu_dir, native_fmu_dir, case):
    parameters, expected = BAD_PARAMETERS[case]
    python_message, python_statuses = _first_error(fmu_dir / "OrthoglidePlant.fmu", parameters)
    native_message, native_statuses = _first_error(native_fmu_dir / "OrthoglidePlant.fmu", parameters)
    assert expected in python_message
    assert native_message == python_message
    assert python_statuses == native_statuses == (3, 3)  # Error: the initialisation, then the step


def _leave_workspace(path: Path):
    """Push up hard until a step is refused; (message, outputs before, outputs after the refusal)."""
    with instance(path) as plant:
        plant.initialize({"position_noise_variance": 0.0})
        for k in range(400):
            before = plant.get(PLANT_OUTPUTS)
            plant.set({"force_2": 2000.0})
            try:
                plant.slave.doStep(k * 2.5e-3, 2.5e-3)
            except FMICallException as err:
                assert "2" in str(err) or "Discard" in str(err)
                return plant.log[-1], before, plant.get(PLANT_OUTPUTS)
    raise AssertionError("the platform never left the workspace")


def test_leaving_the_workspace_is_refused_like_the_python_twin(fmu_dir, native_fmu_dir):
    python = _leave_workspace(fmu_dir / "OrthoglidePlant.fmu")
    native = _leave_workspace(native_fmu_dir / "OrthoglidePlant.fmu")
    assert native[0] == python[0]
    assert "the platform left the workspace: p_y = " in native[0]
    assert native[1] == native[2]  # state kept
    assert native[1] == python[1]


def test_non_finite_force_is_refused_like_the_python_twin(fmu_dir, native_fmu_dir):
    messages = []
    for path in (fmu_dir / "OrthoglidePlant.fmu", native_fmu_dir / "OrthoglidePlant.fmu"):
        with instance(path) as plant:
            plant.initialize()
            plant.set({"force_1": math.nan, "force_2": 0.0, "force_3": 0.0})
            with pytest.raises(FMICallException):
                plant.slave.doStep(0.0, 2.5e-3)
            messages.append(plant.log[-1])
    assert messages[0] == messages[1]
    assert messages[1].endswith("at t = 0.0025 s: force = (nan, 0.0, 0.0) N must be finite")


# -- both flavours in one process ------------------------------------------------------------------

def _closed_loop(fmu_dir: Path, plant: Path, controller: str = "ctc", controller_fmu: Path | None = None,
                 **changes):
    from orthoglide.simulation.runner import run_system
    from orthoglide.simulation.scenarios import Scenario, build_system

    scenario = Scenario(controller=controller, trajectory="triangle", max_acceleration=2.0, stop_time=0.15,
                        seed=5, uncertainty=True, load_mass=1.0, load_time=0.1, fmu_dir=str(fmu_dir), **changes)
    spec, stop = build_system(scenario)
    paths = {"plant": plant, "controller": controller_fmu}
    components = tuple(dataclasses.replace(c, path=str(paths[c.name])) if paths.get(c.name) else c
                       for c in spec.components)
    result = run_system(dataclasses.replace(spec, components=components), stop, 2.5e-3)
    assert result.ok, result.error
    return result


def test_native_plant_with_python_controller_equals_the_python_loop(fmu_dir, native_fmu_dir):
    python = _closed_loop(fmu_dir, fmu_dir / "OrthoglidePlant.fmu")
    mixed = _closed_loop(fmu_dir, native_fmu_dir / "OrthoglidePlant.fmu")
    assert mixed.columns == python.columns
    assert len(mixed.data) == len(python.data) == 61
    q = [python.columns.index(f"plant.q_{i}") for i in (1, 2, 3)]
    assert abs(mixed.data[:, q] - python.data[:, q]).max() <= 1e-9
    assert abs(mixed.data - python.data).max() <= 1e-9 * max(1.0, abs(python.data).max())


@pytest.mark.parametrize("controller", ["ctc", "rgpc"])
def test_python_plant_with_native_controller_equals_the_python_loop(fmu_dir, native_fmu_dir, controller):
    name = {"ctc": "CtcController", "rgpc": "RgpcController"}[controller]
    python = _closed_loop(fmu_dir, fmu_dir / "OrthoglidePlant.fmu", controller)
    mixed = _closed_loop(fmu_dir, fmu_dir / "OrthoglidePlant.fmu", controller, native_fmu_dir / f"{name}.fmu")
    q = [python.columns.index(f"plant.q_{i}") for i in (1, 2, 3)]
    assert abs(mixed.data[:, q] - python.data[:, q]).max() <= 1e-9
    assert abs(mixed.data[:, q] - python.data[:, q]).max() < abs(python.data[:, q] - python.data[0, q]).max()


def test_foreign_pd_controller_closes_the_loop_on_the_native_plant(fmu_dir, native_fmu_dir, tmp_path):
    from hosts.pd_controller import build_pd_fmu

    pd = build_pd_fmu(tmp_path)
    python = _closed_loop(fmu_dir, fmu_dir / "OrthoglidePlant.fmu", controller=str(pd))
    native = _closed_loop(fmu_dir, native_fmu_dir / "OrthoglidePlant.fmu", controller=str(pd))
    q = [native.columns.index(f"plant.q_{i}") for i in (1, 2, 3)]
    ref = [native.columns.index(f"trajectory.q_ref_{i}") for i in (1, 2, 3)]
    assert abs(native.data[:, q] - python.data[:, q]).max() <= 1e-9
    # PD tracking: within a few mm of the reference over the run (the loop is closed and stable)
    assert abs(native.data[:, q] - native.data[:, ref]).max() < 5e-3


def test_two_instances_interleaved_and_a_reset_instance_keep_their_own_state(native_fmu_dir):
    """No state outside the instance: two plants stepped alternately in one process, and one reset
    and initialised again, give the samples of a fresh single instance."""
    path = native_fmu_dir / "OrthoglidePlant.fmu"
    first, second = dict(seed=1, leg_mass_error=0.2), dict(seed=2, initial_x=0.01)
    alone = {1: run_plant(path, first, _forces, 60), 2: run_plant(path, second, _forces, 60)}
    rows = {1: [], 2: []}
    with instance(path, "a") as a, instance(path, "b") as b:
        a.initialize(first)
        for k in range(30):  # run `a` half-way, then reset it
            a.set(dict(zip(("force_1", "force_2", "force_3"), _forces(k))))
            a.slave.doStep(k * 2.5e-3, 2.5e-3)
        a.slave.reset()
        a.initialize(first)
        b.initialize(second)
        rows[1].append(a.get(PLANT_OUTPUTS))
        rows[2].append(b.get(PLANT_OUTPUTS))
        for k in range(60):
            for plant, key in ((a, 1), (b, 2)):
                plant.set(dict(zip(("force_1", "force_2", "force_3"), _forces(k))))
                plant.slave.doStep(k * 2.5e-3, 2.5e-3)
                rows[key].append(plant.get(PLANT_OUTPUTS))
    assert rows == alone
    assert rows[1] != rows[2]


def test_fmpy_simulate_ends_where_the_platform_leaves_the_workspace(native_fmu_dir, tmp_path):
    """After a refused step the plant answers fmi2Terminated = true, so FMPy's simulate_fmu stops
    at the last successful time instead of retrying the same step forever (run in a child process
    with a time-out, so that a regression fails instead of hanging the suite)."""
    import subprocess
    import sys

    script = (
        "import sys\n"
        "from fmpy import simulate_fmu\n"
        "r = simulate_fmu(sys.argv[1], stop_time=2.0, step_size=2.5e-3,\n"
        "                 start_values={'position_noise_variance': 0.0, 'force_2': 0.0})\n"
        "print('RESULT', r['time'][-1], r['y'][-1])\n"
    )
    done = subprocess.run([sys.executable, "-c", script, str(native_fmu_dir / "OrthoglidePlant.fmu")],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    last_time, last_y = done.stdout.split("RESULT")[-1].split()
    # free fall with no force (force_2 = 0; its start value would hold the platform) leaves the
    # 200 mm cube (lower face y = -0.12678 m) in the step that ends at 0.295 s, far before 2 s; the
    # last sample is the last state inside the cube
    assert float(last_time) == pytest.approx(0.2925, abs=1e-12)
    assert -0.12678 <= float(last_y) < -0.12
