"""``orthoglide export-fmu``: the closed loop as one FMU (FMPy's container of the native FMI 3.0
FMUs). It validates with ``fmpy validate``, runs with ``fmpy simulate``, equals our master's run
with the exchange the container performs (ordered: measured here against both exchanges), passes
the load, noise and acceleration parameters through, and refuses bad requests with exit code 2."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from orthoglide.cli.app import main
from orthoglide.interop.container import CONTAINER_EXCHANGE, OUTPUTS, PASSED_PARAMETERS, export_fmu
from orthoglide.simulation.runner import run_scenario
from orthoglide.simulation.scenarios import Scenario

SCENARIOS = {
    "gpc_triangle_noisy": Scenario(controller="gpc"),
    "rgpc_circle_a3": Scenario(controller="rgpc", trajectory="circle", max_acceleration=3.0, seed=4),
    "ctc_load_clean": Scenario(controller="ctc", noise_variance=0.0, load_mass=2.0, load_time=0.3),
}


@pytest.fixture(scope="module")
def exported(native_fmi3_fmu_dir, tmp_path_factory):
    """Each scenario's closed-loop FMU, written by export_fmu."""
    folder = tmp_path_factory.mktemp("container")
    return {key: export_fmu(sc.replace(fmu_dir=str(native_fmi3_fmu_dir)), folder / f"{key}.fmu")
            for key, sc in SCENARIOS.items()}


def _master(scenario, fmu_dir, exchange, **changes):
    result = run_scenario(scenario.replace(fmu_dir=str(fmu_dir), exchange=exchange, **changes))
    assert result.ok, result.error
    return result


def _max_difference(container, master, columns):
    assert len(container) == len(master.data)
    return max(float(np.max(np.abs(container[c] - master.column(c)))) for c in columns)


def test_the_fmpy_command_line_finds_no_problem(exported):
    for fmu in exported.values():
        result = subprocess.run([sys.executable, "-m", "fmpy", "validate", str(fmu)], capture_output=True, text=True,
                                timeout=120)
        assert result.returncode == 0 and "No problems found" in result.stdout, result.stdout + result.stderr
        assert validate_fmu(str(fmu)) == []


def test_interface(exported):
    md = read_model_description(str(exported["gpc_triangle_noisy"]))
    variables = {v.name: v for v in md.modelVariables}
    assert md.fmiVersion == "3.0" and float(md.coSimulation.fixedInternalStepSize) == 0.0025
    assert [v.name for v in md.modelVariables if v.causality == "output"] == [f"{c}.{n}" for c, n in OUTPUTS]
    assert sorted(v.name for v in md.modelVariables if v.causality == "parameter") == \
        sorted(f"{c}.{n}" for c, n in PASSED_PARAMETERS)
    assert variables["plant.load_mass"].unit == "kg" and variables["controller.force_1"].unit == "N"
    assert "q_ref_i - plant.q_i" in variables["plant.q_1"].description  # where the joint error is
    assert variables["controller.loop_delay_steps"].start == "0"  # the ordered exchange's design
    assert variables["trajectory.shape"].causality == "local" and variables["trajectory.shape"].start == "triangle"
    assert all(not u.dependencies for u in md.outputs)  # no inputs: nothing to depend on


def test_it_carries_everything_it_needs(exported):
    with zipfile.ZipFile(exported["gpc_triangle_noisy"]) as archive:
        names = set(archive.namelist())
        info = json.loads(archive.read("resources/orthoglide_export.json"))
    assert {"binaries/x86_64-linux/container_fmu.so", "binaries/x86_64-windows/container_fmu.dll"} <= names
    for model in ("TrajectoryGenerator", "GpcController", "OrthoglidePlant"):
        assert f"resources/{model}/binaries/x86_64-linux/{model}.so" in names
        assert f"resources/{model}/sources/buildDescription.xml" in names
    assert not any(n.endswith(".py") for n in names)  # native only: no Python needed where it runs
    assert info["exchange"] == CONTAINER_EXCHANGE == "ordered" and info["loop_delay_steps"] == 0


def test_it_declares_no_fmu_state_and_refuses_a_state_request(exported, tmp_path):
    """FMPy's container binary implements no FMU state (fmi3GetFMUState answers Error, 'Function is
    not implemented'): the loop FMU keeps both flags false (docs/hosts/simulink-omsimulator.md)."""
    from fmpy import extract
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi3 import FMU3Slave

    fmu = exported["ctc_load_clean"]
    md = read_model_description(str(fmu))
    assert not md.coSimulation.canGetAndSetFMUstate and not md.coSimulation.canSerializeFMUstate
    loop = FMU3Slave(guid=md.guid, unzipDirectory=extract(str(fmu), str(tmp_path / "loop")), modelIdentifier="container_fmu",
                     instanceName="loop")
    loop.instantiate()
    try:
        loop.enterInitializationMode()
        loop.exitInitializationMode()
        with pytest.raises(FMICallException) as err:
            loop.getFMUState()
        assert err.value.status == 3  # fmi3Error
        loop.doStep(0.0, 0.0025)  # and the loop goes on
    finally:
        loop.terminate()
        loop.freeInstance()


@pytest.mark.parametrize("key", SCENARIOS)
def test_equals_our_master_with_the_ordered_exchange(exported, native_fmi3_fmu_dir, key):
    container = simulate_fmu(str(exported[key]))
    master = _master(SCENARIOS[key], native_fmi3_fmu_dir, "ordered")
    columns = [n for n in container.dtype.names if n != "time"]
    assert _max_difference(container, master, ["time", *columns]) == 0.0  # bit for bit
    assert max(np.ptp(container[f"plant.q_{i}"]) for i in (1, 2, 3)) > 1e-4  # [m] the loop moved


def test_the_container_exchange_is_not_jacobi(exported, native_fmi3_fmu_dir):
    """The measurement behind CONTAINER_EXCHANGE: with the same (delay-0) design the Jacobi
    exchange adds a sample of loop delay, and the runs part by far more than rounding."""
    container = simulate_fmu(str(exported["ctc_load_clean"]))
    jacobi = _master(SCENARIOS["ctc_load_clean"], native_fmi3_fmu_dir, "jacobi",
                     params={"controller.loop_delay_steps": 0, "controller.preview_steps": 10,
                             "trajectory.preview_steps": 10})
    assert _max_difference(container, jacobi, ["controller.force_1", "controller.force_2"]) > 1.0  # [N]


def test_the_ssp_connection_order_would_be_neither_exchange(native_fmi3_fmu_dir, tmp_path, monkeypatch):
    """Why the export orders the connections: in build_system's (and the SSP's) order, axis by axis,
    the controller computes force_1 before its axis-2 and axis-3 inputs are updated."""
    import orthoglide.interop.container as container

    scenario = SCENARIOS["ctc_load_clean"]
    monkeypatch.setattr(container, "_dependency_rank", lambda spec, variables: {c.name: 0 for c in spec.components})
    fmu = container.export_fmu(scenario.replace(fmu_dir=str(native_fmi3_fmu_dir)), tmp_path / "ssp_order.fmu")
    run = simulate_fmu(str(fmu))
    forces = ["controller.force_1", "controller.force_2", "controller.force_3"]
    for exchange in ("ordered", "jacobi"):
        master = _master(scenario, native_fmi3_fmu_dir, exchange,
                         params={"controller.loop_delay_steps": 0, "controller.preview_steps": 10,
                                 "trajectory.preview_steps": 10})
        assert _max_difference(run, master, forces) > 1e-3, exchange  # [N] neither exchange


def test_fmpy_simulate_command_line_runs_it(exported, tmp_path):
    out = tmp_path / "closed_loop.csv"
    result = subprocess.run([sys.executable, "-m", "fmpy", "simulate", str(exported["ctc_load_clean"]),
                             "--output-file", str(out)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr
    rows = np.genfromtxt(out, delimiter=",", names=True)
    stop = read_model_description(str(exported["ctc_load_clean"])).defaultExperiment.stopTime
    assert rows["time"][-1] == pytest.approx(float(stop))
    error = np.abs(rows["trajectoryq_ref_1"] - rows["plantq_1"])  # genfromtxt drops the dots
    assert 0 < error.max() < 5e-3  # [m] tracking, not diverging


def test_load_noise_and_acceleration_pass_through(exported, native_fmi3_fmu_dir):
    changed = {"plant.load_mass": 3.0, "plant.load_time": 0.5, "plant.position_noise_variance": 4e-9,
               "plant.seed": 9, "trajectory.max_acceleration": 2.0}
    fmu = exported["gpc_triangle_noisy"]
    container = simulate_fmu(str(fmu), start_values=changed)
    stop = float(read_model_description(str(fmu)).defaultExperiment.stopTime)
    master = _master(SCENARIOS["gpc_triangle_noisy"], native_fmi3_fmu_dir, "ordered", load_mass=3.0, load_time=0.5,
                     noise_variance=4e-9, seed=9, max_acceleration=2.0, stop_time=stop)
    assert _max_difference(container, master, ["plant.q_1", "plant.q_2", "controller.force_3"]) == 0.0
    default = simulate_fmu(str(fmu))
    assert float(np.max(np.abs(default["plant.q_2"] - container["plant.q_2"]))) > 1e-5  # [m] they mattered


def test_command_writes_it(native_fmi3_fmu_dir, tmp_path, capsys):
    out = tmp_path / "loop.fmu"
    assert main(["export-fmu", "--controller", "ctc", "--load-mass", "1.5", "--fmus",
                 str(native_fmi3_fmu_dir.parent), "--out", str(out)]) == 0
    assert "ordered exchange" in capsys.readouterr().out
    variables = {v.name: v for v in read_model_description(str(out)).modelVariables}
    assert variables["plant.load_mass"].start == "1.5"


@pytest.mark.parametrize("argv, message", [
    (["--flavour", "python"], "holds the native FMUs only"),
    (["--out-suffix"], "must end in .fmu"),
    (["--controller", "pid"], "pid"),
])
def test_bad_requests_exit_2(native_fmi3_fmu_dir, tmp_path, capsys, argv, message):
    out = tmp_path / ("loop.zip" if argv == ["--out-suffix"] else "loop.fmu")
    argv = [] if argv == ["--out-suffix"] else argv
    assert main(["export-fmu", *argv, "--fmus", str(native_fmi3_fmu_dir.parent), "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_missing_fmi3_builds_exit_2(tmp_path, capsys):
    assert main(["export-fmu", "--fmus", str(tmp_path), "--out", str(tmp_path / "loop.fmu")]) == 2
    assert "native-fmi3" in capsys.readouterr().err
