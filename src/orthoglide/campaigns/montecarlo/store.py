"""The files of a Monte Carlo campaign as it runs, and the resume bookkeeping: ``campaign.json``
(the settings ``--resume`` checks), the finished tasks as framed records appended to one file per
client session in ``samples/`` (:mod:`.records`: a batch of records per write, fsync'd as it
arrives), and their merge into ``samples.csv`` and ``failures.csv`` in (sample, controller) order,
record by record: the merge holds each task's position in the files, not its row. The file count
does not grow with the tasks. A task recorded twice (a failed task run again by ``--resume``) is
merged once: its first ``ok`` record, else its last failure."""

from __future__ import annotations

import csv
import json
import math
import os
from pathlib import Path
from typing import Mapping


from .config import METRICS, MonteCarloConfig, MonteCarloError
from .records import RECORD_FILES, encode, read_payload, scan, task_key

__all__ = ["task_key", "prepare_out", "encode_outcome", "finished_keys", "merge", "sample_columns", "FAILURE_COLUMNS"]

FAILURE_COLUMNS = ("sample", "controller", "stage", "error")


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
        # the record files, and the per-task files of the store's earlier format
        for pattern in (RECORD_FILES, "s*_*.csv", "s*_*.failed.json"):
            for old in samples_dir.glob(pattern):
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


def encode_outcome(task: Mapping, outcome: Mapping) -> bytes:
    """The record of one finished task: its ``samples.csv`` cells (floats with 17 significant
    digits) or its failure (with the sample's parameters), for :class:`~.records.RecordWriter`."""
    if outcome.get("ok"):
        row = {key: _cell(value) for key, value in {**_labels(task), **outcome["row"]}.items()}
        return encode(task["sample"], task["controller"], True, row)
    failure = {**_labels(task), "stage": outcome.get("stage", "worker"), "error": outcome.get("error", ""),
               "traceback": outcome.get("traceback", "")}
    return encode(task["sample"], task["controller"], False, failure)


def finished_keys(samples_dir: Path) -> set[str]:
    """The keys of the tasks finished without failure in ``samples_dir`` (intact records only)."""
    return set(scan(samples_dir).done)


def sample_columns(config: MonteCarloConfig) -> list[str]:
    """The columns of ``samples.csv``: sample, controller, the drawn parameters, noise seed, metrics."""
    return ["sample", "controller", *config.ranges, "noise_seed", *METRICS]


def _tmp(path: Path):
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def merge(config: MonteCarloConfig, samples_dir: Path, out: Path) -> tuple[Path, Path, int, int]:
    """Write ``out/samples.csv`` and ``out/failures.csv`` from the records of this N and these
    controllers, one record at a time; return their paths and their numbers of rows."""
    columns = sample_columns(config)
    fail_columns = [*FAILURE_COLUMNS, *config.ranges, "noise_seed"]
    paths = out / "samples.csv", out / "failures.csv"
    tmps = [_tmp(p) for p in paths]
    found = scan(samples_dir)
    reader = read_payload(found.files)
    n_rows = n_failed = 0
    try:
        with open(tmps[0], "w", newline="") as rows, open(tmps[1], "w", newline="") as fails:
            row_writer, fail_writer = csv.writer(rows, lineterminator="\n"), csv.writer(fails, lineterminator="\n")
            row_writer.writerow(columns)
            fail_writer.writerow(fail_columns)
            for i in range(config.samples):
                for c in config.controllers:
                    where = found.position(task_key(i, c))
                    if where is None:
                        continue
                    ok, position = where
                    entry = reader.payload(position)
                    if ok:
                        row_writer.writerow([entry.get(k, "") for k in columns])
                        n_rows += 1
                    else:
                        fail_writer.writerow(["" if entry.get(k) is None else entry.get(k) for k in fail_columns])
                        n_failed += 1
        for tmp, path in zip(tmps, paths):
            os.replace(tmp, path)
    finally:
        reader.close()
        for tmp in tmps:
            tmp.unlink(missing_ok=True)
    return paths[0], paths[1], n_rows, n_failed
