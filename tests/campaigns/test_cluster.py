"""The Monte Carlo campaign (native FMUs, its default) on a real Dask cluster started as a user
starts one (``dask scheduler``, ``dask worker``, separate processes on 127.0.0.1), run through its
command line: a worker killed mid-campaign, the client stopped and resumed, workers with a wrong
environment, a lost scheduler."""

from __future__ import annotations

import contextlib
import shlex
import signal
import sqlite3
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from orthoglide.campaigns.montecarlo import PARAMETER_RANGES, draw_sample
from orthoglide.campaigns.montecarlo.store import DATABASE, finished_keys, task_key

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="process groups and signals are POSIX")

SEED = 5
# a range below the plant's allowed platform_mass_error [-0.9, 1]: about a quarter of the samples fail
FAILING_RANGE = (-1.3, 0.3)
OUTPUTS = ("samples.csv", "failures.csv", "summary.csv", "claims.csv", "claims_per_sample.csv", "SUMMARY.md",
           "boxplots.png")


def _argv(samples: int, fmu_dir: Path, address: str, out: Path) -> list[str]:
    low, high = FAILING_RANGE
    return ["--samples", str(samples), "--controllers", "ctc", "--seed", str(SEED), "--range",
            f"platform_mass_error={low}:{high}", "--fmus", str(fmu_dir), "--scheduler", address,
            "--out", str(out), "--cluster-timeout", "30"]


def _finished(out: Path) -> list[str]:
    """The keys of the tasks finished in ``out``'s database (the campaign may be writing)."""
    return sorted(finished_keys(out))


def _rows(out: Path) -> dict[str, tuple]:
    """The rows of the database's table ``samples`` by task key (none while there is no table)."""
    if not (out / DATABASE).is_file() or not _finished(out):
        return {}
    with contextlib.closing(sqlite3.connect(f"{(out / DATABASE).as_uri()}?mode=ro", uri=True)) as db:
        return {task_key(row[0], row[1]): row for row in db.execute("SELECT * FROM samples")}


def _drop_last_batch(out: Path) -> list[str]:
    """Delete the rows of the last batch recorded, as if the client had been killed before that
    transaction committed; return their task keys."""
    with contextlib.closing(sqlite3.connect(out / DATABASE)) as db, db:
        last = db.execute("SELECT max(batch) FROM samples").fetchone()[0]
        keys = [task_key(*row) for row in db.execute("SELECT sample, controller FROM samples WHERE batch = ?", (last,))]
        db.execute("DELETE FROM samples WHERE batch = ?", (last,))
        db.execute("DELETE FROM failures WHERE batch = ?", (last,))
    return keys


def _expected_failures(samples: int) -> list[int]:
    ranges = {**PARAMETER_RANGES, "platform_mass_error": FAILING_RANGE}
    return [i for i in range(samples) if draw_sample(SEED, i, ranges).parameters["platform_mass_error"] < -0.9]


def _check_every_sample_once(out: Path, samples: int) -> None:
    rows, failures = pd.read_csv(out / "samples.csv"), pd.read_csv(out / "failures.csv")
    assert not rows["sample"].duplicated().any() and not failures["sample"].duplicated().any()
    assert set(rows["sample"]).isdisjoint(failures["sample"])
    assert sorted([*rows["sample"], *failures["sample"]]) == list(range(samples))  # none lost
    assert list(failures["sample"]) == _expected_failures(samples)  # failures reported as failures
    assert failures["error"].str.contains("platform_mass_error = .* is outside the allowed range").all()
    assert (rows["rmse_m"] > 0).all()


def test_killed_worker_and_stopped_client_on_a_real_cluster(dask_processes, fmu_dir, native_fmu_dir, tmp_path):
    n = 60  # long enough (about 2 s on 2 workers) to be interrupted after a few tasks
    expected = _expected_failures(n)
    assert 0 < len(expected) < n // 2  # the seed gives some failures, not too many
    address, _ = dask_processes.scheduler()
    first = dask_processes.worker(address, "w1")
    dask_processes.worker(address, "w2")
    dask_processes.wait_for_workers(address, {"w1", "w2"})

    # uninterrupted: the reference files (exit 1: some tasks failed)
    reference = tmp_path / "reference"
    run = dask_processes.campaign(_argv(n, fmu_dir, address, reference), "reference")
    assert run.wait(timeout=180) == 1, dask_processes.output("reference")
    _check_every_sample_once(reference, n)

    # SIGKILL one worker (nanny and worker process) mid-campaign; a new worker joins later
    killed = tmp_path / "killed"
    run = dask_processes.campaign(_argv(n, fmu_dir, address, killed), "killed")
    at_kill = len(dask_processes.wait_until(lambda: len(_finished(killed)) >= 3 and _finished(killed), 120,
                                            "3 finished tasks"))
    dask_processes.kill(first, signal.SIGKILL)
    dask_processes.worker(address, "w3")
    assert run.wait(timeout=180) == 1, dask_processes.output("killed")
    assert first.wait(timeout=10) == -signal.SIGKILL
    assert at_kill < n - len(expected), "the campaign ended before the worker was killed"
    _check_every_sample_once(killed, n)
    for name in ("samples.csv", "failures.csv"):
        assert (killed / name).read_bytes() == (reference / name).read_bytes(), name

    # SIGTERM to the client mid-campaign: it keeps what finished and prints how to resume
    stopped = tmp_path / "stopped"
    run = dask_processes.campaign(_argv(n, fmu_dir, address, stopped), "stopped")
    dask_processes.wait_until(lambda: len({row[-2] for row in _rows(stopped).values()}) >= 2, 120,
                              "2 batches recorded")
    run.send_signal(signal.SIGTERM)
    assert run.wait(timeout=60) == 128 + signal.SIGTERM
    out, err = dask_processes.output("stopped")
    assert "stopped by SIGTERM" in err and "Traceback" not in err, err
    assert 3 <= len(_finished(stopped)) < n - len(expected), "the campaign ended before SIGTERM"
    assert len(pd.read_csv(stopped / "samples.csv")) == len(_finished(stopped))  # the tables hold what finished
    command = shlex.split(err.split("resume with:", 1)[1].strip().splitlines()[0])
    assert command[:3] == ["orthoglide", "campaign", "montecarlo"] and command[-1] == "--resume"
    # as if the client had been killed in its last transaction: that batch's tasks must run again
    torn = _drop_last_batch(stopped)
    kept, done = _rows(stopped), set(_finished(stopped))
    assert torn and not set(torn) & done and len(done) >= 2

    resumed = subprocess.run([str(Path(sys.executable).parent / "orthoglide"), *command[1:]], capture_output=True,
                             text=True, timeout=180)
    assert resumed.returncode == 1, resumed.stderr
    assert f"{len(done)} resumed" in resumed.stdout
    after = _rows(stopped)
    assert {key: after[key] for key in kept} == kept  # the earlier rows were not touched
    added = set(after) - set(kept)  # only the tasks not done before, the dropped batch's among them
    assert len(added) == n - len(expected) - len(done) and set(torn) <= added
    for name in OUTPUTS:
        assert (stopped / name).read_bytes() == (reference / name).read_bytes(), name

    # SIGKILL to the client mid-campaign: the database holds whole batches, --resume completes them
    crashed = tmp_path / "crashed"
    run = dask_processes.campaign(_argv(n, fmu_dir, address, crashed), "crashed")
    dask_processes.wait_until(lambda: len(_finished(crashed)) >= 3, 120, "3 finished tasks")
    run.send_signal(signal.SIGKILL)
    assert run.wait(timeout=60) == -signal.SIGKILL
    kept = _rows(crashed)
    assert 3 <= len(kept) < n - len(expected), "the campaign ended before SIGKILL"
    resumed = dask_processes.campaign([*_argv(n, fmu_dir, address, crashed), "--resume"], "crashed-resumed")
    assert resumed.wait(timeout=180) == 1, dask_processes.output("crashed-resumed")
    assert {key: row for key, row in _rows(crashed).items() if key in kept} == kept
    for name in OUTPUTS:
        assert (crashed / name).read_bytes() == (reference / name).read_bytes(), name


def _bare_environment(folder: Path) -> str:
    """A virtual environment with this one's libraries (Dask, numpy, FMPy) but not this package: its
    site-packages reaches ours through a path entry, whose .pth files (the editable install) Python
    does not process. Returns its interpreter."""
    import sysconfig

    subprocess.run([sys._base_executable, "-m", "venv", "--without-pip", str(folder)], check=True, timeout=120)
    python = folder / "bin" / "python"
    purelib = subprocess.run([str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             capture_output=True, text=True, check=True, timeout=60).stdout.strip()
    Path(purelib, "libraries-of-the-test-venv.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    check = subprocess.run([str(python), "-c", "import distributed, numpy, fmpy\nimport orthoglide"],
                           capture_output=True, text=True, timeout=60)
    assert "No module named 'orthoglide'" in check.stderr, check.stderr
    return str(python)


def _other_build(folder: Path) -> Path:
    """A copy of the model package with one line more: another build of the code the FMUs bundle."""
    import shutil

    import orthoglide_model

    target = folder / "orthoglide_model"
    shutil.copytree(Path(orthoglide_model.__file__).parent, target, ignore=shutil.ignore_patterns("__pycache__"))
    with open(target / "__init__.py", "a") as handle:
        handle.write("\n# another build\n")
    return folder


def test_workers_without_the_package_or_with_another_build_are_named(dask_processes, fmu_dir, native_fmu_dir,
                                                                    tmp_path):
    address, _ = dask_processes.scheduler()
    dask_processes.worker(address, "bare", python=_bare_environment(tmp_path / "bare-env"))
    dask_processes.worker(address, "other-build", env={"PYTHONPATH": str(_other_build(tmp_path / "other"))})
    workers = dask_processes.wait_for_workers(address, {"bare", "other-build"})

    run = dask_processes.campaign(_argv(2, fmu_dir, address, tmp_path / "out"), "bad-workers")
    assert run.wait(timeout=120) == 1  # an error within the timeouts, not a hang
    _, err = dask_processes.output("bad-workers")
    assert "Traceback" not in err, err
    assert f"worker bare ({workers['bare']}) cannot run the campaign's code: ModuleNotFoundError: " \
           "No module named 'orthoglide'" in err, err
    line = f"worker other-build ({workers['other-build']}) differs from the client: orthoglide_model sources: "
    assert line in err and str(tmp_path / "other" / "orthoglide_model") in err, err
    assert "install the client's build of orthoglide-fmi on every worker" in err
    assert not _finished(tmp_path / "out")  # nothing ran on them


def test_lost_scheduler_exits_1_keeps_finished_samples_and_says_how_to_resume(dask_processes, fmu_dir, native_fmu_dir,
                                                                              tmp_path):
    address, scheduler = dask_processes.scheduler()
    dask_processes.worker(address, "w1")
    dask_processes.wait_for_workers(address, {"w1"})
    out = tmp_path / "out"
    run = dask_processes.campaign(_argv(60, fmu_dir, address, out), "lost")
    dask_processes.wait_until(lambda: len(_finished(out)) >= 2, 120, "2 finished tasks")
    dask_processes.kill(scheduler, signal.SIGKILL)
    assert run.wait(timeout=60) == 1
    _, err = dask_processes.output("lost")
    assert "lost the connection to the scheduler" in err and "Traceback" not in err, err
    kept = _finished(out)
    assert 2 <= len(kept) < 60 - len(_expected_failures(60))
    assert f"{len(kept)} finished task(s) kept in {out / DATABASE}; resume with:" in err
    assert f"--scheduler {address} --resume" in err
    rows = pd.read_csv(out / "samples.csv")  # the tables hold what finished
    assert sorted(rows["sample"]) == sorted(int(key[1:7]) for key in kept)


def test_no_worker_left_exits_1_after_the_cluster_timeout(dask_processes, fmu_dir, native_fmu_dir, tmp_path):
    address, _ = dask_processes.scheduler()
    only = dask_processes.worker(address, "only")
    dask_processes.wait_for_workers(address, {"only"})
    out = tmp_path / "out"
    # 600 samples (about 4 s of tasks on one worker): the worker dies mid-campaign, not as it ends
    argv = [*_argv(600, fmu_dir, address, out)[:-1], "3"]  # --cluster-timeout 3
    run = dask_processes.campaign(argv, "orphaned")
    dask_processes.wait_until(lambda: len(_finished(out)) >= 2, 120, "2 finished tasks")
    dask_processes.kill(only, signal.SIGKILL)
    assert run.wait(timeout=60) == 1  # not a hang: the tasks had nowhere to run
    _, err = dask_processes.output("orphaned")
    assert f"no worker on the scheduler {address} for 3 s" in err and "Traceback" not in err, err
    assert "resume with:" in err and len(pd.read_csv(out / "samples.csv")) == len(_finished(out)) >= 2


def test_worker_of_another_build_joining_mid_campaign_is_named(dask_processes, fmu_dir, native_fmu_dir, tmp_path):
    address, _ = dask_processes.scheduler()
    dask_processes.worker(address, "good")
    dask_processes.wait_for_workers(address, {"good"})
    out = tmp_path / "out"
    run = dask_processes.campaign(_argv(3000, fmu_dir, address, out), "late")  # long enough for a worker to join
    dask_processes.wait_until(lambda: len(_finished(out)) >= 2, 120, "2 finished tasks")
    dask_processes.worker(address, "late-other-build", env={"PYTHONPATH": str(_other_build(tmp_path / "other"))})
    late = dask_processes.wait_for_workers(address, {"late-other-build"})["late-other-build"]
    assert run.wait(timeout=120) == 1
    _, err = dask_processes.output("late")
    assert f"worker {late} differs from the client: orthoglide_model sources: " in err and "Traceback" not in err, err
    assert 2 <= len(_finished(out)) < 3000 - len(_expected_failures(3000))  # stopped, not run to the end
