"""The native CTC, GPC and RGPC controllers against their pythonfmu twins: interface, the forces
sample by sample on the same input sequences (ordered and Jacobi access patterns, both built-in
designs, force limit, a user design from ``rst_file``), and refusals with the same messages."""

import math

import numpy as np
import pytest
from fmpy.validation import validate_fmu

from native_helpers import assert_same_interface, errors, relative_difference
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


def test_coefficient_limit_is_the_same_in_both_flavours():
    from pathlib import Path

    from orthoglide_control.rst import MAX_COEFFICIENTS

    header = (Path(__file__).resolve().parents[2] / "native" / "controller" / "rst.h").read_text()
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
    # the paper's GPC is unstable with one extra sample of loop delay (|z| = 1.009, DESIGN.md §3)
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


def test_non_finite_input_gives_nan_and_a_refused_step(twins):
    for fmu in twins:
        with FmuComponent("controller", fmu) as ctrl:
            ctrl.instantiate()
            ctrl.initialize(0.0)
            values = inputs(0)
            values[4] = math.nan
            ctrl.set_real(ctrl.value_references(INPUTS), values)
            assert all(math.isnan(f) for f in ctrl.get_real(ctrl.value_references(FORCES)))
            with pytest.raises(FmuError):
                ctrl.do_step(0.0, TE)
            assert any("input q_meas_2 = nan m must be finite" in line for line in errors(ctrl.log))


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
