"""The FMUs in third-party hosts: each host's CSV against `orthoglide run --exchange jacobi`, the
GPC design that does not match the host, a foreign controller FMU, and clear host errors.

Tolerances:
- fmpy-ssp: 1e-12 relative / 1e-12 absolute. The driver makes FMPy's simulate_ssp do the same
  calls in the same order as our Jacobi master (same FMUs, same seed, same grid), so the results
  are identical to the last bit; the margin only absorbs a different libm.
- ecos: 1e-6 absolute (+1e-9 relative). ecos prints its CSV with 6 decimals, i.e. +-5e-7 in each
  column's unit (m, m/s, N); nothing else differs once the exchange is the same.
- libcosim: 1e-9 absolute / 1e-9 relative: full double precision through its observer.
"""

from __future__ import annotations

import argparse
import zipfile

import numpy as np
import pandas as pd
import pytest

from host_scenarios import CONTROLLERS, require_host, short_scenario
from orthoglide.analysis.compare import compare_files
from orthoglide.interop.hosts import HostError, run_host
from orthoglide.interop.ssp import export_ssp

TOLERANCE = {"fmpy-ssp": dict(rtol=1e-12, atol=1e-12), "ecos": dict(rtol=1e-9, atol=1e-6),
             "libcosim": dict(rtol=1e-9, atol=1e-9)}


def _tracking_rms(csv) -> float:
    df = pd.read_csv(csv)
    e = np.sqrt(sum((df[f"plant.q_{i}"] - df[f"trajectory.q_ref_{i}"]) ** 2 for i in (1, 2, 3)))
    return float(np.sqrt(np.mean(e[20:] ** 2)))


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("host", ["fmpy-ssp", "ecos", "libcosim"])
def test_host_matches_our_jacobi_master(host, controller, host_cases, fmu_dir, tmp_path):
    require_host(host)
    ssp, reference = host_cases[controller]
    out = tmp_path / f"{host}_{controller}.csv"
    run_host(host, ssp, out=out, timeout=120)
    rows = compare_files(out, reference, **TOLERANCE[host])
    failed = [(r.column, r.max_abs_deviation, r.at_time) for r in rows if not r.ok]
    assert not failed, failed
    assert len(rows) == 27  # every output of the three FMUs was compared


def test_ecos_out_of_process_with_proxyfmu_gives_the_same_csv(host_cases, tmp_path):
    require_host("ecos")
    ssp, _ = host_cases["ctc"]
    direct = run_host("ecos", ssp, out=tmp_path / "direct.csv", timeout=120)
    proxied = run_host("ecos", ssp, out=tmp_path / "proxy.csv", proxy=True, timeout=120)
    assert any("proxyfmu" in n for n in proxied.notes)
    np.testing.assert_array_equal(direct.data, proxied.data)


def test_ecos_runs_fewer_than_ten_steps(fmu_dir, tmp_path):
    require_host("ecos")
    ssp = export_ssp(short_scenario("ctc", fmu_dir, stop_time=0.01), tmp_path / "four.ssp")
    run = run_host("ecos", ssp, timeout=120)
    assert len(run.data) == 5 and run.data[-1, 0] == pytest.approx(0.01)


def test_gpc_without_the_delay_design_tracks_worse_in_a_jacobi_host(fmu_dir, tmp_path):
    """loop_delay_steps forced to 0 in an SSP for a Jacobi host: GPC's nearly dead-beat design
    sees one more sample of delay than it was made for. Measured: the tracking error becomes a
    lightly damped oscillation about 3x larger (RMS) than with the matching design, which tracks
    like our dependency-ordered master."""
    require_host("fmpy-ssp")
    long = dict(stop_time=0.3)
    right = export_ssp(short_scenario("gpc", fmu_dir, **long), tmp_path / "right.ssp", host="fmpy-ssp")
    wrong = export_ssp(short_scenario("gpc", fmu_dir, params={"controller.loop_delay_steps": 0}, **long),
                       tmp_path / "wrong.ssp", host="fmpy-ssp")
    run_host("fmpy-ssp", right, out=tmp_path / "right.csv", timeout=120)
    run_host("fmpy-ssp", wrong, out=tmp_path / "wrong.csv", timeout=120)
    from orthoglide.simulation.runner import run_scenario

    run_scenario(short_scenario("gpc", fmu_dir, **long), tmp_path / "ordered.csv")
    rms_right, rms_wrong = _tracking_rms(tmp_path / "right.csv"), _tracking_rms(tmp_path / "wrong.csv")
    rms_ordered = _tracking_rms(tmp_path / "ordered.csv")
    assert rms_wrong > 2.0 * rms_right, (rms_wrong, rms_right)
    assert rms_right < 1.5 * rms_ordered, (rms_right, rms_ordered)


@pytest.mark.parametrize("host", ["fmpy-ssp", "ecos", "libcosim"])
def test_a_foreign_pd_controller_closes_the_loop_in_our_master_and_in_a_host(host, fmu_dir, tmp_path):
    from pd_controller import build_pd_fmu
    from orthoglide.simulation.runner import run_scenario

    require_host(host)
    fmu = build_pd_fmu(tmp_path / "pd")
    scenario = short_scenario(str(fmu), fmu_dir, stop_time=0.3)
    run_scenario(scenario, tmp_path / "master.csv")
    run_scenario(scenario.replace(exchange="jacobi"), tmp_path / "jacobi.csv")
    ssp = export_ssp(scenario, tmp_path / "pd.ssp", host=host)
    run_host(host, ssp, out=tmp_path / "host.csv", timeout=120)
    for csv in ("master.csv", "host.csv"):
        df = pd.read_csv(tmp_path / csv)
        for i in (1, 2, 3):
            error = np.abs(df[f"plant.q_{i}"] - df[f"trajectory.q_ref_{i}"])
            assert error.max() < 1e-2, (csv, i, error.max())  # bounded: PD lag + friction, a few mm
            assert np.all(np.isfinite(df[f"controller.force_{i}"]))
    assert all(r.ok for r in compare_files(tmp_path / "host.csv", tmp_path / "jacobi.csv", **TOLERANCE[host]))


# -- errors: clear messages, never a hang ------------------------------------------------------
@pytest.mark.parametrize("host", ["fmpy-ssp", "ecos", "libcosim"])
def test_corrupted_ssp_gives_a_host_error(host, tmp_path):
    require_host(host)
    bad = tmp_path / "bad.ssp"
    bad.write_bytes(b"PK\x03\x04 this is not an SSP")
    with pytest.raises(HostError, match="not a zip|not a valid SSP"):
        run_host(host, bad, timeout=60)


@pytest.mark.parametrize("host", ["fmpy-ssp", "ecos", "libcosim"])
def test_missing_fmu_gives_a_host_error(host, host_cases, tmp_path):
    require_host(host)
    ssp, _ = host_cases["ctc"]
    broken = tmp_path / "missing.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            if item.filename != "resources/OrthoglidePlant.fmu":
                dst.writestr(item, src.read(item))
    with pytest.raises(HostError, match="OrthoglidePlant.fmu"):
        run_host(host, broken, timeout=60)


@pytest.mark.parametrize("host", ["fmpy-ssp", "ecos", "libcosim"])
def test_a_broken_fmu_inside_the_ssp_gives_a_host_error(host, host_cases, tmp_path):
    """The archive is valid, the plant FMU in it is garbage: the host itself fails to load it."""
    require_host(host)
    ssp, _ = host_cases["ctc"]
    broken = tmp_path / "garbage.ssp"
    with zipfile.ZipFile(ssp) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            data = src.read(item)
            dst.writestr(item, b"garbage" if item.filename == "resources/OrthoglidePlant.fmu" else data)
    with pytest.raises(HostError) as info:
        run_host(host, broken, timeout=60)
    assert host in str(info.value)


def test_a_run_over_its_time_limit_is_killed(host_cases):
    require_host("fmpy-ssp")
    ssp, _ = host_cases["gpc"]
    with pytest.raises(HostError, match="time limit"):
        run_host("fmpy-ssp", ssp, timeout=0.2)


def test_host_run_command_reports_errors_with_exit_code_1(tmp_path, capsys):
    from orthoglide.cli.hosts import add_host_run_parser

    parser = argparse.ArgumentParser(prog="orthoglide")
    add_host_run_parser(parser.add_subparsers(dest="command"))
    bad = tmp_path / "bad.ssp"
    bad.write_text("nope")
    args = parser.parse_args(["host-run", str(bad), "--host", "fmpy-ssp", "--out", str(tmp_path / "x.csv")])
    assert args.func(args) == 1
    assert "fmpy-ssp" in capsys.readouterr().err
    args = parser.parse_args(["host-run", str(bad), "--host", "libcosim", "--proxy", "--out",
                              str(tmp_path / "x.csv")])
    assert args.func(args) == 2  # an option the host lacks: a usage error, refused before the SSP is read


@pytest.mark.parametrize("host", ["ecos", "libcosim"])
def test_a_host_run_leaves_no_files_behind(host, host_cases, tmp_path, monkeypatch):
    """The hosts unzip the SSP and its FMUs into their temporary folder (ecos 0.7.2 never removes
    its copy of the SSP): the driver gives them one inside its own, removed after the run."""
    require_host(host)
    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setenv("TMPDIR", str(scratch))
    ssp, _ = host_cases["ctc"]
    run = run_host(host, ssp, timeout=120)
    assert len(run.data) == 41
    assert list(scratch.iterdir()) == []
