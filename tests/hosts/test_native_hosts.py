"""Self-containment of the native FMUs: their SSP runs in ecos and in libcosim with a clean
environment (as ``env -i``: no LD_PRELOAD, PYTHONHOME or PYTHONPATH, no Python on PATH; libcosim
through its C library in a C host, no Python in the process) and equals `orthoglide run --exchange
jacobi` of the pythonfmu FMUs, within each host's tolerance (see test_hosts.py)."""

from __future__ import annotations

import os

import pytest

from host_scenarios import CONTROLLERS, require_host, short_scenario
from orthoglide.analysis.compare import compare_files
from orthoglide.interop.hosts import HostError, run_host
from orthoglide.interop.hosts.common import clean_environment
from orthoglide.interop.ssp import export_ssp
from test_hosts import TOLERANCE

CLEAN_HOSTS = ("ecos", "libcosim")


@pytest.fixture(scope="session")
def native_ssps(native_fmu_dir, fmu_dir, tmp_path_factory):
    """controller -> SSP of the native FMUs for a Jacobi host (same scenario as host_cases)."""
    folder = tmp_path_factory.mktemp("native_ssps")
    return {c: export_ssp(short_scenario(c, native_fmu_dir), folder / f"{c}_native.ssp", host="ecos")
            for c in CONTROLLERS}


def test_clean_environment_has_nothing_of_python(tmp_path):
    env = clean_environment([tmp_path])
    assert env == {"PATH": str(tmp_path)}
    (tmp_path / "python3").write_text("")
    with pytest.raises(HostError, match="a Python is on PATH"):
        clean_environment([tmp_path])


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("host", CLEAN_HOSTS)
def test_native_ssp_in_a_clean_environment_matches_our_jacobi_master(host, controller, native_ssps, host_cases,
                                                                     tmp_path):
    require_host(host)
    _, reference = host_cases[controller]  # orthoglide run --exchange jacobi, pythonfmu FMUs
    out = tmp_path / f"{host}_{controller}.csv"
    run = run_host(host, native_ssps[controller], out=out, timeout=120, clean=True)
    assert any("clean environment" in note for note in run.notes)
    rows = compare_files(out, reference, **TOLERANCE[host])
    failed = [(r.column, r.max_abs_deviation, r.at_time) for r in rows if not r.ok]
    assert not failed, failed
    assert len(rows) == 27


@pytest.mark.parametrize("host", CLEAN_HOSTS)
def test_the_clean_environment_is_clean_enough_to_stop_pythonfmu(host, host_cases, tmp_path):
    """The same run with the pythonfmu SSP fails there: the environment really holds no Python."""
    require_host(host)
    ssp, _ = host_cases["ctc"]
    with pytest.raises(HostError):
        run_host(host, ssp, timeout=120, clean=True)


def test_fmpy_is_no_clean_host(native_ssps):
    with pytest.raises(HostError, match="needs a host without Python"):
        run_host("fmpy-ssp", native_ssps["ctc"], clean=True)


def test_no_python_variable_leaks_into_the_host(native_ssps, monkeypatch):
    require_host("ecos")
    monkeypatch.setenv("PYTHONPATH", "/nonexistent")
    monkeypatch.setenv("LD_PRELOAD", "/nonexistent/libpython.so")
    run = run_host("ecos", native_ssps["gpc"], timeout=120, clean=True)  # a preload that fails would abort
    assert run.data.shape[0] == 41 and "LD_PRELOAD" in os.environ
