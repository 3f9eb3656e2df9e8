"""The FMPy master: exchange order, time grid, connection checks, failures, results."""

import json
import math
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy.util import read_csv

import orchestration.master as master_module
from orchestration import ComponentSpec, Connection, FmuComponent, FmuError, Master, SpecError, SystemSpec
from orthoglide.simulation.direct import direct_loop
from orthoglide.simulation.scenarios import Scenario, build_system

TE = 2.5e-3


@pytest.fixture(scope="module")
def scenario(fmu_dir):
    return Scenario(controller="gpc", trajectory="triangle", max_acceleration=3.0, stop_time=0.3,
                    fmu_dir=str(fmu_dir))


def test_ordered_exchange_adds_no_delay(scenario):
    spec, stop = build_system(scenario)
    result = Master(spec, TE).run(stop)
    assert result.ok, result.error
    assert result.order == ["trajectory", "plant", "controller"]
    qs, forces = direct_loop(scenario, stop)
    got_q = np.column_stack([result.column(f"plant.q_{i}") for i in (1, 2, 3)])
    got_f = np.column_stack([result.column(f"controller.force_{i}") for i in (1, 2, 3)])
    assert np.abs(got_f - forces).max() < 1e-9 * np.abs(forces).max()
    assert np.abs(got_q - qs).max() < 1e-12
    assert np.abs(got_q - qs[:, :]).max() < 1e-12 and np.ptp(qs[:, 0]) > 1e-3  # the robot moved


def test_jacobi_exchange_adds_exactly_one_sample(scenario):
    jacobi = scenario.replace(exchange="jacobi")
    spec, stop = build_system(jacobi)
    result = Master(spec, TE, exchange="jacobi").run(stop)
    assert result.ok, result.error
    qs, _ = direct_loop(jacobi, stop, delay=1)
    got_q = np.column_stack([result.column(f"plant.q_{i}") for i in (1, 2, 3)])
    assert np.abs(got_q - qs).max() < 1e-12


def test_time_grid_is_computed_from_the_step_index(scenario):
    spec, stop = build_system(scenario)
    result = Master(spec, TE).run(stop)
    k = np.arange(len(result.data))
    assert np.array_equal(result.column("time"), k * TE)
    assert len(result.data) == round(stop / TE) + 1


def test_stop_time_must_be_a_multiple_of_the_step(scenario):
    spec, _ = build_system(scenario)
    with pytest.raises(ValueError, match="multiple of the step size"):
        Master(spec, TE).run(0.0101)
    with pytest.raises(ValueError, match="step_size = nan s"):
        Master(spec, math.nan)


def test_results_are_readable_and_carry_a_sidecar(scenario, tmp_path):
    from orthoglide.simulation.runner import run_scenario

    out = tmp_path / "run.csv"
    run_scenario(scenario, out)
    df = pd.read_csv(out)
    assert df.columns[0] == "time" and "controller.force_2" in df.columns and "plant.q_meas_3" in df.columns
    fm = read_csv(out)
    assert np.allclose(fm["plant.q_1"], df["plant.q_1"])
    meta = json.loads((tmp_path / "run.csv.json").read_text())
    assert meta["units"]["controller.force_1"] == "N" and meta["units"]["plant.q_1"] == "m"
    assert meta["seed"] == 0 and meta["error"] is None
    assert set(meta["fmus"]) == {"trajectory", "controller", "plant"}
    assert len(meta["fmus"]["plant"]["sha256"]) == 64 and meta["versions"]["fmpy"]
    from orthoglide.environment import lock_sha256

    assert meta["lock"]["sha256"] == lock_sha256() and meta["lock"]["off_lock"] == {}  # .venv is the lock


class _Tracked(FmuComponent):
    instances: list = []

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        _Tracked.instances.append(self)


def test_an_fmu_failing_mid_run_stops_cleanly_and_keeps_the_rows(scenario, tmp_path, monkeypatch):
    monkeypatch.setattr(master_module, "FmuComponent", _Tracked)
    _Tracked.instances = []
    falling = scenario.replace(trajectory="hold", stop_time=1.0, params={"controller.force_limit": 1e-3})
    spec, stop = build_system(falling)
    result = Master(spec, TE).run(stop)
    assert isinstance(result.error, FmuError)
    assert result.error.component == "plant" and result.error.call == "fmi2DoStep"
    assert "left the workspace" in str(result.error) and "at t = " in str(result.error)
    assert 10 < len(result.data) < round(stop / TE)
    assert len(_Tracked.instances) == 3
    for comp in _Tracked.instances:  # every instance terminated, freed and its files removed
        assert not comp._instantiated and not Path(comp._unzip_dir).exists()
    path = result.write(tmp_path / "partial.csv")
    assert len(pd.read_csv(path)) == len(result.data)
    assert "left the workspace" in json.loads(Path(f"{path}.json").read_text())["error"]


def test_a_controller_given_by_path_runs_like_the_named_one(scenario, fmu_dir, tmp_path):
    custom = tmp_path / "somewhere" / "my_controller.fmu"
    custom.parent.mkdir()
    shutil.copy(fmu_dir / "GpcController.fmu", custom)
    named = Master(*build_system(scenario)[:1], TE).run(0.1)
    by_path = Master(*build_system(scenario.replace(controller=str(custom)))[:1], TE).run(0.1)
    assert np.array_equal(named.data, by_path.data)


def test_a_unit_mismatch_is_refused(fmu_dir):
    spec = SystemSpec(
        (ComponentSpec("plant", str(fmu_dir / "OrthoglidePlant.fmu")),
         ComponentSpec("controller", str(fmu_dir / "CtcController.fmu"))),
        (Connection.parse("plant.qd_meas_1 -> controller.q_meas_1"),))
    result = None
    with pytest.raises(SpecError, match=r"unit 'm/s' -> 'm' do not agree"):
        result = Master(spec, TE).run(0.01)
    assert result is None


@pytest.mark.parametrize("text, pattern", [
    ("plant.nope -> controller.q_meas_1", r"no variable 'nope' in OrthoglidePlant.fmu"),
    ("controller.q_meas_1 -> plant.force_1", r"has causality 'input', expected 'output'"),
    ("plant.q_1 -> plant.x", r"has causality 'output', expected 'input'"),
])
def test_connection_errors_are_named(fmu_dir, text, pattern):
    spec = SystemSpec(
        (ComponentSpec("plant", str(fmu_dir / "OrthoglidePlant.fmu")),
         ComponentSpec("controller", str(fmu_dir / "CtcController.fmu"))),
        (Connection.parse(text),))
    with pytest.raises(SpecError, match=pattern):
        Master(spec, TE).run(0.01)


class _Stub:
    def __init__(self, deps):
        self._deps = deps

    def output_dependencies(self):
        return self._deps


def test_an_algebraic_loop_is_reported_not_guessed():
    spec = SystemSpec((ComponentSpec("a", "a.fmu"), ComponentSpec("b", "b.fmu")),
                      (Connection.parse("a.y -> b.u"), Connection.parse("b.y -> a.u")))
    components = {"a": _Stub({"y": ["u"]}), "b": _Stub({"y": None})}
    with pytest.raises(SpecError, match=r"algebraic loop .*\['a', 'b'\]"):
        Master(spec, TE)._order(components)
    components["a"] = _Stub({"y": []})  # a's output depends on its state only: no loop
    assert Master(spec, TE)._order(components) == ["a", "b"]


def test_spec_validation_messages():
    with pytest.raises(SpecError, match="must read 'component.variable -> component.variable'"):
        Connection.parse("plant.q_1 controller.q_meas_1")
    with pytest.raises(SpecError, match="unknown component 'ghost'"):
        SystemSpec((ComponentSpec("a", "a.fmu"),), (Connection.parse("ghost.y -> a.u"),))
    with pytest.raises(SpecError, match="already connected"):
        SystemSpec((ComponentSpec("a", "a.fmu"), ComponentSpec("b", "b.fmu")),
                   (Connection.parse("a.y -> b.u"), Connection.parse("a.z -> b.u")))
