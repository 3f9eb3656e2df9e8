"""The bad-input suite of the pythonfmu FMUs, twin of fmu_host's ``hostile`` mode for the native
ones (tests/native/conformance/test_fmi_layer.py): every Real input set to NaN, ±Inf and ±1e308 in
Step Mode, every Real parameter to NaN, +Inf and 1e308 before initialisation, then the outputs
read, a step, the outputs read again; then steps of 0, < 0, NaN, Inf and 1e9 s. No call answers OK with a
non-finite output, every refused call is logged, and none answers Fatal: a refused read is Error,
and so are a failed initialisation, the steps after it and a bad step size, as in the native
twins (call for call: tests/native/conformance/test_refused_reads_in_a_c_host.py)."""

from __future__ import annotations

import math
import re

import pytest

from orchestration import FmuComponent, FmuError

MODELS = ("OrthoglidePlant", "CtcController", "GpcController", "RgpcController", "TrajectoryGenerator")
INPUT_VALUES = (math.nan, math.inf, -math.inf, 1e308, -1e308)
PARAMETER_VALUES = (math.nan, math.inf, 1e308)
STEP_SIZES = (0.0, -2.5e-3, math.nan, math.inf, 1e9)
TE = 2.5e-3


def _call(comp, record, case, call, function, *args):
    """Run one call: record (case, call, refused, outputs finite, logged anything) and its result."""
    logged = len(comp.log)
    try:
        result = function(*args)
    except FmuError as err:  # a status, or errors the FMU logged during initialisation (status OK)
        status = re.search(r"status (\d)", str(err))
        record.append((case, call, int(status.group(1)) if status else "OK, errors logged", True,
                       len(comp.log) > logged))
        return None
    finite = result is None or all(math.isfinite(v) for v in result)
    record.append((case, call, 0, finite, len(comp.log) > logged))
    return result


def _case(comp, record, case, outputs, parameter=None, value=None, inp=None, step=TE):
    comp.reset()
    if parameter is not None:
        comp.set_parameters({parameter: value})
    _call(comp, record, case, "initialize", comp.initialize, 0.0)
    if inp is not None:
        _call(comp, record, case, "set", comp.set_real, comp.value_references([inp]), [value])
    _call(comp, record, case, "get", comp.get_real, outputs)
    _call(comp, record, case, "step", comp.do_step, 0.0, step)
    _call(comp, record, case, "get", comp.get_real, outputs)


@pytest.mark.parametrize("model", MODELS)
def test_bad_values_never_give_ok_with_a_non_finite_output(fmu_dir, model):
    record = []
    with FmuComponent("twin", fmu_dir / f"{model}.fmu") as comp:
        comp.instantiate()
        variables = comp.model_description.modelVariables
        outputs = comp.value_references([v.name for v in variables if v.causality == "output" and v.type == "Real"])
        for v in variables:
            if v.type != "Real" or v.causality not in ("input", "parameter"):
                continue
            for value in INPUT_VALUES if v.causality == "input" else PARAMETER_VALUES:
                if v.causality == "input":
                    _case(comp, record, f"{v.name}={value!r}", outputs, inp=v.name, value=value)
                else:
                    _case(comp, record, f"{v.name}={value!r}", outputs, parameter=v.name, value=value)
        for h in STEP_SIZES:
            _case(comp, record, f"h={h!r}", outputs, step=h)
    assert len({r[0] for r in record}) >= len(STEP_SIZES) + len(PARAMETER_VALUES)
    assert [r for r in record if r[2] == 0 and not r[3]] == []  # no OK with a non-finite output
    assert [r for r in record if r[2] != 0 and not r[4]] == []  # every refused call logged
    assert [r for r in record if r[2] == 4] == []  # a refusal leaves the instance usable: never Fatal
    if model.endswith("Controller"):  # the forces of a bad input: the read refused with Error
        assert {r[2] for r in record if r[1] == "get"} == {0, 3}
    assert [r for r in record if r[2] == "OK, errors logged"] == []  # a failed initialisation answers Error
    failed = {r[0] for r in record if r[1] == "initialize" and r[2] == 3}
    assert len(failed) >= len(PARAMETER_VALUES)  # the parameters' NaN, +Inf and 1e308
    assert {r[2] for r in record if r[0] in failed and r[1] == "step"} == {3}  # Error, as the native layer
    steps = {r[0]: r[2] for r in record if r[1] == "step" and r[0].startswith("h=")}
    assert steps == {"h=0.0": 3, "h=-0.0025": 3, "h=nan": 3, "h=inf": 3, "h=1000000000.0": 2}, steps
