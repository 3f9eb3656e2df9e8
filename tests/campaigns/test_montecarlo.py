"""Monte Carlo campaign (orthoglide.campaigns.montecarlo): seeded draws, a real 2-worker Dask LocalCluster end to
end, a failing sample reported with its parameters, --resume, and the command-line checks."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import sqlite3

import numpy as np
import pandas as pd
import pytest

from orthoglide.campaigns.montecarlo import statistics as mc_statistics
from orthoglide.campaigns.montecarlo import worker as mc_worker
from orthoglide.campaigns.montecarlo.store import DATABASE
from orthoglide.cli.campaign import add_montecarlo_arguments, run_montecarlo_from_args
from orthoglide.campaigns.montecarlo import (METRICS, PARAMETER_RANGES, MonteCarloConfig, MonteCarloError, draw_sample,
                                   run_montecarlo)


# -- draws -------------------------------------------------------------------------------------------
def test_draws_are_reproducible_within_ranges_and_independent_of_n():
    first = [draw_sample(7, i) for i in range(5)]
    assert first == [draw_sample(7, i) for i in range(5)]
    for sample in first:
        assert list(sample.parameters) == list(PARAMETER_RANGES)
        for name, (low, high) in PARAMETER_RANGES.items():
            assert low <= sample.parameters[name] <= high
        assert 0 <= sample.noise_seed <= 2**31 - 1
    # sample i is the i-th child of SeedSequence(seed): the same whatever N
    small, large = MonteCarloConfig(samples=3), MonteCarloConfig(samples=50)
    assert [small.sample(i) for i in range(3)] == [large.sample(i) for i in range(3)]
    child = np.random.SeedSequence(7).spawn(5)[3]
    expected = np.random.default_rng(child).uniform(*PARAMETER_RANGES["platform_mass_error"])
    assert first[3].parameters["platform_mass_error"] == expected
    # different samples and different seeds differ
    assert first[0].parameters != first[1].parameters
    assert draw_sample(8, 0).parameters != first[0].parameters
    # overrides replace drawn values of one sample only
    cfg = MonteCarloConfig(samples=3, overrides={1: {"platform_mass_error": -2.0}})
    assert cfg.sample(1).parameters["platform_mass_error"] == -2.0
    assert cfg.sample(1).noise_seed == draw_sample(0, 1).noise_seed
    assert cfg.sample(0) == draw_sample(0, 0)


def _wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson's score interval written out (Wilson 1927), to check scipy's against."""
    p = k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return centre - half, centre + half


@pytest.mark.parametrize("k, n", [(17, 20), (20, 20), (0, 20), (1, 3), (950, 1000)])
def test_claim_frequencies_get_a_95_percent_wilson_interval(k, n):
    low, high = mc_statistics.wilson_interval(k, n)
    assert (low, high) == pytest.approx(_wilson(k, n), abs=1e-12)
    assert 0.0 <= low <= k / n <= high <= 1.0 and high - low > 0
    assert all(math.isnan(v) for v in mc_statistics.wilson_interval(0, 0))
    # the interval narrows as the samples grow (same frequency)
    assert mc_statistics.wilson_interval(10 * k, 10 * n)[1] - mc_statistics.wilson_interval(10 * k, 10 * n)[0] \
        < high - low


def test_claim_totals_count_samples_and_carry_the_interval():
    rows = []
    for sample, (ctc, gpc) in enumerate([(2.0, 1.0), (2.0, 1.0), (1.0, 2.0), (3.0, 1.0)]):
        rows += [{"sample": sample, "controller": "ctc", "rmse_m": ctc},
                 {"sample": sample, "controller": "gpc", "rmse_m": gpc}]
    rows.append({"sample": 4, "controller": "gpc", "rmse_m": 1.0})  # CTC missing: not checked
    per_sample, totals = mc_statistics.sample_claims(pd.DataFrame(rows))
    total = totals.set_index("claim").loc["gpc_better_than_ctc"]
    assert (total["checked"], total["holds"], total["fraction"]) == (4, 3, 0.75)
    assert (total["ci95_low"], total["ci95_high"]) == pytest.approx(_wilson(3, 4))
    assert per_sample["gpc_better_than_ctc"].tolist()[:4] == [True, True, False, True]
    assert per_sample["gpc_better_than_ctc"].isna().tolist() == [False] * 4 + [True]


def test_progress_counts_samples_runs_per_second_and_time_left():
    from orthoglide.campaigns.montecarlo.progress import CampaignProgress, format_duration

    now = [0.0]
    progress = CampaignProgress(samples=4, done_samples=1, runs_to_do=3 * 6, enabled=False, clock=lambda: now[0])
    assert math.isnan(progress.rate) and math.isnan(progress.time_left)
    progress.expect(1, 2)
    progress.expect(2, 2)
    now[0] = 2.0
    progress.task_done(1, 3, 3)
    assert progress.done_samples == 1  # sample 1 has one more task
    progress.task_done(1, 3, 3)
    assert progress.done_samples == 2 and progress.rate == 3.0  # 6 runs in 2 s
    assert progress.time_left == pytest.approx((18 - 6) / 3.0)
    progress.task_done(2, 1, 3)  # failed after one run: two runs fewer to do
    assert progress.runs_to_do == 16 and progress.time_left == pytest.approx((16 - 7) / 3.5)
    assert progress.status() == "2/4 samples, 3.5 runs/s, 3s left"
    assert [format_duration(s) for s in (42, 185, 3725, math.nan)] == ["42s", "3m05s", "1h02m", "?"]


def test_range_option_is_checked():
    from orthoglide.campaigns.montecarlo import parse_range

    assert parse_range("platform_mass_error=-0.3:0.25") == ("platform_mass_error", (-0.3, 0.25))
    for text, message in (("mass=-1:1", "NAME one of platform_mass_error"), ("platform_mass_error=1:-1", "LOW <= HIGH"),
                          ("platform_mass_error=a:1", "must be numbers"), ("platform_mass_error", "NAME=LOW:HIGH")):
        with pytest.raises(MonteCarloError, match=message):
            parse_range(text)


def test_quantiles_keep_unsettled_runs():
    assert mc_statistics._quantile(np.array([1.0, 2.0, 3.0]), 0.5) == 2.0
    assert mc_statistics._quantile(np.array([0.1, math.inf, math.inf]), 0.95) == math.inf
    assert mc_statistics._quantile(np.array([0.1, 0.2, math.inf]), 0.5) == 0.2
    assert math.isnan(mc_statistics._quantile(np.array([]), 0.5))


# -- a real cluster ----------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    cluster = LocalCluster(n_workers=2, processes=True, threads_per_worker=1, dashboard_address=None,
                           host="127.0.0.1")
    try:
        yield cluster
    finally:
        cluster.close()


def client_run_dirs(cluster):
    from distributed import Client

    with Client(cluster) as client:
        return list(client.run(lambda: dict(mc_worker._WORKER_FMU_DIRS)).values())


def _rows(out) -> dict:
    """The rows of the database's table ``samples`` by (sample, controller)."""
    with contextlib.closing(sqlite3.connect(out / DATABASE)) as db:
        return {(row[0], row[1]): row for row in db.execute("SELECT * FROM samples")}


def _drop_row(out, sample: int, controller: str) -> None:
    """Delete the task's row from the database (a result that never arrived)."""
    with contextlib.closing(sqlite3.connect(out / DATABASE)) as db, db:
        db.execute("DELETE FROM samples WHERE sample = ? AND controller = ?", (sample, controller))


def test_campaign_on_local_cluster_with_failure_and_resume(cluster, fmu_dir, tmp_path):
    out = tmp_path / "mc"
    # sample 1 gets a plant parameter outside the FMU's range [-0.9, 1]: its runs fail at initialisation
    cfg = MonteCarloConfig(samples=3, controllers=("gpc", "rgpc"), fmu_dir=str(fmu_dir), seed=11,
                           overrides={1: {"platform_mass_error": -2.0}})
    result = run_montecarlo(cfg, out, scheduler=cluster.scheduler_address, progress=False)
    assert (result.executed, result.skipped, result.workers) == (6, 0, 2)
    assert result.runs == 4 * 3 + 2 * 1  # 3 runs per finished task, the failing ones stop at the first
    assert result.runs_per_second > 0

    samples = pd.read_csv(out / "samples.csv")
    assert list(samples.columns) == ["sample", "controller", *PARAMETER_RANGES, "noise_seed", *METRICS]
    assert list(zip(samples["sample"], samples["controller"])) == [(0, "gpc"), (0, "rgpc"), (2, "gpc"),
                                                                    (2, "rgpc")]
    for _, row in samples.iterrows():  # the drawn parameters, as drawn
        drawn = draw_sample(11, int(row["sample"]))
        for name, value in drawn.parameters.items():
            assert row[name] == pytest.approx(value, rel=1e-9, abs=1e-15)
        assert row["noise_seed"] == drawn.noise_seed
    assert np.isfinite(samples[list(METRICS)].to_numpy()).all()
    assert (samples[list(METRICS[:5])] > 0).all().all()
    assert samples["rmse_m"].max() < 1e-3  # sub-millimetre tracking on every drawn plant

    failures = pd.read_csv(out / "failures.csv")
    assert list(zip(failures["sample"], failures["controller"])) == [(1, "gpc"), (1, "rgpc")]
    assert (failures["platform_mass_error"] == -2.0).all()
    assert failures["carriage_mass_error"].iloc[0] == pytest.approx(draw_sample(11, 1).parameters[
        "carriage_mass_error"], rel=1e-9)
    assert failures["error"].str.contains("platform_mass_error").all()

    summary = pd.read_csv(out / "summary.csv")
    assert len(summary) == 2 * len(METRICS)
    assert (summary["n"] == 2).all()
    assert (summary["p05"] <= summary["median"]).all() and (summary["median"] <= summary["p95"]).all()
    claims = pd.read_csv(out / "claims_per_sample.csv")
    assert list(claims["sample"]) == [0, 2]
    assert claims["rgpc_keeps_accuracy"].notna().all()
    assert claims["gpc_better_than_ctc"].isna().all()  # CTC not run: not measured
    totals = pd.read_csv(out / "claims.csv").set_index("claim")
    keeps = totals.loc["rgpc_keeps_accuracy"]
    assert keeps["checked"] == 2 and keeps["holds"] == claims["rgpc_keeps_accuracy"].sum()
    assert (keeps["ci95_low"], keeps["ci95_high"]) == pytest.approx(_wilson(keeps["holds"], 2))
    assert totals.loc["gpc_better_than_ctc", "checked"] == 0
    assert totals.loc["gpc_better_than_ctc", ["ci95_low", "ci95_high"]].isna().all()
    text = (out / "SUMMARY.md").read_text()
    assert "How often the paper's claims hold" in text and "outside the allowed range" in text
    assert "Wilson" in text and "| `leg_length_error_1` | length error of leg 1 (x axis) | m | -0.0003 | 0.0003 |" in text
    assert (out / "boxplots.png").stat().st_size > 10_000

    # every worker wrote the FMUs once into its own local directory and loaded them from there
    from distributed import Client

    def fmu_folders(dask_worker):
        from pathlib import Path

        return {p.name: sorted(f.name for f in p.iterdir())
                for p in Path(dask_worker.local_directory).glob("orthoglide-fmus-*")}

    with Client(cluster) as client:
        folders = client.run(fmu_folders)
        plugins = client.run(lambda dask_worker: sorted(dask_worker.plugins))
    assert len(folders) == 2 and all(len(f) == 1 for f in folders.values())
    assert all(files == sorted(cfg.fmu_files() + ["manifest.json"]) for f in folders.values()
               for files in f.values())
    # the plugin is removed after the campaign
    assert not any(p.startswith("orthoglide-fmus-") for names in plugins.values() for p in names)
    assert all(not d for d in client_run_dirs(cluster))  # and forgotten by the tasks' lookup

    # the store: one database for the 6 tasks, besides the tables
    assert (out / DATABASE).is_file() and not (out / "samples").exists() and not (out / "campaign.json").exists()

    # an interrupted campaign: one finished task lost, the tables gone; --resume computes only the
    # missing task (and retries the failed ones), the rows of the others not touched
    before = samples.copy()
    _drop_row(out, 2, "rgpc")
    (out / "samples.csv").unlink()
    kept = _rows(out)
    again = run_montecarlo(cfg, out, scheduler=cluster.scheduler_address, resume=True, progress=False)
    assert (again.executed, again.skipped) == (3, 3)
    assert again.runs == 3 + 2
    after = _rows(out)
    assert {k: v for k, v in after.items() if k in kept} == kept and set(after) - set(kept) == {(2, "rgpc")}
    pd.testing.assert_frame_equal(pd.read_csv(out / "samples.csv"), before)  # same seed, same numbers

    # resuming with other settings is refused, naming what changed
    with pytest.raises(MonteCarloError, match="seed"):
        run_montecarlo(dataclasses.replace(cfg, seed=12), out, resume=True, progress=False)


def _campaign_parser() -> argparse.ArgumentParser:
    """The campaign parser of cli.py (kind, --out, --fmus) with the Monte Carlo options."""
    parser = argparse.ArgumentParser(prog="orthoglide campaign")
    parser.add_argument("kind", choices=("paper", "montecarlo"))
    parser.add_argument("--out", default="results/paper")
    parser.add_argument("--fmus", default="fmus")
    add_montecarlo_arguments(parser)
    return parser


def test_command_line_on_an_existing_scheduler(cluster, fmu_dir, native_fmu_dir, tmp_path, capsys):
    # the command line runs the native flavour by default (fmus/native)
    args = _campaign_parser().parse_args(
        ["montecarlo", "--samples", "1", "--controllers", "ctc", "--trajectory", "circle",
         "--max-acceleration", "5", "--scheduler", cluster.scheduler_address, "--fmus", str(fmu_dir),
         "--out", str(tmp_path / "cli")])
    assert run_montecarlo_from_args(args) == 0
    assert "runs/s" in capsys.readouterr().out
    samples = pd.read_csv(tmp_path / "cli" / "samples.csv")
    assert list(samples["controller"]) == ["ctc"] and samples["rmse_m"].iloc[0] > 0


@pytest.mark.parametrize("argv, message", [
    (["--samples", "0"], "--samples = 0 must be an integer >= 1"),
    (["--samples", "two"], "--samples = 'two' is not an integer"),
    (["--samples", "2", "--controllers", "pid"], "invalid choice: 'pid'"),
    (["--samples", "2", "--workers", "0"], "--workers = 0 must be an integer >= 1"),
    (["--samples", "2", "--max-acceleration", "nan"], "--max-acceleration = 'nan' must be a finite number > 0"),
])
def test_command_line_rejects_bad_options(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_info:
        _campaign_parser().parse_args(["montecarlo", *argv])
    assert exit_info.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize("extra, message", [
    ([], "needs --samples"),
    (["--samples", "1", "--scheduler", "localhost:8786"], "--scheduler = 'localhost:8786' must read tcp://HOST:PORT"),
    (["--samples", "1", "--scheduler", "tcp://127.0.0.1:99999"], "'tcp://127.0.0.1:99999'"),
    (["--samples", "1", "--out", "{file}/sub"], "is not a writable folder"),
    (["--samples", "1", "--fmus", "{tmp}/nofmus"], "run `orthoglide build`"),
])
def test_command_line_usage_errors_exit_2(extra, message, fmu_dir, native_fmu_dir, tmp_path, capsys):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    extra = [e.format(file=blocker, tmp=tmp_path) for e in extra]
    if "--fmus" not in extra:
        extra += ["--fmus", str(fmu_dir)]
    if "--out" not in extra:
        extra += ["--out", str(tmp_path / "out")]
    args = _campaign_parser().parse_args(["montecarlo", *extra])
    assert run_montecarlo_from_args(args) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err


def test_unreachable_scheduler_is_a_usage_error(fmu_dir, tmp_path):
    import socket

    with socket.socket() as s:  # a free port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    cfg = MonteCarloConfig(samples=1, controllers=("ctc",), fmu_dir=str(fmu_dir))
    with pytest.raises(MonteCarloError, match=f"tcp://127.0.0.1:{port}.*cannot connect"):
        run_montecarlo(cfg, tmp_path / "out", scheduler=f"tcp://127.0.0.1:{port}", progress=False,
                       connect_timeout=2.0)


SCRIPT_AFTER_A_PYTHONFMU_RUN = '''
import sys
from pathlib import Path

def main():
    from orthoglide.simulation.runner import run_scenario
    from orthoglide.simulation.scenarios import Scenario
    from orthoglide.campaigns.montecarlo import MonteCarloConfig, run_montecarlo

    # the FMUs' scripts import their bundled copies of our packages, from folders the run removes
    run_scenario(Scenario(controller="gpc", trajectory="hold", stop_time=0.05, fmu_dir=sys.argv[1]))
    import fmu_support
    assert "resources" in fmu_support.__file__, fmu_support.__file__
    outcome = run_montecarlo(MonteCarloConfig(samples=2, controllers=("ctc",), fmu_dir=sys.argv[2]),
                             Path(sys.argv[3]), workers=2, progress=False)
    print("runs", outcome.runs, "failed", len(outcome.failures))

if __name__ == "__main__":
    main()
'''


def test_a_campaign_after_a_pythonfmu_run_in_the_same_script(fmu_dir, native_fmu_dir, tmp_path):
    """A script that first runs the pythonfmu FMUs through our master (its process then holds the
    FMUs' bundled copies of our packages) and then a campaign: the workers' environment is checked
    against the installed packages, not against those copies, and the campaign runs."""
    import subprocess
    import sys

    script = tmp_path / "script.py"
    script.write_text(SCRIPT_AFTER_A_PYTHONFMU_RUN)
    done = subprocess.run([sys.executable, str(script), str(fmu_dir), str(native_fmu_dir), str(tmp_path / "mc")],
                          capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "runs 6 failed 0" in done.stdout


@pytest.mark.parametrize("chunk", [16, 5])
def test_the_fast_path_gives_the_reference_paths_outcomes_to_the_bit(native_fmu_dir, monkeypatch, chunk):
    """run_tasks (instances reset between runs or set back to their state after initialisation,
    the metrics of a chunk of tasks in numpy) against run_task (fresh instances, pandas), task by
    task, a failing plant among them: the same outcomes, with chunks of all the tasks of a
    controller and of fewer."""
    from orthoglide.campaigns.montecarlo import fast_tasks
    from orthoglide.campaigns.montecarlo.execution import _task

    monkeypatch.setattr(fast_tasks, "CHUNK", chunk)
    cfg = MonteCarloConfig(samples=7, fmu_dir=str(native_fmu_dir), seed=3, overrides={2: {"platform_mass_error": -2.0}})
    tasks = [_task(cfg, cfg.sample(i), c) for i in range(cfg.samples) for c in cfg.controllers]
    expected = [mc_worker.run_task(None, None, task) for task in tasks]
    assert sum(not e["ok"] for e in expected) == 3
    for _ in range(2):  # on new systems, then on those of the first batch
        fast = mc_worker.run_tasks(None, None, tasks)
        assert all(set(f.pop("seconds")) >= {"loop", "metrics", "total"} for f in fast)
        assert [repr(f) for f in fast] == [repr(e) for e in expected]
