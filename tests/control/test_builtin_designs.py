"""The built-in designs are committed data: re-solving them today stays within the stated tolerances
(the design check a solver or numpy upgrade must pass), stale or damaged files are refused, and
every consumer reads the committed numbers."""

import json
import shutil
import zipfile

import pytest

from orthoglide_control.builtin import BUILTIN_DIR, builtin_design, builtin_path, builtin_record
from orthoglide_control.builtin_solve import update_builtins
from orthoglide_control.design_drift import TOLERANCES, design_drift, drift_lines
from orthoglide_control.designs import CONTROLLERS, LOOP_DELAYS
from orthoglide_control.errors import BuiltinDesignError

BUILTINS = [(c, d) for c in CONTROLLERS for d in LOOP_DELAYS]


@pytest.mark.parametrize("controller, delay", BUILTINS)
def test_re_solving_a_builtin_design_stays_within_the_tolerances(default_designs, controller, delay):
    committed = builtin_design(controller, delay)
    drifts = design_drift(committed, default_designs[(controller, delay)], delay)
    assert all(d.ok for d in drifts), "\n".join(drift_lines(f"{controller} delay {delay} moved:", drifts))
    expected = {"coefficients", "poles", "pole_radius", "gain_margin", "phase_margin_deg"}
    if controller == "rgpc":  # both Fig. 9 templates and the noise bound are compared too
        expected |= {"yd_step", "ub_noise", "templates"}
    assert {d.quantity for d in drifts} >= expected


@pytest.mark.parametrize("controller, delay", BUILTINS)
def test_a_builtin_file_records_its_settings_and_provenance(controller, delay):
    record = builtin_record(controller, delay)
    versions = record["provenance"]["versions"]
    assert {"numpy", "scipy", "cvxpy", "clarabel", "control", "python"} <= set(versions)
    assert record["provenance"]["numpy_cpu_dispatch"] and record["provenance"]["date"]
    rst = builtin_design(controller, delay)
    assert rst.design["controller"] == controller and rst.design["loop_delay_steps"] == delay
    text = builtin_path(controller, delay).read_text()
    for value in rst.R + rst.S + rst.T:  # every coefficient written as its exact repr
        assert repr(value) in text


def _copy(tmp_path):
    folder = tmp_path / "designs"
    shutil.copytree(BUILTIN_DIR, folder)
    return folder


def test_a_design_made_from_other_settings_is_refused_as_stale(tmp_path):
    folder = _copy(tmp_path)
    path = builtin_path("gpc", 0, folder)
    record = json.loads(path.read_text())
    record["rst"]["design"]["N2"] = 12
    path.write_text(json.dumps(record))
    with pytest.raises(BuiltinDesignError, match=r"gpc_delay0.json was made with other settings.*N2: 12 != 10.*make designs"):
        builtin_design("gpc", 0, folder)


@pytest.mark.parametrize("damage, word", [
    (lambda p: p.unlink(), "cannot be read"),
    (lambda p: p.write_text("{not json"), "cannot be read"),
    (lambda p: p.write_text(json.dumps({"format_version": 99, "controller": "ctc", "loop_delay_steps": 0})),
     "expected"),
])
def test_a_missing_or_damaged_file_is_refused(tmp_path, damage, word):
    folder = _copy(tmp_path)
    damage(builtin_path("ctc", 0, folder))
    with pytest.raises(BuiltinDesignError, match=word):
        builtin_design("ctc", 0, folder)


def test_an_update_keeps_identical_designs_and_rewrites_a_moved_one(tmp_path):
    folder = _copy(tmp_path)
    path = builtin_path("ctc", 1, folder)
    record = json.loads(path.read_text())
    record["rst"]["R"][0] *= 1 + 10 * TOLERANCES["coefficients"]
    path.write_text(json.dumps(record))
    before = builtin_path("rgpc", 0, folder).read_bytes()
    lines = []
    assert update_builtins(folder, lines.append) == 1
    report = "\n".join(lines)
    # (to the bit on this CPU; within the tolerances where numpy dispatches other kernels, as under
    # `make test-baseline-cpu`: either way the file stays)
    assert ("rgpc_delay0.json: unchanged to the bit" in report
            or "rgpc_delay0.json: within every tolerance (file and its provenance kept)" in report)
    assert "MOVED R " in report and "ctc_delay1.json" in report
    assert builtin_path("rgpc", 0, folder).read_bytes() == before  # provenance kept where nothing moved
    assert builtin_design("ctc", 1, folder).R == builtin_design("ctc", 1).R  # the moved one re-solved


def test_an_update_keeps_a_design_that_moved_within_the_tolerances(tmp_path):
    """As on a CPU whose numpy kernels move the last digits: the committed file stays, byte for byte."""
    folder = _copy(tmp_path)
    path = builtin_path("gpc", 0, folder)
    record = json.loads(path.read_text())
    record["rst"]["R"][0] *= 1 + 1e-3 * TOLERANCES["coefficients"]
    path.write_text(json.dumps(record))
    before = path.read_bytes()
    lines = []
    assert update_builtins(folder, lines.append) == 0
    assert "gpc_delay0.json: within every tolerance (file and its provenance kept)" in "\n".join(lines)
    assert path.read_bytes() == before


def test_the_built_fmus_carry_the_committed_designs(fmu_dir):
    for controller in CONTROLLERS:
        with zipfile.ZipFile(fmu_dir / f"{controller.capitalize()}Controller.fmu") as fmu:
            for delay in LOOP_DELAYS:
                carried = fmu.read(f"resources/rst_designs/{controller}_delay{delay}.json").decode()
                assert carried == builtin_design(controller, delay).to_json()

