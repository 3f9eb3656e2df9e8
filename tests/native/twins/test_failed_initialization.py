"""A bad parameter, call for call in both flavours through FMPy's raw FMI functions: the same status
of every call and the same logged lines. fmi2ExitInitializationMode answers fmi2Error with the
message naming the parameter, its value and the allowed range; then, as in the native FMI layer's
state "Error", reads answer OK, writes, steps and a second initialisation answer Error with the
native layer's messages, fmi2Terminate and fmi2Reset OK; after the reset the defaults initialise
and step again, with bit-for-bit equal outputs. The host asks for the category logStatusError
only: every refusal is logged under it (pythonfmu loader patch item 10)."""

from __future__ import annotations

import math
from ctypes import c_char_p, c_double, c_int, c_uint

import pytest

from orchestration import FmuComponent

TE = 2.5e-3
ERROR_STATE = "is not allowed in state Error (a failed initialisation or step)"

CASES = {
    "mass out of range": ("OrthoglidePlant", "platform_mass", -1.0,
                          "parameter platform_mass = -1.0 kg is outside the allowed range [0.0, 100.0] kg"),
    "NaN friction": ("OrthoglidePlant", "viscous_friction", math.nan,
                     "parameter viscous_friction = nan N.s/m must be a finite number"),
    "integer out of range": ("OrthoglidePlant", "seed", -3,
                             "parameter seed = -3 is outside the allowed range [0, 2147483647]"),
    "legs too short": ("OrthoglidePlant", "leg_length", 0.15,
                       "leg_length_1 = 0.15 m is too short for the workspace: it must exceed 0.179294 m"),
    "start outside the cube": ("OrthoglidePlant", "initial_y", 0.1,
                               "initial_position_y = 0.1 m is outside the workspace cube"),
    "negative force limit": ("CtcController", "force_limit", -5.0,
                             "parameter force_limit = -5.0 N is outside the allowed range [0.0, 100000.0] N"),
    "missing rst_file": ("GpcController", "rst_file", "/nonexistent/design.json",
                         "rst_file = '/nonexistent/design.json'"),
    "start delay too short": ("TrajectoryGenerator", "start_delay", 0.0, "start_delay = 0.0 s is too short"),
}


_SETTERS = {"Real": ("fmi2SetReal", c_double, float), "Integer": ("fmi2SetInteger", c_int, int),
            "String": ("fmi2SetString", c_char_p, lambda text: (text or "").encode())}


def _calls(fmu, name, value):
    """[(call, status, lines logged)] of the lifecycle after setting `name` to `value`, and the
    outputs read after the good step that follows fmi2Reset."""
    with FmuComponent("x", fmu) as comp:
        comp.instantiate()
        f, c = comp._slave._functions, comp._slave.component
        var = comp.variable(name)
        setter, kind, convert = _SETTERS[var.type]
        vr, bad, good = (c_uint * 1)(var.valueReference), (kind * 1)(convert(value)), (kind * 1)(convert(var.start))
        outputs = [v.valueReference for v in comp.model_description.modelVariables
                   if v.causality == "output" and v.type == "Real"]
        out_vr, out = (c_uint * len(outputs))(*outputs), (c_double * len(outputs))()
        record = []

        def call(label, function, *args):
            start = len(comp.log)
            record.append((label, f[function](c, *args), comp.log[start:]))

        # errors only: the loader logged its refusals under no category, which this filter drops
        call("log errors", "fmi2SetDebugLogging", 1, 1, (c_char_p * 1)(b"logStatusError"))
        call("set bad", setter, vr, 1, bad)
        for attempt in ("", " again"):
            call("setup" + attempt, "fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0)
            call("enter" + attempt, "fmi2EnterInitializationMode")
            call("exit" + attempt, "fmi2ExitInitializationMode")
            call("get" + attempt, "fmi2GetReal", out_vr, len(outputs), out)
            call("set good" + attempt, setter, vr, 1, good)
            call("step" + attempt, "fmi2DoStep", 0.0, TE, 1)
        call("terminate", "fmi2Terminate")
        call("reset", "fmi2Reset")  # back to the start values: good ones
        call("setup after reset", "fmi2SetupExperiment", 0, 0.0, 0.0, 0, 0.0)
        call("enter after reset", "fmi2EnterInitializationMode")
        call("exit after reset", "fmi2ExitInitializationMode")
        call("step after reset", "fmi2DoStep", 0.0, TE, 1)
        call("get after reset", "fmi2GetReal", out_vr, len(outputs), out)
        call("terminate after reset", "fmi2Terminate")
        return record, list(out), setter


@pytest.mark.parametrize("case", CASES)
def test_a_bad_parameter_gives_the_native_statuses_and_log_call_for_call(fmu_dir, native_fmu_dir, case):
    model, name, value, message = CASES[case]
    python, python_out, setter = _calls(fmu_dir / f"{model}.fmu", name, value)
    native, native_out, _ = _calls(native_fmu_dir / f"{model}.fmu", name, value)
    assert [(label, status) for label, status, _ in python] == [(label, status) for label, status, _ in native]
    assert [lines for _, _, lines in python] == [lines for _, _, lines in native]  # line for line
    statuses = {label: status for label, status, _ in native}
    assert statuses["exit"] == 3 and statuses["step"] == 3 and statuses["set good"] == 3  # Error
    assert statuses["get"] == statuses["terminate"] == statuses["reset"] == 0
    assert statuses["get again"] == 0
    assert {statuses[k] for k in statuses if k.endswith("again") and k != "get again"} == {3}
    assert {statuses[k] for k in statuses if k.endswith("after reset")} == {0}
    log = dict((label, lines) for label, _, lines in native)
    assert len(log["exit"]) == 1 and log["exit"][0].startswith("[ERROR] ") and message in log["exit"][0]
    assert log["step"] == [f"[ERROR] cannot step: {log['exit'][0][len('[ERROR] '):]}"]
    assert log["set good"] == [f"[ERROR] {model} 'x': {setter} {ERROR_STATE}"]
    assert python_out == native_out and all(math.isfinite(v) for v in native_out)
