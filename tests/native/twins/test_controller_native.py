"""The native CTC, GPC and RGPC controllers against their pythonfmu twins: interface, the forces
sample by sample on the same input sequences (ordered and Jacobi access patterns, both built-in
designs, force limit, a user design from ``rst_file``), and refusals with the same messages."""

import json
import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from native_helpers import assert_same_interface, errors, hostile_rst_files, relative_difference
from native_helpers import twins as twin_fmus
from orchestration import FmuComponent, FmuError
from orthoglide_control.designs import design

TE = 2.5e-3
L0 = 0.31058
INPUTS = [f"{p}_{i}" for p in ("q_ref_preview", "q_meas", "qd_meas") for i in (1, 2, 3)]
FORCES = ["force_1", "force_2", "force_3"]
CONTROLLERS = ("CtcController", "GpcController", "RgpcController")


@pytest.fixture(scope="module", params=CONTROLLERS)
def twins(request, fmu_dir, native_fmu_dir):
    """(pythonfmu FMU, native FMU) of one controller."""
    return twin_fmus(request.param, fmu_dir, native_fmu_dir)


def inputs(k):
    """A deterministic, smooth-plus-jitter input sample k: r(t+P) [m], q [m], qd [m/s]."""
    t = k * TE
    r = [L0 + 0.01 * math.sin(2.0 * t + i) for i in range(3)]
    q = [L0 + 0.01 * math.sin(2.0 * t - 0.02 + i) + 1e-5 * math.sin(37.0 * k + i) for i in range(3)]
    qd = [0.02 * math.cos(2.0 * t - 0.02 + i) + 1e-3 * math.cos(53.0 * k + i) for i in range(3)]
    return r + q + qd


def drive(fmu, steps, parameters=None, jacobi=False):
    """Forces read at each communication point: ordered (inputs set, outputs read, step) or
    Jacobi (outputs read before the inputs of the point are set). Array (steps, 3)."""
    rows = []
    with FmuComponent("controller", fmu) as ctrl:
        ctrl.instantiate()
        ctrl.set_parameters(parameters or {})
        ctrl.initialize(0.0)
        vin, vout = ctrl.value_references(INPUTS), ctrl.value_references(FORCES)
        for k in range(steps):
            if jacobi:
                rows.append(ctrl.get_real(vout))
                ctrl.set_real(vin, inputs(k))
            else:
                ctrl.set_real(vin, inputs(k))
                rows.append(ctrl.get_real(vout))
            ctrl.do_step(k * TE, TE)
    return np.array(rows)


def test_native_validates(twins):
    assert validate_fmu(str(twins[1])) == []


def test_same_interface(twins):
    deps = assert_same_interface(*twins)
    assert deps and all(d == INPUTS for _, d in deps)  # direct feedthrough from every input


@pytest.mark.parametrize("parameters, jacobi", [
    ({}, False),
    ({}, True),
    ({"loop_delay_steps": 1, "preview_steps": 11}, True),
    ({"force_limit": 60.0}, False),
    ({"preview_steps": 12, "platform_mass": 3.3, "coulomb_friction": 16.0, "viscous_friction": 32.0}, False),
])
def test_forces_equal_the_python_flavour_sample_by_sample(twins, parameters, jacobi):
    python, native = (drive(fmu, 400, parameters, jacobi) for fmu in twins)
    assert relative_difference(native, python) <= 1e-12
    assert np.ptp(python, axis=0).max() > 1.0  # the law moved the forces
    if "force_limit" in parameters:
        assert np.abs(python).max() == parameters["force_limit"]  # and the saturation was reached


def test_user_design_from_rst_file(twins, tmp_path):
    # a slower CTC than the built-in one, written by the design library as `orthoglide design --json` does
    path = tmp_path / "slow_ctc.json"
    path.write_text(design("ctc", omega_r=30.0).to_json())
    parameters = {"rst_file": str(path)}
    python, native = (drive(fmu, 300, parameters) for fmu in twins)
    builtin = drive(twins[1], 300)
    assert relative_difference(native, python) <= 1e-12
    assert np.abs(native - builtin).max() > 1.0  # the file's design was used


@pytest.mark.parametrize("key, where", [
    ('"\\u0052"', '"R"'),  # R and Te through \u escapes: the keys R and Te in both flavours
    ('"T\\u0065"', '"Te"'),
    ('"coun\\ts"', None),  # an escaped tab, after the true counts: not the key counts, skipped by both
    ('"R\\u0000"', None),  # not R either
])
def test_escaped_keys_mean_in_the_native_reader_what_they_mean_in_python(twins, tmp_path, key, where):
    text = design("ctc", omega_r=30.0).to_json()
    text = text.replace(f"{where}:", f"{key}:", 1) if where else f"{text[:-1]}, {key}: [9, 9, 9]}}"
    path = tmp_path / "escaped.json"
    path.write_text(text)
    assert f"{key}:" in path.read_text()
    python, native = (drive(fmu, 50, {"rst_file": str(path)}) for fmu in twins)
    assert relative_difference(native, python) <= 1e-12


def test_coefficient_limit_is_the_same_in_both_flavours():
    from native_fmus.models import NATIVE_ROOT
    from orthoglide_control.rst import MAX_COEFFICIENTS

    header = (NATIVE_ROOT / "controller" / "rst.h").read_text()
    assert f"#define RST_MAX_COEFFS {MAX_COEFFICIENTS} " in header


def test_longest_design_the_design_command_makes_runs_in_both_flavours(tmp_path, fmu_dir, native_fmu_dir):
    # GPC with N2 = 100 (the largest horizon `orthoglide design` accepts): T has 100 coefficients
    rst = design("gpc", N2=100)
    assert len(rst.T) == 100
    path = tmp_path / "gpc_n2_100.json"
    path.write_text(rst.to_json())
    parameters = {"rst_file": str(path), "preview_steps": 100}
    python, native = (drive(folder / "GpcController.fmu", 200, parameters) for folder in (fmu_dir, native_fmu_dir))
    assert relative_difference(native, python) <= 1e-12


def refusal_messages(twins, parameters, step=True):
    messages = []
    for fmu in twins:
        with FmuComponent("controller", fmu) as ctrl:
            ctrl.instantiate()
            ctrl.set_parameters(parameters)
            with pytest.raises(FmuError):
                ctrl.initialize(0.0)
            if step:
                with pytest.raises(FmuError, match="fmi2DoStep"):
                    ctrl.do_step(0.0, TE)
            messages.append(errors(ctrl.log)[0])
    return messages


@pytest.mark.parametrize("parameters", [
    {"sample_time": 1e-3},
    {"platform_mass": 0.0},
    {"leg_length": 0.15},
    {"loop_delay_steps": 2},
    {"force_limit": -1.0},
    {"friction_velocity": float("inf")},
    {"rst_file": "/nonexistent/design.json"},
])
def test_bad_parameters_are_refused_with_the_python_message(twins, parameters):
    python, native = refusal_messages(twins, parameters)
    assert native == python
    assert len(native) > 40


@pytest.mark.parametrize("name", ["GpcController", "RgpcController"])
def test_preview_shorter_than_the_anticipation_is_refused(fmu_dir, native_fmu_dir, name):
    python, native = refusal_messages((fmu_dir / f"{name}.fmu", native_fmu_dir / f"{name}.fmu"), {"preview_steps": 9})
    assert native == python
    assert "preview_steps = 9 is too small for this design: its T uses r(t + 10)" in native


def test_unstable_user_design_is_refused_with_the_python_message(twins, tmp_path):
    # the paper's GPC is unstable with one extra sample of loop delay (|z| = 1.009, docs/design.md §6)
    path = tmp_path / "gpc.json"
    path.write_text(design("gpc").to_json())
    python, native = refusal_messages(twins, {"rst_file": str(path), "loop_delay_steps": 1})
    assert native == python
    assert "is unstable (largest pole |z| = 1.0091, must be < 1)" in native


@pytest.mark.parametrize("text", ['{"R": [1.0], "S": [0.0], "T": [1.0], "Te": 0.0025}',
                                  '{"R": [1.0], "S": [1.0], "T": [], "Te": 0.0025}',
                                  '{"R": [1.0], "S": [1.0], "T": [1.0]}',
                                  '{"R": [1.0], "S": [1.0], "T": [1.0], "Te": 0.0025, "T_lead": -1}',
                                  '{"R": [1.0], "S": [1.0], "T": [' + ", ".join(["0.0"] * 129) + '], "Te": 0.0025}'])
def test_invalid_user_design_is_refused_with_the_python_message(twins, tmp_path, text):
    path = tmp_path / "bad.json"
    path.write_text(text)
    python, native = refusal_messages(twins, {"rst_file": str(path)})
    assert native.split(": RST data lacks")[0] == python.split(": RST data lacks")[0]  # Python also lists the keys
    assert "is not a valid RST design: " in native


@pytest.mark.parametrize("text", ['{"R": [1.0,', "not json", "", '[1, 2]', '{"R": [1.0], "S": [1.0], "T": [1.0], '
                                  '"Te": 0.0025, "design": {"nested": [1, {"a": null}]}} extra'])
def test_malformed_user_design_is_refused(twins, tmp_path, text):
    path = tmp_path / "bad.json"
    path.write_text(text)
    (message,) = refusal_messages((twins[1],), {"rst_file": str(path)})
    assert f"rst_file = '{path}' is not a valid RST design: " in message


def test_hostile_rst_files_are_refused_by_both_flavours(fmu_dir, native_fmu_dir, tmp_path):
    twins = (fmu_dir / "CtcController.fmu", native_fmu_dir / "CtcController.fmu")  # one reader in all three
    for path in hostile_rst_files(tmp_path).values():
        python, native = refusal_messages(twins, {"rst_file": str(path)}, step=False)
        for message in (python, native):
            assert f"rst_file = '{path}' is not " in message, message[:300]


def _refused_read_and_step(fmu, index, value, parameters=None):
    """Read the forces of a sample at rest, set input `index` to `value`, read twice and step (all
    refused), then set the sample again, read, step and terminate: (text of the refused read, the
    lines the reads logged, log of the refused step, forces before, forces after the refusal)."""
    with FmuComponent("controller", fmu) as ctrl:
        ctrl.instantiate()
        ctrl.set_parameters(parameters or {})
        ctrl.initialize(0.0)
        vin, vout = ctrl.value_references(INPUTS), ctrl.value_references(FORCES)
        ctrl.set_real(vin, inputs(0))
        before = ctrl.get_real(vout)
        values = inputs(0)
        values[index] = value
        ctrl.set_real(vin, values)
        start = len(ctrl.log)
        with pytest.raises(FmuError) as read:
            ctrl.get_real(vout)
        with pytest.raises(FmuError):
            ctrl.get_real(vout)
        logged = len(ctrl.log)
        with pytest.raises(FmuError, match=r"fmi2DoStep failed at t = .* s: the FMU returned Discard \(status 2\)"):  # Discard, state kept
            ctrl.do_step(0.0, TE)
        step = errors(ctrl.log[logged:])
        ctrl.set_real(vin, inputs(0))  # the host corrects the input: the instance goes on
        after = ctrl.get_real(vout)
        ctrl.do_step(0.0, TE)
        ctrl._slave.terminate()  # FMPy raises unless OK
        ctrl._initialized = False
        return str(read.value), ctrl.log[start:logged], step, before, after


# No force leaves with OK unless finite, and none is saturated out of a bad input: a non-finite
# input, or one beyond the inputs' sanity bounds, refuses the read (fmi2Error) and the step
# (fmi2Discard) with the same messages naming the input and its value, in both flavours; at the
# force limit too. The instance stays usable: the same sample set again gives the same forces.
@pytest.mark.parametrize("index, value, message", [
    (4, math.nan, "input q_meas_2 = nan m must be finite"),
    (0, math.inf, "input q_ref_preview_1 = inf m must be finite"),
    (8, -math.inf, "input qd_meas_3 = -inf m/s must be finite"),
    (3, 1e10, "input q_meas_1 = 10000000000.0 m is outside the allowed range [-10.0, 10.0] m"),
    (6, 1e150, "input qd_meas_1 = 1e+150 m/s is outside the allowed range [-100.0, 100.0] m/s"),
    (0, 1e308, "input q_ref_preview_1 = 1e+308 m is outside the allowed range [-10.0, 10.0] m"),
    (3, 5.0, "joint vector q = (5, "),  # finite and in bounds, but no pose of the robot
])
@pytest.mark.parametrize("force_limit", [0.0, 400.0])
def test_a_bad_input_refuses_the_read_and_the_step_in_both_flavours(twins, index, value, message, force_limit):
    (python_read, python_log, python_step, python_before, python_after), \
        (native_read, native_log, native_step, native_before, native_after) = (
            _refused_read_and_step(fmu, index, value, {"force_limit": force_limit}) for fmu in twins)
    prefix = f"[ERROR] {twins[1].stem} 'controller': "
    for read in (python_read, native_read):
        assert "fmi2GetReal failed at t = 0 s: the FMU returned Error (status 3)" in read  # Error, never Fatal
    assert native_log[0].startswith(f"{prefix}output failed: ") and message in native_log[0]
    assert native_log[1:] == [f"{prefix}fmi2GetReal: output force_1 = nan N is not finite: refused"] * 2
    assert python_log == native_log  # the reason once for these inputs, then each refusal
    assert len(native_step) == len(python_step) == 1 and message in native_step[0]
    assert python_step[0].split(": ", 1)[1] == native_step[0].split(": ", 1)[1]  # the same message
    assert python_after == python_before and native_after == native_before  # the refusal left no trace
    assert relative_difference(np.array(native_after), np.array(python_after)) <= 1e-12


def test_an_overflowing_law_is_refused_never_clamped(twins, tmp_path):
    # the built-in CTC with every coefficient scaled by 1e303: the same law on paper (and the same
    # closed-loop poles), but T(z) r overflows for a reference of 10 m, the inputs' bound
    data = json.loads(design("ctc").to_json())
    for name in ("R", "S", "T"):
        data[name] = [c * 1e303 for c in data[name]]
    path = tmp_path / "overflow.json"
    path.write_text(json.dumps(data))
    reads = []
    for fmu in twins:
        with FmuComponent("controller", fmu) as ctrl:
            ctrl.instantiate()
            ctrl.set_parameters({"rst_file": str(path), "force_limit": 400.0})
            ctrl.initialize(0.0)
            ctrl.set_real(ctrl.value_references(INPUTS), [10.0] + inputs(1)[1:])
            with pytest.raises(FmuError) as read:
                ctrl.get_real(ctrl.value_references(FORCES))
            reads.append(str(read.value))
            with pytest.raises(FmuError, match="status 2"):
                ctrl.do_step(0.0, TE)
            (step,) = errors(ctrl.log)[-1:]
            assert "N are not finite for the inputs" in step and "qd_meas = (" in step
    assert all("N are not finite for the inputs q_ref_preview = (" in r for r in reads), reads


def test_wrong_step_size_is_refused_with_the_python_message(twins):
    messages = []
    for fmu in twins:
        with FmuComponent("controller", fmu) as ctrl:
            ctrl.instantiate()
            ctrl.initialize(0.0)
            with pytest.raises(FmuError):
                ctrl.do_step(0.0, 5e-3)
            messages.append(errors(ctrl.log)[-1])
    assert messages[0] == messages[1]
    assert "communication step 0.005 s differs from sample_time = 0.0025 s" in messages[1]


def test_reset_returns_to_the_start_values(twins):
    with FmuComponent("controller", twins[1]) as ctrl:
        ctrl.instantiate()
        ctrl.initialize(0.0)
        vin, vout = ctrl.value_references(INPUTS), ctrl.value_references(FORCES)
        first = []
        for k in range(5):
            ctrl.set_real(vin, inputs(k))
            first.append(ctrl.get_real(vout))
            ctrl.do_step(k * TE, TE)
        ctrl.reset()
        ctrl.initialize(0.0)
        again = []
        for k in range(5):
            ctrl.set_real(vin, inputs(k))
            again.append(ctrl.get_real(vout))
            ctrl.do_step(k * TE, TE)
    assert first == again
