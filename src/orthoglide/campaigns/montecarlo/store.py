"""The files of a Monte Carlo campaign as it runs, and the resume bookkeeping: ``campaign.json``
(the settings ``--resume`` checks), one file per finished task in ``samples/`` (``<key>.csv`` or
``<key>.failed.json``, written atomically as each task arrives) and their merge into ``samples.csv``
and ``failures.csv``, streamed file by file in (sample, controller) order: nothing holds all runs.
A task has one file name, so a task computed twice (its worker died after it finished) is recorded
once."""

from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path
from typing import Mapping


from .config import METRICS, MonteCarloConfig, MonteCarloError

__all__ = ["task_key", "prepare_out", "record", "finished_keys", "merge", "sample_columns", "FAILURE_COLUMNS"]

FAILURE_COLUMNS = ("sample", "controller", "stage", "error")


def task_key(index: int, controller: str) -> str:
    return f"s{index:06d}_{controller}"


def _writable(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise MonteCarloError(f"--out {str(out)!r} is not a writable folder: {err.strerror or err}") from None


def prepare_out(config: MonteCarloConfig, out: Path, resume: bool) -> Path:
    """Check ``out``, record the settings; without ``resume`` forget previous samples."""
    from orchestration.results import atomic_write_text

    _writable(out)
    samples_dir = out / "samples"
    settings = out / "campaign.json"
    identity = config.identity()
    if resume and settings.exists():
        previous = json.loads(settings.read_text())
        changed = sorted(k for k in set(previous) | set(identity) if previous.get(k) != identity.get(k))
        if changed:
            detail = ", ".join(f"{k}: {previous.get(k)!r} then, {identity.get(k)!r} now" for k in changed)
            raise MonteCarloError(f"--resume: {out} holds a campaign with other settings ({detail}); "
                                  "use another --out or drop --resume")
    elif not resume and samples_dir.exists():
        for old in list(samples_dir.glob("s*_*.csv")) + list(samples_dir.glob("s*_*.failed.json")):
            old.unlink()
    samples_dir.mkdir(exist_ok=True)
    atomic_write_text(settings, json.dumps(identity, indent=2, sort_keys=True) + "\n")
    return samples_dir


def _labels(task: Mapping) -> dict:
    return {"sample": task["sample"], "controller": task["controller"], **task["parameters"],
            "noise_seed": task["noise_seed"]}


def _cell(value) -> str:
    """A CSV cell: floats with 17 significant digits (they read back exactly), NaN empty, as pandas."""
    if isinstance(value, float):
        return "" if math.isnan(value) else format(value, ".17g")
    return str(value)


def record(samples_dir: Path, task: Mapping, outcome: Mapping) -> None:
    """Write one finished task atomically: ``<key>.csv`` (one row) or ``<key>.failed.json``."""
    from orchestration.results import atomic_write_text

    key = task_key(task["sample"], task["controller"])
    failed = samples_dir / f"{key}.failed.json"
    if outcome.get("ok"):
        row = {**_labels(task), **outcome["row"]}
        text = io.StringIO()
        writer = csv.writer(text, lineterminator="\n")
        writer.writerow(row)
        writer.writerow(_cell(v) for v in row.values())
        atomic_write_text(samples_dir / f"{key}.csv", text.getvalue())
        failed.unlink(missing_ok=True)
    else:
        record = {**_labels(task), "stage": outcome.get("stage", "worker"), "error": outcome.get("error", ""),
                  "traceback": outcome.get("traceback", "")}
        atomic_write_text(failed, json.dumps(record, indent=2, sort_keys=True) + "\n")


def finished_keys(samples_dir: Path) -> set[str]:
    """The keys of the tasks finished without failure in ``samples_dir``."""
    if not samples_dir.is_dir():
        return set()
    return {entry.name[:-4] for entry in os.scandir(samples_dir)
            if entry.name.endswith(".csv") and not entry.name.startswith(".")}


def sample_columns(config: MonteCarloConfig) -> list[str]:
    """The columns of ``samples.csv``: sample, controller, the drawn parameters, noise seed, metrics."""
    return ["sample", "controller", *config.ranges, "noise_seed", *METRICS]


def _tmp(path: Path):
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def merge(config: MonteCarloConfig, samples_dir: Path, out: Path) -> tuple[Path, Path, int, int]:
    """Write ``out/samples.csv`` and ``out/failures.csv`` from the task files of this N and these
    controllers, one file at a time; return their paths and their numbers of rows."""
    columns = sample_columns(config)
    fail_columns = [*FAILURE_COLUMNS, *config.ranges, "noise_seed"]
    paths = out / "samples.csv", out / "failures.csv"
    tmps = [_tmp(p) for p in paths]
    n_rows = n_failed = 0
    try:
        with open(tmps[0], "w", newline="") as rows, open(tmps[1], "w", newline="") as fails:
            row_writer, fail_writer = csv.writer(rows, lineterminator="\n"), csv.writer(fails, lineterminator="\n")
            row_writer.writerow(columns)
            fail_writer.writerow(fail_columns)
            for i in range(config.samples):
                for c in config.controllers:
                    key = task_key(i, c)
                    done, failed = samples_dir / f"{key}.csv", samples_dir / f"{key}.failed.json"
                    if done.exists():
                        with open(done, newline="") as handle:
                            header, values = list(csv.reader(handle))[:2]
                        entry = dict(zip(header, values))
                        row_writer.writerow([entry.get(k, "") for k in columns])
                        n_rows += 1
                    elif failed.exists():
                        entry = json.loads(failed.read_text())
                        fail_writer.writerow(["" if entry.get(k) is None else entry.get(k) for k in fail_columns])
                        n_failed += 1
        for tmp, path in zip(tmps, paths):
            os.replace(tmp, path)
    finally:
        for tmp in tmps:
            tmp.unlink(missing_ok=True)
    return paths[0], paths[1], n_rows, n_failed
