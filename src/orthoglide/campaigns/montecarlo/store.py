"""The files of a Monte Carlo campaign as it runs, and the resume bookkeeping: ``campaign.json``
(the settings ``--resume`` checks), one file per finished task in ``samples/`` (``<key>.csv`` or
``<key>.failed.json``, written atomically) and their merge into the tables."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Mapping

import pandas as pd

from .config import METRICS, MonteCarloConfig, MonteCarloError

__all__ = ["task_key", "prepare_out", "record", "merge"]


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


def record(samples_dir: Path, task: Mapping, outcome: Mapping) -> None:
    """Write one finished task atomically: ``<key>.csv`` (one row) or ``<key>.failed.json``."""
    from orchestration.results import atomic_write_text

    key = task_key(task["sample"], task["controller"])
    failed = samples_dir / f"{key}.failed.json"
    if outcome.get("ok"):
        row = pd.DataFrame([{**_labels(task), **outcome["row"]}])
        atomic_write_text(samples_dir / f"{key}.csv", row.to_csv(index=False, float_format="%.17g"))
        failed.unlink(missing_ok=True)
    else:
        record = {**_labels(task), "stage": outcome.get("stage", "worker"), "error": outcome.get("error", ""),
                  "traceback": outcome.get("traceback", "")}
        atomic_write_text(failed, json.dumps(record, indent=2, sort_keys=True) + "\n")


def merge(config: MonteCarloConfig, samples_dir: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The campaign's finished rows and failures (tasks of this N and these controllers only)."""
    names = list(config.ranges)
    rows, failures = [], []
    for i in range(config.samples):
        for c in config.controllers:
            key = task_key(i, c)
            done, failed = samples_dir / f"{key}.csv", samples_dir / f"{key}.failed.json"
            if done.exists():
                rows.append(pd.read_csv(done))
            elif failed.exists():
                failures.append(json.loads(failed.read_text()))
    columns = ["sample", "controller", *names, "noise_seed", *METRICS]
    samples = pd.concat(rows, ignore_index=True)[columns] if rows else pd.DataFrame(columns=columns)
    fail_columns = ["sample", "controller", "stage", "error", *names, "noise_seed"]
    failed = pd.DataFrame([{k: f.get(k) for k in fail_columns} for f in failures], columns=fail_columns)
    return samples, failed
