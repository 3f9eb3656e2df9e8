"""A refused read in a host that is not a Python process: fmu_host's bad-input suite (fmu_host.c
``hostile``, loggingOn false) on both flavours of each controller. Every read of the forces answers
the same status in both, Error where the forces of a bad input are refused (never Fatal, pythonfmu
loader patch item 8), and the instance goes on to the next case."""

from __future__ import annotations

import pytest
from fmpy import read_model_description

from native_helpers import HOSTS, compile_host, run_host, unzip
from test_fmi_layer import ERROR, OK, hostile_arguments, parse_hostile


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    return compile_host(HOSTS / "fmu_host.c", tmp_path_factory.mktemp("fmu_host") / "fmu_host")


def _hostile_reads(host, fmu, folder):
    unzipped = unzip(fmu, folder)
    md = read_model_description(str(unzipped))
    result = run_host(host, "hostile", unzipped / "binaries" / "linux64" / f"{md.coSimulation.modelIdentifier}.so",
                      md.guid, (unzipped / "resources").as_uri(), "2.5e-3", *hostile_arguments(md))
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-2000:]
    return [(case, status) for case, call, status, _, _ in parse_hostile(result.stdout) if call == "get"]


@pytest.mark.parametrize("model", ["CtcController", "GpcController", "RgpcController"])
def test_every_read_answers_as_the_native_twin(host, fmu_dir, native_fmu_dir, tmp_path, model):
    python = _hostile_reads(host, fmu_dir / f"{model}.fmu", tmp_path / "pythonfmu")
    native = _hostile_reads(host, native_fmu_dir / f"{model}.fmu", tmp_path / "native")
    assert python == native
    assert {status for _, status in python} == {OK, ERROR}
