"""The FMI 3 layer under misuse, built with -fsanitize=address,undefined: NULL arguments, unknown
value references, wrong types and value counts, calls in the wrong state, bad step sizes, absent
capabilities and a bad parameter give fmi3Error (or a NULL instance) with a logged message, never a
crash or a sanitizer report; the sanitized plant steps like the shipped binary."""

from __future__ import annotations

import os
import subprocess

import pytest
from fmpy import read_model_description

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus.compiler import find_c_compiler
from native_helpers import HOSTS, SANITIZE, compile_host, run_host, run_misuse, unzip, value_reference

HOST = HOSTS / "fmi3_host.c"
OK, DISCARD, ERROR = 0, 2, 3


@pytest.fixture(scope="module")
def sanitized(native_fmi3_fmu_dir, tmp_path_factory):
    """(host, library, token, resource path, model description) of the FMI 3 plant built with
    sanitizers from the FMU's own sources/."""
    folder = unzip(native_fmi3_fmu_dir / "OrthoglidePlant.fmu", tmp_path_factory.mktemp("asan3") / "fmu")
    sources = folder / "sources"
    library = folder / "OrthoglidePlant_asan.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-fPIC", "-shared",
                    *SANITIZE, "-I.", "-o", str(library), *sorted(p.name for p in sources.glob("*.c")), "-lm"],
                   cwd=sources, check=True, capture_output=True, text=True)
    host = compile_host(HOST, folder / "fmi3_host_asan", SANITIZE)
    md = read_model_description(str(folder))
    return host, library, md.guid, str(folder / "resources") + os.sep, md


@pytest.fixture(scope="module")
def misuse(sanitized):
    host, library, token, resources, md = sanitized
    return run_misuse(host, library, token, resources, value_reference(md, "platform_mass"), -1.0,
                      value_reference(md, "force_1"), value_reference(md, "q_1"), value_reference(md, "time"))


REFUSED_INSTANTIATIONS = ("instantiate_wrong_token", "instantiate_null_name", "instantiate_null_token_no_logger",
                          "instantiate_event_mode", "instantiate_null_intermediate", "instantiate_model_exchange")
ERRORS = ("null_instance_enter", "null_instance_get_float64", "null_instance_do_step", "null_instance_reset",
          "do_step_before_initialization", "get_float64_before_initialization", "exit_without_enter",
          "terminate_before_initialization", "set_float64_null_vr", "set_float64_null_values",
          "set_float64_wrong_value_count", "set_float64_unknown_vr", "set_float64_output", "set_int32_on_float64",
          "get_string_on_float64", "set_string_null_value", "get_uint8_on_float64", "get_clock_on_float64",
          "debug_logging_unknown_category", "debug_logging_null_categories", "enter_stop_before_start",
          "get_fmu_state_null", "enter_event_mode", "get_float64_null_values", "get_float64_unknown_vr",
          "set_fixed_parameter_in_step_mode", "enter_step_mode", "do_step_zero", "do_step_negative", "do_step_nan",
          "do_step_infinite", "do_step_wrong_time", "do_step_null_outputs", "set_time", "enter_twice",
          "exit_with_bad_parameter", "do_step_after_failed_initialization")
OKS = ("set_float64_zero_count_null_arrays", "enter", "exit", "do_step_good", "get_time", "reset",
       "set_bad_parameter", "enter_with_bad_parameter", "get_float64_after_failed_initialization",
       "terminate_after_failure")


def test_refused_instantiations_return_null(misuse):
    statuses, _ = misuse
    assert {name: statuses[name] for name in REFUSED_INSTANTIATIONS} == {name: "1" for name in REFUSED_INSTANTIATIONS}
    assert statuses["instantiated"] == "1"


@pytest.mark.parametrize("case", ERRORS)
def test_misuse_is_an_error(misuse, case):
    assert misuse[0][case] == str(ERROR)


@pytest.mark.parametrize("case", OKS)
def test_correct_calls_still_succeed(misuse, case):
    assert misuse[0][case] == str(OK)


def test_the_fmu_remains_usable_after_refused_calls(misuse):
    statuses, _ = misuse
    assert statuses["last_successful_time_value"] == "0.0025000000000000001"  # the good step after the bad ones
    assert statuses["time_value"] == "0.0025000000000000001"  # the independent variable [s]


EXPECTED_MESSAGES = (
    "instantiation token {nope} does not match this binary's",
    "fmi3InstantiateCoSimulation needs a non-empty instance name",
    "eventModeUsed = true, but this FMU has no Event Mode",
    "NULL requiredIntermediateVariables array for 3 variables",
    "this FMU supports co-simulation only (fmi3InstantiateModelExchange)",
    "fmi3DoStep is not allowed in state Instantiated",
    "fmi3GetFloat64 is not allowed in state Instantiated",
    "fmi3SetFloat64 called with a NULL value-reference array for 1 variables",
    "fmi3SetFloat64 called with a NULL value array",
    "fmi3SetFloat64: 2 values for 1 value references",
    "fmi3SetFloat64: unknown value reference 100000 (this FMU has 0..45)",
    "fmi3SetFloat64: q_1 is an output and cannot be set",
    "fmi3SetInt32: value reference 0 is force_1, a Float64 variable",
    "fmi3GetUInt8: value reference 0 is force_1, a Float64 variable",
    "fmi3SetDebugLogging: unknown log category noSuchCategory",
    "fmi3GetFMUState called with a NULL FMUState pointer",
    "fmi3EnterEventMode is not supported by this FMU",
    "fmi3SetFloat64: platform_mass cannot be set in state Step Mode (a fixed parameter is set before initialisation)",
    "communication step size 0 s must be finite and > 0",
    "communication step size -0.001 s must be finite and > 0",
    "communication step size nan s must be finite and > 0",
    "communication step size inf s must be finite and > 0",
    "fmi3DoStep at t = 0.5 s, but the previous step ended at t = 0 s",
    "fmi3DoStep called with a NULL output pointer",
    "fmi3SetFloat64: time is the independent variable and cannot be set",
    "fmi3EnterInitializationMode is not allowed in state Step Mode",
    "parameter platform_mass = -1.0 kg is outside the allowed range [0.0, 100.0] kg",
    "cannot step: parameter platform_mass = -1.0 kg is outside the allowed range [0.0, 100.0] kg",
)


@pytest.mark.parametrize("text", EXPECTED_MESSAGES)
def test_each_refusal_is_logged(misuse, text):
    _, log = misuse
    assert any(text in line and line.startswith(f"log {ERROR} ") for line in log), "\n".join(log)


def test_sanitized_plant_steps_like_the_shipped_binary(sanitized, native_fmi3_fmu_dir, tmp_path):
    host, library, token, resources, md = sanitized
    args = ["40", "2.5e-3", f"p:{value_reference(md, 'position_noise_variance')}=1e-8", f"i:{value_reference(md, 'force_2')}=100.0",
            f"i:{value_reference(md, 'force_1')}=-15.0", *(f"o:{value_reference(md, n)}" for n in ("q_1", "q_2", "q_meas_3", "y", "time"))]
    sanitized_run = run_host(host, "run", library, token, resources, *args)
    assert sanitized_run.returncode == 0, sanitized_run.stderr
    assert "Sanitizer" not in sanitized_run.stderr and "runtime error" not in sanitized_run.stderr
    plain_host = compile_host(HOST, tmp_path / "fmi3_host")
    folder = unzip(native_fmi3_fmu_dir / "OrthoglidePlant.fmu", tmp_path / "fmu")
    shipped = run_host(plain_host, "run", folder / "binaries" / "x86_64-linux" / "OrthoglidePlant.so", token,
                   str(folder / "resources") + os.sep, *args)
    assert shipped.returncode == 0, shipped.stderr
    rows = [list(map(float, line.split())) for line in shipped.stdout.splitlines()]
    assert len(rows) == 41 and rows[-1][1] > rows[0][1] + 1e-3  # the y carriage rose [m]
    assert rows[-1][-1] == pytest.approx(0.1)  # time [s] after 40 steps of 2.5 ms
    assert shipped.stdout == sanitized_run.stdout
