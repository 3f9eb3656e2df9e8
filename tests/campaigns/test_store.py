"""The Monte Carlo result store (orthoglide.campaigns.montecarlo.store): one SQLite database per
campaign, a transaction per arriving batch, the merge of a task recorded twice, the export of
samples.csv / failures.csv; a client SIGKILLed mid-transaction, a database damaged by hand, two
clients on one folder."""

from __future__ import annotations

import functools
import math
import os
import signal
import struct
import subprocess
import sys
import time

import pytest

from orthoglide.campaigns.montecarlo import MonteCarloConfig, MonteCarloError
from orthoglide.campaigns.montecarlo.store import DATABASE, export, finished_keys, open_store, prepare_out

CONFIG = MonteCarloConfig(samples=4, controllers=("ctc", "gpc"))


def _task(sample: int, controller: str, config: MonteCarloConfig = CONFIG) -> dict:
    drawn = config.sample(sample)
    return {"sample": sample, "controller": controller, "parameters": dict(drawn.parameters),
            "noise_seed": drawn.noise_seed}


def _ok(sample: int) -> dict:
    return {"ok": True, "runs": 3, "row": {"rmse_m": 1e-4 * (sample + 1) / 3, "max_error_m": 2e-4,
                                           "force_noise_rms_N": 60.0, "force_peak_N": math.nan,
                                           "load_peak_error_m": 1e-5, "load_settling_time_s": math.inf}}


FAILED = {"ok": False, "runs": 1, "stage": "tracking with noise", "error": "FMUError: bad\nparameter, \"quoted\""}
ALL = [(s, c) for s in range(4) for c in CONFIG.controllers]


def _results(tasks) -> list[tuple[dict, dict]]:
    return [(_task(s, c), FAILED if s == 1 else _ok(s)) for s, c in tasks]


def _tables(folder, *batches, config: MonteCarloConfig = CONFIG) -> tuple[bytes, bytes]:
    """The exported tables of a store fed ``batches`` (lists of results), each in one transaction."""
    store = prepare_out(config, folder, resume=False)
    try:
        for batch in batches:
            store.append(batch)
        export(config, store, folder)
    finally:
        store.close()
    return (folder / "samples.csv").read_bytes(), (folder / "failures.csv").read_bytes()


def test_the_tables_hold_the_cells_as_before_and_only_the_database_stays(tmp_path):
    rows, failures = _tables(tmp_path, _results(ALL[:4]), _results(ALL[4:]))
    drawn = CONFIG.sample(0)
    first = (f"0,ctc,{','.join(format(v, '.17g') for v in drawn.parameters.values())},{drawn.noise_seed},"
             f"{format(1e-4 / 3, '.17g')},0.00020000000000000001,60,,1.0000000000000001e-05,inf\n")
    assert rows.splitlines(keepends=True)[1] == first.encode()
    assert rows.count(b"\n") == 1 + 6
    assert failures.count(b"bad\nparameter, \"\"quoted\"\"") == 2 and b"\n1,ctc,tracking with noise," in failures
    assert repr(CONFIG.sample(1).parameters["platform_mass_error"]).encode() in failures  # as the csv module writes it
    assert sorted(p.name for p in tmp_path.iterdir()) == [DATABASE, "failures.csv", "samples.csv"]  # WAL folded in


def test_a_task_recorded_twice_is_merged_once(tmp_path):
    retried = [(_task(1, "ctc"), _ok(1)), (_task(3, "gpc"), FAILED), (_task(0, "gpc"), FAILED)]
    later = [(_task(1, "gpc"), dict(FAILED, error="second failure"))]
    rows, failures = _tables(tmp_path, _results(ALL), retried, later)
    # a finished row replaces a failure (1 ctc), is not replaced by a later failure (3 gpc, 0 gpc),
    # and of two failures the later one stays (1 gpc)
    assert finished_keys(tmp_path) == {f"s{s:06d}_{c}" for s, c in ALL} - {"s000001_gpc"}
    assert rows.count(b"\n") == 1 + 7 and b"\n1,ctc," in rows
    assert failures.splitlines()[1].startswith(b"1,gpc,tracking with noise,second failure,")
    assert len(failures.splitlines()) == 2


_WRITER = """
import sys
from pathlib import Path
sys.path.insert(0, {tests!r})
from test_store import CONFIG_BIG, batch
from orthoglide.campaigns.montecarlo.store import prepare_out
store = prepare_out(CONFIG_BIG, Path({out!r}), resume=False)
for b in range(10**6):
    store.append(batch(b))
    print(b, flush=True)
"""
CONFIG_BIG = MonteCarloConfig(samples=2000, controllers=("ctc", "gpc", "rgpc"))
BATCH = 60  # tasks per transaction: 20 samples of 3 controllers


@functools.lru_cache(maxsize=None)
def batch(number: int) -> list[tuple[dict, dict]]:
    tasks = [(i, c) for i in range(number * BATCH // 3, (number + 1) * BATCH // 3) for c in CONFIG_BIG.controllers]
    return [(_task(s, c, CONFIG_BIG), FAILED if s % 7 == 1 else _ok(s)) for s, c in tasks if s < CONFIG_BIG.samples]


def _ok_keys(number: int) -> set[str]:
    return {f"s{t['sample']:06d}_{t['controller']}" for t, o in batch(number) if o["ok"]}


@pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL is POSIX")
def test_a_client_killed_mid_transaction_loses_at_most_its_batch_and_resume_completes_it(tmp_path):
    batches = -(-CONFIG_BIG.samples * 3 // BATCH)
    expected = _tables(tmp_path / "whole", *(batch(b) for b in range(batches)), config=CONFIG_BIG)
    for attempt, delay in enumerate((0.05, 0.13, 0.31)):  # the kill lands at different points of a write
        out = tmp_path / f"killed{attempt}"
        out.mkdir()
        writer = subprocess.Popen([sys.executable, "-c", _WRITER.format(tests=os.path.dirname(__file__), out=str(out))],
                                  stdout=subprocess.PIPE, text=True)
        reported = -1
        while reported < 2:  # a few batches committed, the next ones being written
            reported = int(writer.stdout.readline())
        time.sleep(delay)
        writer.send_signal(signal.SIGKILL)
        lines = writer.stdout.read().split()
        writer.wait()
        reported = int(lines[-1]) if lines else reported
        assert reported < batches - 1, "the writer ended before it was killed"
        # whole batches only: every batch it reported, at most the one in flight too, nothing torn
        keys = finished_keys(out)
        committed = [b for b in range(batches) if _ok_keys(b) & keys]
        assert committed == list(range(len(committed))) and len(committed) in (reported + 1, reported + 2)
        assert all(_ok_keys(b) <= keys for b in committed)
        # --resume: the tasks not finished are run again (a failure too), the tables are the uninterrupted ones
        store = open_store(CONFIG_BIG, out)
        try:
            done = store.finished_keys()
            store.append([(t, o) for b in range(batches) for t, o in batch(b)
                          if f"s{t['sample']:06d}_{t['controller']}" not in done])
            export(CONFIG_BIG, store, out)
        finally:
            store.close()
        assert ((out / "samples.csv").read_bytes(), (out / "failures.csv").read_bytes()) == expected, attempt


def _store_with(folder, results) -> None:
    store = prepare_out(CONFIG, folder, resume=False)
    store.append(results)
    store.close()


def test_a_damaged_database_is_refused_never_used(tmp_path):
    marked = _ok(0)
    marked["row"]["rmse_m"] = 0.123456789  # a value to find in the file
    results = [(_task(0, "ctc"), marked), *_results(ALL[1:])]
    # a changed byte in a value: the row's checksum says so when the rows are read
    folder = tmp_path / "value"
    _store_with(folder, results)
    path = folder / DATABASE
    data = bytearray(path.read_bytes())
    at = data.index(struct.pack(">d", 0.123456789))
    data[at + 7] ^= 0x01
    path.write_bytes(bytes(data))
    store = open_store(CONFIG, folder)
    try:
        with pytest.raises(MonteCarloError, match="does not match its checksum; it was not used"):
            store.finished_keys()
        with pytest.raises(MonteCarloError, match="does not match its checksum"):
            export(CONFIG, store, folder)
    finally:
        store.close()
    assert not (folder / "samples.csv").exists()
    with pytest.raises(MonteCarloError, match="does not match its checksum"):
        finished_keys(folder)
    # a damaged header, a file cut in half, pages overwritten: refused at open, with what to do
    for name, damage in (("header", lambda d: b"\0" * 100 + d[100:]), ("cut", lambda d: d[:len(d) // 2]),
                         ("pages", lambda d: d[:1024] + b"\xff" * 2048 + d[3072:])):
        folder = tmp_path / name
        _store_with(folder, results)
        path = folder / DATABASE
        path.write_bytes(damage(path.read_bytes()))
        with pytest.raises(MonteCarloError, match=rf"{DATABASE} is damaged .*it was not used: move it away"):
            open_store(CONFIG, folder)
        # without --resume the campaign starts afresh
        _tables(folder, _results(ALL))


def test_two_clients_on_one_out_are_refused(tmp_path):
    store = prepare_out(CONFIG, tmp_path, resume=False)
    second = ("import sys\nfrom pathlib import Path\nfrom orthoglide.campaigns.montecarlo import MonteCarloConfig\n"
              "from orthoglide.campaigns.montecarlo.store import prepare_out\n"
              "try:\n    prepare_out(MonteCarloConfig(samples=4, controllers=('ctc', 'gpc')), Path(sys.argv[1]), False)\n"
              "except Exception as err:\n    print(err)\n    sys.exit(2)\n")
    try:
        store.append(_results(ALL[:2]))
        refused = subprocess.run([sys.executable, "-c", second, str(tmp_path)], capture_output=True, text=True)
        assert refused.returncode == 2 and "is in use by another campaign client" in refused.stdout, refused
        assert finished_keys(tmp_path) == {"s000000_ctc", "s000000_gpc"}  # the second client removed nothing
    finally:
        store.close()
    assert subprocess.run([sys.executable, "-c", second, str(tmp_path)]).returncode == 0  # free once the first ended
