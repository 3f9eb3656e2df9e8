"""Refusals in a host that is not a Python process: fmu_host's bad-input suite (fmu_host.c
``hostile``, loggingOn false) on both flavours of every model. Every call (a bad parameter set
before initialisation, fmi2EnterInitializationMode, fmi2ExitInitializationMode, the reads and the
step after it; a bad input; a bad step size) answers the same status in both, call for call: a bad
parameter fails fmi2ExitInitializationMode and the step with Error and fmi2Reset starts the next
case afresh, the forces of a bad input are refused with Error (never Fatal, pythonfmu loader patch
items 8 and 10). fmu_host ``strings``: a bad rst_file fails the initialisation in both alike."""

from __future__ import annotations

import pytest
from fmpy import read_model_description

from native_helpers import HOSTS, compile_host, run_host, unzip
from test_fmi_layer import ERROR, OK, hostile_arguments, parse_hostile

MODELS = ["OrthoglidePlant", "TrajectoryGenerator", "CtcController", "GpcController", "RgpcController"]


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    return compile_host(HOSTS / "fmu_host.c", tmp_path_factory.mktemp("fmu_host") / "fmu_host")


def _library(fmu, folder):
    unzipped = unzip(fmu, folder)
    md = read_model_description(str(unzipped))
    return (unzipped / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so", md.guid,
            (unzipped / "resources").as_uri(), md)


def _hostile_calls(host, fmu, folder):
    library, guid, uri, md = _library(fmu, folder)
    result = run_host(host, "hostile", library, guid, uri, "2.5e-3", *hostile_arguments(md))
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    return [(case, call, status) for case, call, status, _, _ in parse_hostile(result.stdout)]


@pytest.mark.parametrize("model", MODELS)
def test_every_call_answers_as_the_native_twin(host, fmu_dir, native_fmu_dir, tmp_path, model):
    python = _hostile_calls(host, fmu_dir / f"{model}.fmu", tmp_path / "pythonfmu")
    native = _hostile_calls(host, native_fmu_dir / f"{model}.fmu", tmp_path / "native")
    assert python == native
    parameter_cases = {case for case, _, _ in native if case[0] in "pn"}
    exits = {case: status for case, call, status in native if call == "exit" and case in parameter_cases}
    failed = {case for case, status in exits.items() if status == ERROR}
    assert len(failed) >= 10  # NaN, ±Inf, ±1e308 of at least two parameters fail the initialisation
    assert {status for case, call, status in native if case in failed and call == "step"} == {ERROR}
    assert {status for case, call, status in native if case in failed and call == "get"} == {OK}
    if model.endswith("Controller"):
        assert {status for _, call, status in native if call == "get"} == {OK, ERROR}


@pytest.mark.parametrize("model", ["GpcController", "RgpcController"])
def test_a_bad_rst_file_fails_the_initialisation_as_in_the_native_twin(host, fmu_dir, native_fmu_dir, tmp_path,
                                                                       model):
    def calls(fmu, folder):
        library, guid, uri, md = _library(fmu, folder)
        (vr,) = [v.valueReference for v in md.modelVariables if v.name == "rst_file"]
        result = run_host(host, "strings", library, guid, uri, str(vr), "/nonexistent/design.json",
                          str(tmp_path), "")
        assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
        return [(case, call, status) for case, call, status, _, _ in parse_hostile(result.stdout)]

    python = calls(fmu_dir / f"{model}.fmu", tmp_path / "pythonfmu")
    native = calls(native_fmu_dir / f"{model}.fmu", tmp_path / "native")
    assert python == native
    assert [status for _, call, status in native if call == "exit"] == [ERROR, ERROR, OK]  # "": the default
