"""The paper campaign end to end (quick variant) and the claim checks of the report."""

import re

import pandas as pd
import pytest

from orthoglide.campaigns.paper import run_paper_campaign
from orthoglide.analysis.report import evaluate_claims, markdown_table

METRICS_COLUMNS = ["trajectory", "controller", "max_acceleration_mps2", "rmse_m", "max_error_m",
                   "force_noise_rms_N", "force_peak_N"]


@pytest.fixture(scope="module")
def campaign(fmu_dir, native_fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")  # python flavour, cross-checked against the native one
    report = run_paper_campaign(out, jobs=2, fmu_dir=str(fmu_dir), quick=True)
    return out, report


def test_campaign_writes_tables_figures_and_report(campaign):
    out, report = campaign
    metrics = pd.read_csv(out / "metrics.csv")
    assert list(metrics.columns) == METRICS_COLUMNS
    assert len(metrics) == 2 * 2 * 3  # shapes x accelerations x controllers
    assert (metrics["rmse_m"] > 0).all() and (metrics["force_noise_rms_N"] > 0).all()
    disturbance = pd.read_csv(out / "disturbance.csv")
    assert list(disturbance.columns) == ["controller", "load_mass_kg", "peak_error_m", "settling_time_s"]
    assert sorted(disturbance["controller"]) == ["ctc", "gpc", "rgpc"]
    for name in ("fig10_paths_triangle.png", "fig11_errors_circle.png", "fig12_rmse_vs_acceleration.png",
                 "fig13_force_noise_triangle.png", "fig14_load_step.png", "rgpc_tradeoff.png",
                 "fig9_templates.png", "bode_reference.png", "noise_sensitivity.png"):
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
    text = report.read_text()
    assert "## The paper's claims" in text and text.count("| holds |") + text.count("does not hold") == 7
    assert "| GPC has the bandwidth and damping of CTC" in text
    assert text.count("stays inside its template") + text.count("leaves its template") == 4  # Fig. 9
    assert sorted(pd.read_csv(out / "loops.csv")["controller"]) == ["ctc", "gpc", "rgpc"]
    assert "exceeds the nominal 400 N" in text and "| gpc | 400 |" in text
    tradeoff = pd.read_csv(out / "tradeoff.csv")
    assert not tradeoff.loc[tradeoff["setting"] == "|u|<=3", "feasible"].item()  # shown as infeasible
    assert (tradeoff.loc[tradeoff["feasible"], "force_noise_rms_N"] > 0).all()


def test_report_cross_checks_the_native_flavour(campaign):
    out, report = campaign
    text = report.read_text()
    assert "## Cross-check: python and native FMUs" in text
    assert len(list((out / "runs_native").glob("*.csv"))) == len(list((out / "runs").glob("*.csv")))
    # every metric of the native runs equals the pythonfmu one (same equations, same rounding)
    largest = re.search(r"Largest relative difference over all metrics: ([0-9.e+-]+)\.", text)
    assert largest and float(largest.group(1)) <= 1e-9
    assert "| rmse_m (python) | rmse_m (native) |" in text


def test_the_paper_ordering_is_reproduced(campaign):
    out, _ = campaign
    m = pd.read_csv(out / "metrics.csv").set_index(["trajectory", "max_acceleration_mps2", "controller"])
    for shape in ("triangle", "circle"):
        assert m.loc[(shape, 5.0, "gpc"), "rmse_m"] < m.loc[(shape, 5.0, "ctc"), "rmse_m"]
        assert m.loc[(shape, 5.0, "rgpc"), "force_noise_rms_N"] * 3 < m.loc[(shape, 5.0, "gpc"), "force_noise_rms_N"]


def _metrics(ctc, gpc, rgpc, noise=(60.0, 220.0, 19.0)):
    rows = []
    for i, a in enumerate((1.0, 5.0)):
        for name, rmse, n in (("ctc", ctc, noise[0]), ("gpc", gpc, noise[1]), ("rgpc", rgpc, noise[2])):
            rows.append({"trajectory": "triangle", "controller": name, "max_acceleration_mps2": a,
                         "rmse_m": rmse[i], "max_error_m": 0.0, "force_noise_rms_N": n, "force_peak_N": 0.0})
    return pd.DataFrame(rows)


def _disturbance(gpc_settling, rgpc_settling):
    return pd.DataFrame([{"controller": "gpc", "load_mass_kg": 1.0, "peak_error_m": 2e-5,
                          "settling_time_s": gpc_settling},
                         {"controller": "rgpc", "load_mass_kg": 1.0, "peak_error_m": 6e-5,
                          "settling_time_s": rgpc_settling}])


def test_claims_hold_on_a_paper_like_table():
    claims = evaluate_claims(_metrics((2e-5, 1.3e-4), (1.5e-5, 3e-5), (1.2e-5, 3.2e-5)), _disturbance(0.05, 0.13))
    assert [c.holds for c in claims] == [True] * 6


def test_claims_that_fail_are_reported_as_failing():
    claims = evaluate_claims(_metrics((2e-5, 1.3e-4), (1.5e-5, 1.4e-5), (3e-5, 2e-4), noise=(60, 220, 100)),
                             _disturbance(0.13, 0.05))
    verdict = {c.text.split(" (")[0]: c.holds for c in claims}
    assert verdict["RMSE grows with the acceleration for all controllers"] is False  # gpc decreases
    assert verdict["GPC and RGPC track better than CTC"] is False
    assert verdict["RGPC rejects the 1 kg load step more slowly than GPC"] is False
    assert not claims[3].holds  # noise only 0.6x of CTC


def test_markdown_table_escapes_pipes():
    text = markdown_table(pd.DataFrame({"setting": ["|u|<=3"], "x": [1.23456]}), {"x": ".3g"})
    assert "\\|u\\|<=3" in text and "1.23" in text


def test_runs_are_byte_identical_across_job_counts(fmu_dir, tmp_path, campaign):
    """Same inputs and seed: the same bytes, whether run on 1 or 2 processes (or in the campaign)."""
    from orthoglide.campaigns.paper import paper_jobs, run_jobs

    out, _ = campaign
    jobs, _ = paper_jobs(str(fmu_dir), tmp_path / "designs", quick=True)
    subset = [j for j in jobs if j.key.startswith(("triangle_gpc_a5", "circle_rgpc_a1", "load_ctc"))]
    assert len(subset) == 6
    for workers in (1, 2):
        status = run_jobs(subset, tmp_path / f"runs{workers}", workers)
        assert all(error is None for error in status.values()), status
    for job in subset:
        one = (tmp_path / "runs1" / f"{job.key}.csv").read_bytes()
        assert one == (tmp_path / "runs2" / f"{job.key}.csv").read_bytes(), job.key
        assert one == (out / "runs" / f"{job.key}.csv").read_bytes(), job.key
