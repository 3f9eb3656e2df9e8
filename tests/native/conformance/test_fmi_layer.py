"""The shared FMI 2 layer under misuse, every native model built with -fsanitize=address,undefined:
NULL arguments, unknown value references, calls in the wrong state, bad step sizes and a bad
parameter give fmi2Error with a logged message, never a crash or a sanitizer report; a few steps of
each sanitized model equal its shipped binary; the controllers' rst_file JSON reader refuses
hostile files with its message, and reads the valid ones, without a sanitizer report."""

from __future__ import annotations

import math
import re
import subprocess

import pytest
from fmpy import read_model_description

from native_fmus import NATIVE_MODELS
from native_fmus.compiler import find_c_compiler
from native_helpers import HOSTS, SANITIZE, compile_host, hostile_rst_files, run_host, run_misuse, unzip
from native_helpers import value_reference

HOST = HOSTS / "fmu_host.c"
OK, ERROR = 0, 3


MODELS = [m.model_identifier for m in NATIVE_MODELS]


@pytest.fixture(scope="module", params=MODELS)
def sanitized(request, native_fmu_dir, tmp_path_factory):
    """(host, library, guid, resource URI, model description) of a model built with sanitizers."""
    model = request.param
    folder = unzip(native_fmu_dir / f"{model}.fmu", tmp_path_factory.mktemp(f"asan_{model}") / "fmu")
    sources = folder / "sources"
    library = folder / f"{model}_asan.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-fPIC", "-shared",
                    *SANITIZE, "-I.", "-o", str(library), *sorted(p.name for p in sources.glob("*.c")), "-lm"],
                   cwd=sources, check=True, capture_output=True, text=True)
    host = tmp_path_factory.getbasetemp() / "fmu_host_asan"  # one sanitized host for every model
    if not host.exists():
        compile_host(HOST, host, SANITIZE)
    md = read_model_description(str(folder))
    return host, library, md.guid, (folder / "resources").as_uri(), md


def _roles(md):
    """(fixed Real parameter with a lower bound, a value below it, a settable Real, a Real output)."""
    reals = [v for v in md.modelVariables if v.type == "Real"]
    bad = next(v for v in reals if v.causality == "parameter" and v.variability == "fixed" and v.min is not None
               and float(v.min) > -1e300)
    settable = next((v for v in reals if v.causality == "input"), bad)
    output = next(v for v in reals if v.causality == "output")
    return bad, float(bad.min) - 1.0, settable, output


@pytest.fixture(scope="module")
def misuse(sanitized):
    host, library, guid, uri, md = sanitized
    bad, value, settable, output = _roles(md)
    statuses, log = run_misuse(host, library, guid, uri, bad.valueReference, value, settable.valueReference,
                               output.valueReference)
    return statuses, log, md


REFUSED_INSTANTIATIONS = ("instantiate_null_callbacks", "instantiate_wrong_guid", "instantiate_model_exchange",
                          "instantiate_null_name", "instantiate_null_guid_no_logger")
ERRORS = ("null_component_setup", "null_component_enter", "null_component_get_real", "null_component_do_step",
          "null_component_reset", "do_step_before_initialization", "get_real_before_initialization",
          "exit_without_enter", "terminate_before_initialization", "set_real_null_vr", "set_real_null_values",
          "set_real_unknown_vr", "set_real_output", "set_integer_on_real", "get_string_on_real",
          "set_string_null_value", "debug_logging_unknown_category", "debug_logging_null_categories",
          "setup_stop_before_start", "get_fmu_state_null", "cancel_step", "get_real_null_values", "get_real_unknown_vr",
          "set_fixed_parameter_in_step_mode", "do_step_zero", "do_step_negative", "do_step_nan", "do_step_infinite",
          "do_step_wrong_time", "get_real_status_null", "enter_twice", "exit_with_bad_parameter",
          "do_step_after_failed_initialization")
OKS = ("set_real_zero_count_null_arrays", "setup", "enter", "exit", "do_step_good", "last_successful_time", "reset",
       "set_bad_parameter", "setup_again", "enter_with_bad_parameter", "get_real_after_failed_initialization",
       "terminate_after_failure")


def test_refused_instantiations_return_null(misuse):
    statuses = misuse[0]
    assert {name: statuses[name] for name in REFUSED_INSTANTIATIONS} == {name: "1" for name in REFUSED_INSTANTIATIONS}
    assert statuses["instantiated"] == "1"


@pytest.mark.parametrize("case", ERRORS)
def test_misuse_is_an_error(misuse, case):
    assert misuse[0][case] == str(ERROR)


@pytest.mark.parametrize("case", OKS)
def test_correct_calls_still_succeed(misuse, case):
    assert misuse[0][case] == str(OK)


def test_the_fmu_remains_usable_after_refused_calls(misuse):
    statuses = misuse[0]
    assert statuses["last_successful_time_value"] == "0.0025000000000000001"  # the good step after the bad ones


def _expected_messages(md) -> list[str]:
    bad, value, settable, output = _roles(md)
    unit = f" {bad.unit}" if bad.unit and bad.unit != "1" else ""
    high = repr(float(bad.max)) if bad.max is not None else "inf"
    range_message = (f"parameter {bad.name} = {value!r}{unit} is outside the allowed range "
                     f"[{float(bad.min)!r}, {high}]{unit}")
    return [
        "GUID {nope} does not match this binary's",
        "this FMU supports co-simulation only",
        "fmi2Instantiate needs a non-empty instance name",
        "fmi2DoStep is not allowed in state Instantiated",
        "fmi2GetReal is not allowed in state Instantiated",
        "fmi2SetReal called with a NULL value-reference array for 1 variables",
        "fmi2SetReal called with a NULL value array",
        f"fmi2SetReal: unknown value reference 100000 (this FMU has 0..{len(md.modelVariables) - 1})",
        f"fmi2SetReal: {output.name} is an output and cannot be set",
        f"fmi2SetInteger: value reference {settable.valueReference} is {settable.name}, a Real variable",
        "fmi2SetDebugLogging: unknown log category noSuchCategory",
        "fmi2GetFMUstate called with a NULL FMUstate pointer",
        f"fmi2SetReal: {bad.name} cannot be set in state Step Mode (a fixed parameter is set before initialisation)",
        "communication step size 0 s must be finite and > 0",
        "communication step size -0.001 s must be finite and > 0",
        "communication step size nan s must be finite and > 0",
        "communication step size inf s must be finite and > 0",
        "fmi2DoStep at t = 0.5 s, but the previous step ended at t = 0 s",
        "fmi2EnterInitializationMode is not allowed in state Step Mode",
        range_message,
        f"cannot step: {range_message}",
    ]


def test_each_refusal_is_logged(misuse):
    _, log, md = misuse
    missing = [text for text in _expected_messages(md)
               if not any(text in line and line.startswith(f"log {ERROR} ") for line in log)]
    assert missing == [], "\n".join(log)


def test_sanitized_model_steps_like_the_shipped_binary(sanitized, native_fmu_dir, tmp_path):
    host, library, guid, uri, md = sanitized
    model = md.coSimulation.modelIdentifier
    reals = [v for v in md.modelVariables if v.type == "Real"]
    inputs = [f"i:{v.valueReference}={float(v.start or 0.0) + (90.0 if v.name == 'force_2' else 1e-4)!r}"
              for v in reals if v.causality == "input"]
    outputs = [f"o:{v.valueReference}" for v in reals if v.causality == "output"]
    args = ["40", "2.5e-3", *inputs, *outputs]
    sanitized_run = run_host(host, "run", library, guid, uri, *args)
    assert sanitized_run.returncode == 0, sanitized_run.stdout + sanitized_run.stderr
    assert "Sanitizer" not in sanitized_run.stderr and "runtime error" not in sanitized_run.stderr
    plain_host = compile_host(HOST, tmp_path / "fmu_host")
    folder = unzip(native_fmu_dir / f"{model}.fmu", tmp_path / "fmu")
    shipped = run_host(plain_host, "run", folder / "binaries" / "linux64" / f"{model}.so", guid,
                   (folder / "resources").as_uri(), *args)
    assert shipped.returncode == 0, shipped.stdout + shipped.stderr
    rows = [list(map(float, line.split())) for line in shipped.stdout.splitlines()]
    assert len(rows) == 41 and all(math.isfinite(x) for row in rows for x in row)
    assert rows[-1] != rows[0]  # the model did something in 40 steps
    assert shipped.stdout == sanitized_run.stdout


# -- bad values and step sizes (the bad-input suite of the native FMUs, under the sanitizers) ------

def hostile_arguments(md) -> list[str]:
    """fmu_host hostile's variables: every Real input and Real/Integer parameter, the Real outputs."""
    args = []
    for v in md.modelVariables:
        if v.causality == "input" and v.type == "Real":
            args.append(f"i:{v.valueReference}")
        elif v.causality == "parameter" and v.type in ("Real", "Integer"):
            args.append(f"{'p' if v.type == 'Real' else 'n'}:{v.valueReference}")
        elif v.causality == "output" and v.type == "Real":
            args.append(f"o:{v.valueReference}")
    return args


def parse_hostile(stdout: str) -> list[tuple[str, str, int, int, list[str]]]:
    """(case, call, status, outputs finite, messages that call logged) per call of the run."""
    calls, pending = [], []
    for line in stdout.splitlines():
        if line.startswith("log "):
            pending.append(line)
            continue
        case, call, status, finite, logged = line.rsplit(" ", 4)
        calls.append([case, call, int(status), int(finite), int(logged)])
    return calls


def test_bad_values_never_give_ok_with_a_non_finite_output(sanitized):
    host, library, guid, uri, md = sanitized
    result = run_host(host, "hostile", library, guid, uri, "2.5e-3", *hostile_arguments(md))
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Sanitizer" not in result.stderr and "runtime error" not in result.stderr, result.stderr[-3000:]
    calls = parse_hostile(result.stdout)
    cases = {c[0] for c in calls}
    assert len(cases) >= 5 * 3 + 5 and any(c.startswith("h=1e+09") for c in cases)
    ok_not_finite = [c for c in calls if c[1] == "get" and c[2] == OK and not c[3]]
    assert ok_not_finite == []  # no OK status with a non-finite output
    silent = [c for c in calls if c[2] != OK and c[4] == 0]
    assert silent == []  # every refusal logged
    steps = {c[0]: c[2] for c in calls if c[1] == "step" and c[0].startswith("h=")}
    assert all(status != OK for status in steps.values()), steps  # 0, < 0, NaN, Inf and 1e9 s


# -- rst_file: the controllers' JSON reader (native/controller/rst_json.c) under the sanitizers -----

CONTROLLERS = [m for m in MODELS if m.endswith("Controller")]
DESIGN = "not a valid RST design: "
#: the refusal of each hostile file (tests/native/twins checks the Python flavour refuses them too)
HOSTILE_REFUSALS = {
    "deep": DESIGN + "Nesting too deep: line 1 column 71 (char 70)",
    "huge_number": DESIGN + "Te must be a finite sample period > 0 s, got inf",
    "nan_literal": DESIGN + "R[0] must be finite, got nan",
    "bad_escape": DESIGN + "Invalid \\u escape: line 1 column 5 (char 4)",
    "unterminated": DESIGN + "Expecting ',' delimiter or ']': line 1 column 11 (char 10)",
    "long_key": DESIGN + "RST data lacks key 'R'",
    "too_large": re.compile(re.escape(DESIGN) + r"file of 52\d{5} bytes is larger than the 4194304 accepted"),
    "binary": DESIGN + "the file contains a NUL byte: not JSON text",
    "fifo": "not a file", "folder": "not a file", "dev_zero": "not a file",
}


def _edge_rst_files(folder, valid: str) -> dict:
    """{name: (path, refusal or None for a file the reader accepts)}: texts that end inside a token
    (the reader looks one character past it), and the largest accepted key, nesting and file."""
    limit = 4 << 20  # the reader's MAX_FILE [bytes]
    cases = {
        "end_backslash": ('{"R\\', DESIGN + "Invalid escape: line 1 column 5 (char 4)"),
        "end_u_escape": ('{"R\\u12', DESIGN + "Invalid \\u escape: line 1 column 5 (char 4)"),
        "end_exponent": ('{"R": [1e', DESIGN + "Expecting exponent digits: line 1 column 8 (char 7)"),
        "end_minus": ('{"R": [-', DESIGN + "Expecting value: line 1 column 8 (char 7)"),
        "end_infinity": ('{"R": [Infinit', DESIGN + "Expecting value: line 1 column 8 (char 7)"),
        "end_key": ('{"R"', DESIGN + "Expecting ':' delimiter: line 1 column 5 (char 4)"),
        "end_colon": ('{"R":', DESIGN + "R must be a sequence of real numbers"),
        "empty": ("", DESIGN + "Expecting value: line 1 column 1 (char 0)"),
        "blank": (" \n\t ", DESIGN + "Expecting value: line 2 column 3 (char 4)"),
        "nested_65": (valid[:-1] + ', "x": ' + "[" * 65 + "]" * 65 + "}",
                      re.compile(re.escape(DESIGN) + r"Nesting too deep: line \d+ column \d+ \(char \d+\)")),
        "over_limit": (" " * (limit + 1 - len(valid)) + valid, DESIGN + f"file of {limit + 1} bytes is larger than "
                       f"the {limit} accepted"),
        "nested_64": (valid[:-1] + ', "x": ' + "[" * 64 + "]" * 64 + "}", None),
        "key_63": ('{"' + "k" * 63 + '": 1, ' + valid[1:], None),  # the reader's key buffer: 63 + NUL
        "key_64": ('{"' + "k" * 64 + '": 1, ' + valid[1:], None),
        "escapes": ('{"\\u0052\\n\\"": [1], ' + valid[1:], None),
        "at_limit": (" " * (limit - len(valid)) + valid, None),
        "valid": (valid, None),
    }
    files = {}
    for name, (text, refusal) in cases.items():
        path = folder / f"{name}.json"
        path.write_text(text)
        files[name] = (path, refusal)
    return files


def _run_strings(sanitized, vr: int, values) -> list[tuple[dict[str, int], list[str]]]:
    """fmu_host strings on ``values``: per value ({call: status}, messages it logged); fails on a
    crash, a sanitizer report or a leak (the host's exit code: -fno-sanitize-recover=all, ASan halts)."""
    host, library, guid, uri, _ = sanitized
    result = run_host(host, "strings", library, guid, uri, vr, *values)
    assert result.returncode == 0, result.stderr[-3000:]
    assert "Sanitizer" not in result.stderr and "runtime error" not in result.stderr, result.stderr[-3000:]
    cases = [({}, []) for _ in values]
    current = None
    for line in result.stdout.splitlines():
        if line.startswith("log "):
            cases[current][1].append(line)
        else:
            index, call, status, _, _ = line.split(" ")
            current = int(index)
            cases[current][0][call] = int(status)
    return cases


@pytest.mark.parametrize("sanitized", CONTROLLERS, indirect=True)  # the sanitized builds above, reused
def test_hostile_rst_files_are_refused_under_the_sanitizers(sanitized, tmp_path):
    from orthoglide_control.designs import design

    md = sanitized[4]
    model = md.coSimulation.modelIdentifier
    hostile = hostile_rst_files(tmp_path)
    assert hostile.keys() == HOSTILE_REFUSALS.keys()
    cases = {name: (path, HOSTILE_REFUSALS[name]) for name, path in hostile.items()}
    (tmp_path / "edge").mkdir()
    cases.update(_edge_rst_files(tmp_path / "edge", design("ctc").to_json()))
    results = _run_strings(sanitized, value_reference(md, "rst_file"), [str(p) for p, _ in cases.values()])
    for (name, (path, refusal)), (statuses, log) in zip(cases.items(), results):
        assert statuses["set"] == OK and statuses["enter"] == OK, (name, statuses, log)
        if refusal is None:
            assert statuses["exit"] == OK and log == [], (name, log)
            continue
        assert statuses["exit"] == ERROR, (name, statuses)
        (message,) = log
        prefix = f"log {ERROR} {model} 'host': rst_file = '{path}' is "
        assert message.startswith(prefix), (name, message[:300])
        text = message[len(prefix):]
        assert refusal.fullmatch(text) if isinstance(refusal, re.Pattern) else text == refusal, (name, text)
