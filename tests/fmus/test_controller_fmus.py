"""The CTC, GPC and RGPC controller FMUs through FMPy, closing the loop on a double integrator."""

import json
import math

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from orchestration import FmuComponent, FmuError
from orthoglide_control import RstFilter
from orthoglide_control.designs import design
from orthoglide_model import RobotParameters, inverse_dynamics, mass_matrix

CONTROLLERS = ("CtcController", "GpcController", "RgpcController")
NAMES = {"CtcController": "ctc", "GpcController": "gpc", "RgpcController": "rgpc"}
INPUTS = [f"q_ref_preview_{i}" for i in (1, 2, 3)] + [f"q_meas_{i}" for i in (1, 2, 3)] + \
         [f"qd_meas_{i}" for i in (1, 2, 3)]
FORCES = ["force_1", "force_2", "force_3"]
TE = 2.5e-3
P = 10
L = RobotParameters.nominal().leg_length_1
NOMINAL = RobotParameters.nominal()


def step_reference(k):
    return L + (1e-3 if k >= 20 else 0.0)


def ramp_reference(k):
    return L + 0.05 * TE * max(0, k - 20)


def close_loop_on_double_integrator(fmu, reference, steps=200, parameters=None, delay=0):
    """Controller FMU -> forces -> w = A(q)⁻¹(Γ - h) -> exact ZOH double integrator per axis."""
    q = [L, L, L]
    qd = [0.0, 0.0, 0.0]
    pending = []  # forces waiting for the extra loop delay
    ws, qs = [], []
    with FmuComponent("controller", fmu) as ctrl:
        ctrl.instantiate()
        ctrl.set_parameters(parameters or {})
        in_vr, out_vr = ctrl.value_references(INPUTS), ctrl.value_references(FORCES)
        ctrl.initialize(0.0)
        for k in range(steps):
            r = reference(k + P)
            ctrl.set_real(in_vr, [r, r, r, *q, *qd])
            forces = ctrl.get_real(out_vr)
            ctrl.do_step(k * TE, TE)
            pending.append(forces)
            forces = pending.pop(0) if len(pending) > delay else [float("nan")] * 3
            if math.isnan(forces[0]):
                forces = list(inverse_dynamics(q, qd, (0.0, 0.0, 0.0), NOMINAL))
            h = inverse_dynamics(q, qd, (0.0, 0.0, 0.0), NOMINAL)
            w = np.linalg.solve(np.array(mass_matrix(q, NOMINAL)), np.subtract(forces, h))
            ws.append(w)
            qs.append(list(q))
            q = [q[i] + qd[i] * TE + 0.5 * w[i] * TE * TE for i in range(3)]
            qd = [qd[i] + w[i] * TE for i in range(3)]
    return np.array(qs), np.array(ws)


def rst_on_double_integrator(rst, reference, steps=200):
    """The same loop with the RST difference equation run directly (one axis)."""
    f = RstFilter(rst, P)
    f.reset(L, reference(P))
    q, qd, ws = L, 0.0, []
    for k in range(steps):
        r = reference(k + P)
        w = f.output(q, r)
        f.commit(q, r)
        ws.append(w)
        q, qd = q + qd * TE + 0.5 * w * TE * TE, qd + w * TE
    return np.array(ws)


@pytest.mark.parametrize("name", CONTROLLERS)
def test_validates_and_declares_feedthrough(fmu_dir, name):
    fmu = str(fmu_dir / f"{name}.fmu")
    assert validate_fmu(fmu) == []
    md = read_model_description(fmu)
    for out in md.outputs:
        assert sorted(v.name for v in out.dependencies) == sorted(INPUTS)
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False  # a fixed-rate RST law


def test_identical_io_across_the_three_controllers(fmu_dir):
    def io(name):
        md = read_model_description(str(fmu_dir / f"{name}.fmu"))
        return sorted((v.name, v.causality, v.type, v.unit) for v in md.modelVariables
                      if v.causality in ("input", "output"))

    reference = io("CtcController")
    assert len(reference) == 12
    assert all(io(n) == reference for n in CONTROLLERS[1:])


@pytest.mark.parametrize("name", CONTROLLERS)
@pytest.mark.parametrize("reference", [step_reference, ramp_reference], ids=["step", "ramp"])
def test_tracks_with_no_extra_delay(fmu_dir, name, reference):
    qs, ws = close_loop_on_double_integrator(fmu_dir / f"{name}.fmu", reference)
    expected = rst_on_double_integrator(design(NAMES[name]), reference)
    for axis in range(3):
        assert ws[:, axis] == pytest.approx(expected, rel=1e-7, abs=1e-6)
    target = np.array([reference(k) for k in range(len(qs))])
    error = np.abs(qs[-40:, 0] - target[-40:])
    assert error.max() < (2e-6 if reference is step_reference else 2e-5)


def test_delay_aware_gpc_needs_the_longer_preview(fmu_dir):
    with FmuComponent("controller", fmu_dir / "GpcController.fmu") as ctrl:
        ctrl.instantiate()
        ctrl.set_parameters({"loop_delay_steps": 1, "preview_steps": 10})
        with pytest.raises(FmuError, match=r"preview_steps = 10 is too small .* must be >= 11"):
            ctrl.initialize(0.0)


@pytest.mark.parametrize("parameters, pattern", [
    ({"sample_time": math.nan}, r"sample_time = nan s must be a finite number"),
    ({"sample_time": -1e-3}, r"sample_time = -0.001 s is outside the allowed range"),
    ({"preview_steps": 500}, r"preview_steps = 500 is outside the allowed range \[0, 100\]"),
    ({"preview_steps": 5}, r"preview_steps = 5 is too small"),
    ({"platform_mass": -3.0}, r"platform_mass = -3.0 kg is outside"),
    ({"rst_file": "/nonexistent.json"}, r"rst_file = '/nonexistent.json' is not a file"),
])
def test_bad_parameters_are_named(fmu_dir, parameters, pattern):
    with FmuComponent("controller", fmu_dir / "GpcController.fmu") as ctrl:
        ctrl.instantiate()
        ctrl.set_parameters(parameters)
        with pytest.raises(FmuError, match=pattern):
            ctrl.initialize(0.0)


def _write(tmp_path, data):
    path = tmp_path / "rst.json"
    path.write_text(json.dumps(data))
    return str(path)


def test_unstable_or_misshaped_rst_files_are_refused(fmu_dir, tmp_path):
    good = design("ctc").to_dict()
    unstable = dict(good, R=[-x for x in good["R"]], T=[-x for x in good["T"]])
    misshaped = dict(good, S=[])
    for data, pattern in ((unstable, r"unstable \(largest pole \|z\| = "),
                          (misshaped, r"not a valid RST design: S must have at least one coefficient")):
        with FmuComponent("controller", fmu_dir / "CtcController.fmu") as ctrl:
            ctrl.instantiate()
            ctrl.set_parameters({"rst_file": _write(tmp_path, data)})
            with pytest.raises(FmuError, match=pattern):
                ctrl.initialize(0.0)


def test_a_user_rst_file_is_used(fmu_dir, tmp_path):
    retuned = design("ctc", omega_r=30.0)
    path = _write(tmp_path, retuned.to_dict())
    qs, ws = close_loop_on_double_integrator(fmu_dir / "CtcController.fmu", step_reference,
                                             parameters={"rst_file": path})
    assert ws[:, 0] == pytest.approx(rst_on_double_integrator(retuned, step_reference), rel=1e-7, abs=1e-6)


def test_wrong_step_size_and_nan_measurements_are_refused(fmu_dir):
    with FmuComponent("controller", fmu_dir / "CtcController.fmu") as ctrl:
        ctrl.instantiate()
        ctrl.initialize(0.0)
        with pytest.raises(FmuError, match=r"(?s)communication step 0.001 s differs from sample_time"):
            ctrl.do_step(0.0, 1e-3)
    with FmuComponent("controller", fmu_dir / "CtcController.fmu") as ctrl:
        ctrl.instantiate()
        ctrl.initialize(0.0)
        ctrl.set_real(ctrl.value_references(["q_meas_2"]), [math.nan])
        with pytest.raises(FmuError, match=r"(?s)status 3.*input q_meas_2 = nan m must be finite.*output force_1 "
                                           r"= nan N is not finite: refused"):  # never OK with a NaN; Error
            ctrl.get_real(ctrl.value_references(FORCES))
        with pytest.raises(FmuError, match=r"(?s)input q_meas_2 = nan m must be finite"):
            ctrl.do_step(0.0, TE)


def test_jacobi_reading_sees_the_committed_sample(fmu_dir):
    """Read after do_step without new inputs: the last committed forces (one sample later)."""
    with FmuComponent("controller", fmu_dir / "GpcController.fmu") as ctrl:
        ctrl.instantiate()
        ctrl.initialize(0.0)
        in_vr, out_vr = ctrl.value_references(INPUTS), ctrl.value_references(FORCES)
        ctrl.set_real(in_vr, [L + 1e-3] * 3 + [L] * 3 + [0.0] * 3)
        fresh = ctrl.get_real(out_vr)
        ctrl.do_step(0.0, TE)
        assert ctrl.get_real(out_vr) == fresh
        ctrl.set_real(in_vr, [L + 1e-3] * 3 + [L] * 3 + [0.0] * 3)
        assert ctrl.get_real(out_vr) != fresh
