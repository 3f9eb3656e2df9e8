"""The Monte Carlo result store (orthoglide.campaigns.montecarlo.records and .store): framed records
appended per client session, a torn or damaged record detected wherever the write stopped, and the
merge into samples.csv / failures.csv that --resume relies on."""

from __future__ import annotations

import math

from orthoglide.campaigns.montecarlo import MonteCarloConfig
from orthoglide.campaigns.montecarlo.records import RecordWriter, decode, encode, record_files, scan
from orthoglide.campaigns.montecarlo.store import encode_outcome, finished_keys, merge

CONFIG = MonteCarloConfig(samples=4, controllers=("ctc", "gpc"))


def _task(sample: int, controller: str) -> dict:
    drawn = CONFIG.sample(sample)
    return {"sample": sample, "controller": controller, "parameters": dict(drawn.parameters),
            "noise_seed": drawn.noise_seed}


def _ok(sample: int) -> dict:
    return {"ok": True, "runs": 3, "row": {"rmse_m": 1e-4 * (sample + 1) / 3, "max_error_m": 2e-4,
                                           "force_noise_rms_N": 60.0, "force_peak_N": math.nan,
                                           "load_peak_error_m": 1e-5, "load_settling_time_s": math.inf}}


FAILED = {"ok": False, "runs": 1, "stage": "tracking with noise", "error": "FMUError: bad\nparameter, \"quoted\""}


def _lines(tasks) -> list[bytes]:
    return [encode_outcome(_task(s, c), FAILED if s == 1 else _ok(s)) for s, c in tasks]


ALL = [(s, c) for s in range(4) for c in CONFIG.controllers]


def _tables(folder) -> tuple[bytes, bytes]:
    merge(CONFIG, folder / "samples", folder)
    return (folder / "samples.csv").read_bytes(), (folder / "failures.csv").read_bytes()


def _store(folder, *batches) -> None:
    (folder / "samples").mkdir(parents=True)
    for batch in batches:
        writer = RecordWriter(folder / "samples")
        for lines in batch:
            writer.append(lines)
        writer.close()


def test_records_round_trip_and_reject_any_change():
    line = encode(12, "rgpc", True, {"a": "1.5", "text": "two\nlines"})
    assert line.count(b"\n") == 1 and decode(line)[:3] == (12, "rgpc", True)
    for cut in range(len(line)):  # every prefix of a record is torn
        assert decode(line[:cut]) is None
    for i in range(len(line) - 1):  # every changed byte is caught (length, checksum or format)
        changed = bytearray(line)
        changed[i] = changed[i] ^ 0x01
        assert decode(bytes(changed)) is None, i


def test_a_torn_last_record_is_skipped_and_its_task_redone_to_the_same_tables(tmp_path):
    whole = tmp_path / "whole"
    _store(whole, [_lines(ALL[:4]), _lines(ALL[4:])])  # one session, two writes
    expected = _tables(whole)
    assert len(record_files(whole / "samples")) == 1
    assert b"inf" in expected[0] and b"bad\nparameter" in expected[1]  # the cells as samples.csv holds them
    data = record_files(whole / "samples")[0].read_bytes()
    last = data.rindex(b"\n", 0, len(data) - 1) + 1
    for cut in (last, last + 1, (last + len(data)) // 2, len(data) - 1):  # the client killed in its last write
        folder = tmp_path / f"cut{cut}"
        (folder / "samples").mkdir(parents=True)
        (folder / "samples" / "records-0000.log").write_bytes(data[:cut])
        found = scan(folder / "samples")
        assert set(found.done) | set(found.failed) == {f"s{s:06d}_{c}" for s, c in ALL[:-1]}
        assert found.damaged == (cut > last)
        # --resume runs the missing task again, into a new file: the tables equal the uninterrupted ones
        writer = RecordWriter(folder / "samples")
        writer.append(_lines(ALL[-1:]))
        writer.close()
        assert [p.name for p in record_files(folder / "samples")] == ["records-0000.log", "records-0001.log"]
        assert _tables(folder) == expected, cut


def test_a_damaged_record_is_skipped_and_a_task_recorded_twice_is_merged_once(tmp_path):
    folder = tmp_path / "out"
    lines = _lines(ALL)
    lines[2] = lines[2].replace(b'"', b"'", 1)  # damaged in the middle of the file
    retried = [encode_outcome(_task(1, "ctc"), _ok(1)), encode_outcome(_task(3, "gpc"), FAILED)]
    _store(folder, [lines], [retried])
    found = scan(folder / "samples")
    assert found.damaged == 1 and found.done["s000001_ctc"] >> 44 == 1  # from the second file
    # an ok record beats a later failure of the same task (s000003_gpc)
    assert finished_keys(folder / "samples") == {f"s{s:06d}_{c}" for s, c in ALL} - {"s000001_gpc"}
    rows, failures = _tables(folder)
    assert rows.count(b"\n") == 1 + 7 and failures.count(b"\n") - failures.count(b"bad\nparameter") == 1 + 1
    assert b"\n1,ctc," in rows and b"\n1,gpc," in failures
