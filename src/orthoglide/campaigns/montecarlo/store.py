"""The store of a Monte Carlo campaign: one SQLite database per campaign, ``DIR/campaign.sqlite``.

It holds the settings ``--resume`` checks (table ``settings``), every finished task (table
``samples``: its drawn parameters and metrics, one row per (sample, controller)) and every failed
one (table ``failures``: its stage, message and traceback). The client alone writes it, in WAL
mode, one transaction per arriving batch of results, each committed with an fsync
(``synchronous=FULL``): a client killed at any point loses at most the batch it was writing, and
a reader (the ``sqlite3`` shell, pandas) may query the database while the campaign runs.

A task recorded twice (a failure run again by ``--resume``) is merged as follows: its first
finished row stays, a finished row removes its failure, and of two failures the later one stays.
``--resume`` is a query of the finished keys. Every row carries a checksum of its values (CRC-32),
checked when the rows are read, and the database's structure is checked (``PRAGMA quick_check``)
when a campaign is resumed: a database damaged by hand is refused with a message that says so,
never used. One client at a time: a second one on the same ``DIR`` is refused (an exclusive
``flock`` of the folder, held until the client ends).

:func:`export` writes ``samples.csv`` and ``failures.csv`` from it at the end, row by row, in
(sample, controller) order, with the same bytes as the earlier record files gave."""

from __future__ import annotations

import csv
import json
import math
import os
import sqlite3
import zlib
from pathlib import Path
from typing import Iterable, Mapping

from .config import METRICS, MonteCarloConfig, MonteCarloError

__all__ = ["DATABASE", "SCHEMA_VERSION", "FAILURE_COLUMNS", "Store", "task_key", "prepare_out", "open_store",
           "export", "sample_columns", "count_finished", "finished_keys"]

DATABASE = "campaign.sqlite"
SCHEMA_VERSION = 1  # PRAGMA user_version of a campaign database
APPLICATION_ID = 0x4F474D43  # PRAGMA application_id: "OGMC", an orthoglide Monte Carlo campaign
FAILURE_COLUMNS = ("sample", "controller", "stage", "error")
_EARLIER_FORMAT = ("campaign.json", "samples")  # the settings file and record folder of the earlier store


def task_key(index: int, controller: str) -> str:
    """The name of one (sample, controller) task, e.g. ``s000042_gpc``."""
    return f"s{index:06d}_{controller}"


def sample_columns(config: MonteCarloConfig) -> list[str]:
    """The columns of ``samples.csv``: sample, controller, the drawn parameters, noise seed, metrics."""
    return ["sample", "controller", *config.ranges, "noise_seed", *METRICS]


def _quote(name: str) -> str:
    return '"' + name.replace('"', '""') + '"'


def _real(value) -> float | None:
    """A REAL cell: NaN is NULL (SQLite has no NaN), -0.0 is 0.0 (SQLite keeps no sign of zero)."""
    value = float(value)
    return None if math.isnan(value) else value + 0.0


def _checksum(values: Iterable) -> int:
    return zlib.crc32(repr(tuple(values)).encode())


class Store:
    """An open campaign database (from :func:`prepare_out` or :func:`open_store`), locked for this client.

    Parameters
    ----------
    path : pathlib.Path
        The database file.
    connection : sqlite3.Connection
        Its connection.
    parameters : list of str
        The drawn parameters (its columns).
    lock : int or None
        The file descriptor of the folder's lock.
    """

    def __init__(self, path: Path, connection: sqlite3.Connection, parameters: list[str], lock: int | None):
        self.path, self.db, self.parameters, self._lock = path, connection, list(parameters), lock
        self.sample_fields = ["sample", "controller", *self.parameters, "noise_seed", *METRICS]
        self.failure_fields = ["sample", "controller", "stage", "error", "traceback", *self.parameters, "noise_seed"]
        row = self.db.execute("SELECT coalesce(max(batch), -1) + 1 FROM (SELECT batch FROM samples UNION ALL "
                              "SELECT batch FROM failures)").fetchone()
        self.batch = row[0]

    # -- writing ---------------------------------------------------------------------------------
    def _sample_row(self, task: Mapping, row: Mapping) -> list:
        values = [int(task["sample"]), str(task["controller"]),
                  *(_real(task["parameters"][p]) for p in self.parameters), int(task["noise_seed"]),
                  *(_real(row[m]) for m in METRICS)]
        return values + [self.batch, _checksum(values)]

    def _failure_row(self, task: Mapping, outcome: Mapping) -> list:
        values = [int(task["sample"]), str(task["controller"]), str(outcome.get("stage", "worker")),
                  str(outcome.get("error", "")), str(outcome.get("traceback", "")),
                  *(_real(task["parameters"][p]) for p in self.parameters), int(task["noise_seed"])]
        return values + [self.batch, _checksum(values)]

    def append(self, results: list[tuple[Mapping, Mapping]]) -> None:
        """Record the ``(task, outcome)`` pairs of one arriving batch in one transaction (durable on return)."""
        if not results:
            return
        rows = [self._sample_row(task, outcome["row"]) for task, outcome in results if outcome.get("ok")]
        failed = [self._failure_row(task, outcome) for task, outcome in results if not outcome.get("ok")]
        names = ", ".join(_quote(n) for n in [*self.sample_fields, "batch", "checksum"])
        failure_names = ", ".join(_quote(n) for n in [*self.failure_fields, "batch", "checksum"])
        db = self.db
        db.execute("BEGIN IMMEDIATE")
        try:
            db.executemany(f"INSERT OR IGNORE INTO samples ({names}) VALUES ({', '.join('?' * (len(self.sample_fields) + 2))})",
                           rows)
            db.executemany("DELETE FROM failures WHERE sample = ? AND controller = ?", [r[:2] for r in rows])
            db.executemany(f"INSERT OR REPLACE INTO failures ({failure_names}) SELECT "
                           f"{', '.join('?' * (len(self.failure_fields) + 2))} WHERE NOT EXISTS "
                           "(SELECT 1 FROM samples WHERE sample = ? AND controller = ?)",
                           [r + r[:2] for r in failed])
            db.execute("COMMIT")
        except BaseException:
            if db.in_transaction:
                db.rollback()
            raise
        self.batch += 1

    # -- reading ---------------------------------------------------------------------------------
    def _rows(self, table: str, fields: list[str], where: str = "", args: tuple = ()):
        """The rows of ``table`` (their checksums checked), ordered by sample."""
        cursor = self.db.execute(f"SELECT {', '.join(_quote(n) for n in fields)}, checksum FROM {table} {where} "
                                 "ORDER BY sample", args)
        for row in cursor:
            if _checksum(row[:-1]) != row[-1]:
                raise MonteCarloError(f"{self.path} is damaged: the row of sample {row[0]}, {row[1]} in table "
                                      f"{table} does not match its checksum; it was not used (move the file away, "
                                      "or run without --resume to start the campaign afresh)")
            yield row[:-1]

    def finished_keys(self) -> set[str]:
        """The keys (:func:`task_key`) of the tasks finished without failure."""
        return {task_key(row[0], row[1]) for row in self._rows("samples", self.sample_fields)}

    def close(self) -> None:
        """Close the database (its WAL folded in) and release the folder's lock."""
        try:
            self.db.close()
        finally:
            if self._lock is not None:
                os.close(self._lock)
                self._lock = None


def _lock(out: Path) -> int | None:
    """An exclusive, non-blocking lock of the folder ``out``, or MonteCarloError if another client holds it."""
    try:
        import fcntl
    except ImportError:  # no flock on this platform: one client per folder is the user's care
        return None
    fd = os.open(out, os.O_RDONLY)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        raise MonteCarloError(f"--out {str(out)!r} is in use by another campaign client (it holds the folder's "
                              "lock); wait for it to end, or use another --out") from None
    return fd


def _writable(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise MonteCarloError(f"--out {str(out)!r} is not a writable folder: {err.strerror or err}") from None


def _damaged(path: Path, detail: str) -> MonteCarloError:
    return MonteCarloError(f"{path} is damaged ({detail}); it was not used: move it away, or run without --resume "
                           "to start the campaign afresh")


def _connect(path: Path) -> sqlite3.Connection:
    db = sqlite3.connect(path, isolation_level=None, check_same_thread=False)
    db.execute("PRAGMA journal_mode = WAL")
    db.execute("PRAGMA synchronous = FULL")
    return db


def _create(path: Path, config: MonteCarloConfig) -> sqlite3.Connection:
    for suffix in ("", "-wal", "-shm", "-journal"):
        Path(f"{path}{suffix}").unlink(missing_ok=True)
    db = _connect(path)
    parameters = ", ".join(f"{_quote(p)} REAL NOT NULL" for p in config.ranges)
    metrics = ", ".join(f"{_quote(m)} REAL" for m in METRICS)
    db.executescript(f"""
        PRAGMA application_id = {APPLICATION_ID};
        PRAGMA user_version = {SCHEMA_VERSION};
        BEGIN;
        CREATE TABLE settings (name TEXT PRIMARY KEY, value TEXT NOT NULL);
        CREATE TABLE samples (sample INTEGER NOT NULL, controller TEXT NOT NULL, {parameters},
            noise_seed INTEGER NOT NULL, {metrics}, batch INTEGER NOT NULL, checksum INTEGER NOT NULL,
            PRIMARY KEY (sample, controller));
        CREATE TABLE failures (sample INTEGER NOT NULL, controller TEXT NOT NULL, stage TEXT NOT NULL,
            error TEXT NOT NULL, traceback TEXT NOT NULL, {parameters}, noise_seed INTEGER NOT NULL,
            batch INTEGER NOT NULL, checksum INTEGER NOT NULL, PRIMARY KEY (sample, controller));
        COMMIT;""")
    db.executemany("INSERT INTO settings VALUES (?, ?)",
                   [(k, json.dumps(v, sort_keys=True)) for k, v in sorted(config.identity().items())])
    return db


def _settings(db: sqlite3.Connection, path: Path) -> dict:
    try:
        found = db.execute("PRAGMA quick_check").fetchall()
        if found != [("ok",)]:
            raise _damaged(path, "; ".join(str(r[0]) for r in found[:3]))
        application, version = (db.execute(f"PRAGMA {p}").fetchone()[0] for p in ("application_id", "user_version"))
        if (application, version) != (APPLICATION_ID, SCHEMA_VERSION):
            raise MonteCarloError(f"{path} is not a campaign database of this version (application_id "
                                  f"{application:#x}, user_version {version}; expected {APPLICATION_ID:#x}, "
                                  f"{SCHEMA_VERSION}); use another --out or drop --resume")
        return {name: json.loads(value) for name, value in db.execute("SELECT name, value FROM settings")}
    except (sqlite3.DatabaseError, json.JSONDecodeError) as err:
        raise _damaged(path, str(err)) from None


def prepare_out(config: MonteCarloConfig, out: Path, resume: bool) -> Store:
    """Lock ``out`` for this client and open its database: with ``resume`` the existing one (checked;
    its settings must be ``config``'s), else a new one (previous samples are forgotten)."""
    _writable(out)
    lock = _lock(out)
    try:
        path = out / DATABASE
        earlier = [out / name for name in _EARLIER_FORMAT if (out / name).exists()]
        if resume and earlier and not path.exists():
            raise MonteCarloError(f"--resume: {out} holds a campaign of an earlier format ({earlier[0].name}); "
                                  "run it again without --resume")
        if resume and path.exists():
            db = _connect_checked(path)
            previous, identity = _settings(db, path), json.loads(json.dumps(config.identity()))
            changed = sorted(k for k in set(previous) | set(identity) if previous.get(k) != identity.get(k))
            if changed:
                db.close()
                detail = ", ".join(f"{k}: {previous.get(k)!r} then, {identity.get(k)!r} now" for k in changed)
                raise MonteCarloError(f"--resume: {out} holds a campaign with other settings ({detail}); "
                                      "use another --out or drop --resume")
        else:
            _forget_earlier_format(out)
            db = _create(path, config)
        store = Store(path, db, list(config.ranges), lock)
    except BaseException:
        if lock is not None:
            os.close(lock)
        raise
    return store


def _connect_checked(path: Path) -> sqlite3.Connection:
    try:
        return _connect(path)
    except sqlite3.DatabaseError as err:
        raise _damaged(path, str(err)) from None


def _forget_earlier_format(out: Path) -> None:
    """Remove the settings file and the record files of the earlier store, if any."""
    (out / "campaign.json").unlink(missing_ok=True)
    folder = out / "samples"
    if folder.is_dir():
        for old in [*folder.glob("records-*.log"), *folder.glob("s*_*.csv"), *folder.glob("s*_*.failed.json")]:
            old.unlink()
        try:
            folder.rmdir()
        except OSError:
            pass  # it holds files of the user's


def open_store(config: MonteCarloConfig, out: Path) -> Store:
    """The existing database of ``out``, checked and locked (to read it; tests and tools).

    Parameters
    ----------
    config : MonteCarloConfig
        The campaign (its parameters name the columns).
    out : pathlib.Path
        The campaign's folder.
    """
    return prepare_out(config, Path(out), resume=True)


def finished_keys(out: Path) -> set[str]:
    """The keys of the finished tasks in the database of ``out``, read while a client may be writing
    it (read-only, without the folder's lock; each row's checksum checked). Empty if there is none.

    Parameters
    ----------
    out : pathlib.Path
        The campaign's folder.
    """
    path = Path(out) / DATABASE
    if not path.is_file():
        return set()
    db = sqlite3.connect(f"{path.resolve().as_uri()}?mode=ro", uri=True)
    try:
        keys = set()
        if not db.execute("SELECT 1 FROM sqlite_master WHERE name = 'samples'").fetchone():
            return keys  # the client is creating it
        for row in db.execute("SELECT * FROM samples"):  # its columns: the values, batch, checksum
            if _checksum(row[:-2]) != row[-1]:
                raise MonteCarloError(f"{path} is damaged: the row of sample {row[0]}, {row[1]} does not match "
                                      "its checksum")
            keys.add(task_key(row[0], row[1]))
        return keys
    finally:
        db.close()


def count_finished(path: Path) -> int:
    """The number of finished tasks in the database ``path`` (0 if there is none or it cannot be read).

    Parameters
    ----------
    path : pathlib.Path
        A campaign database.
    """
    if not Path(path).is_file():
        return 0
    try:
        db = sqlite3.connect(f"{Path(path).resolve().as_uri()}?mode=ro", uri=True)
        try:
            return int(db.execute("SELECT count(*) FROM samples").fetchone()[0])
        finally:
            db.close()
    except sqlite3.Error:
        return 0


def _tmp(path: Path) -> Path:
    return path.with_name(f".{path.name}.{os.getpid()}.tmp")


def export(config: MonteCarloConfig, store: Store, out: Path) -> tuple[Path, Path, int, int]:
    """Write ``out/samples.csv`` and ``out/failures.csv`` from ``store``'s rows of this N and these
    controllers, one row at a time; return their paths and their numbers of rows."""
    columns = sample_columns(config)
    fail_columns = [*FAILURE_COLUMNS, *config.ranges, "noise_seed"]
    paths = out / "samples.csv", out / "failures.csv"
    tmps = [_tmp(p) for p in paths]
    rank = {c: i for i, c in enumerate(config.controllers)}
    where = (f"WHERE sample < ? AND controller IN ({', '.join('?' * len(rank))})", (config.samples, *rank))
    n_rows = n_failed = 0
    try:
        with open(tmps[0], "w", newline="") as rows, open(tmps[1], "w", newline="") as fails:
            row_writer, fail_writer = csv.writer(rows, lineterminator="\n"), csv.writer(fails, lineterminator="\n")
            row_writer.writerow(columns)
            fail_writer.writerow(fail_columns)
            for row in _by_controller(store._rows("samples", store.sample_fields, *where), rank):
                row_writer.writerow([_cell(v) for v in row])
                n_rows += 1
            keep = [store.failure_fields.index(c) for c in fail_columns]
            for row in _by_controller(store._rows("failures", store.failure_fields, *where), rank):
                fail_writer.writerow(["" if row[i] is None else row[i] for i in keep])
                n_failed += 1
        for tmp, path in zip(tmps, paths):
            os.replace(tmp, path)
    finally:
        for tmp in tmps:
            tmp.unlink(missing_ok=True)
    return paths[0], paths[1], n_rows, n_failed


def _by_controller(rows, rank: Mapping[str, int]):
    """``rows`` (ordered by sample) with each sample's rows in the campaign's controller order."""
    group, current = [], None
    for row in rows:
        if row[0] != current:
            yield from sorted(group, key=lambda r: rank[r[1]])
            group, current = [], row[0]
        group.append(row)
    yield from sorted(group, key=lambda r: rank[r[1]])


def _cell(value) -> str:
    """A CSV cell: floats with 17 significant digits (they read back exactly), NULL (NaN) empty, as pandas."""
    if value is None:
        return ""
    if isinstance(value, float):
        return format(value, ".17g")
    return str(value)
