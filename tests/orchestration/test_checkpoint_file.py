"""The checkpoint file (orchestration.checkpoint): written and read back unchanged, the same bytes
for the same checkpoint, and every kind of damaged or foreign file refused with its reason; the
save time checked against the grid and the run."""

from __future__ import annotations

import json
import zipfile

import pytest

from orchestration.checkpoint import (FORMAT_VERSION, HEADER, Checkpoint, ComponentState, grid_step, read_checkpoint,
                                      write_checkpoint)
from orchestration.errors import CheckpointError


def _checkpoint(step=40):
    states = tuple(ComponentState(name, "2.0", f"Model{name}", "{token-" + name + "}", f"{name}.fmu", "ab" * 32,
                                  bytes(range(256)) * (i + 1)) for i, name in enumerate(("a", "b")))
    return Checkpoint(step, 0.0, 2.5e-3, "jacobi", ("a.x", "b.y", "b.z"), {"a.x": "m", "b.y": "N", "b.z": None},
                      states, {"kind": "test", "n": [1, 2]})


def test_a_checkpoint_reads_back_equal_and_writes_the_same_bytes(tmp_path):
    checkpoint = _checkpoint()
    first = write_checkpoint(tmp_path / "one.ckpt", checkpoint)
    second = write_checkpoint(tmp_path / "two.ckpt", checkpoint)
    assert first.read_bytes() == second.read_bytes()
    again = read_checkpoint(first)
    assert again == checkpoint and again.time == 40 * 2.5e-3
    assert again.component("b").state == bytes(range(256)) * 2
    assert read_checkpoint(write_checkpoint(tmp_path / "zero.ckpt", _checkpoint(step=0))).time == 0.0


def _rewrite(source, target, change):
    """Copy the archive ``source`` to ``target`` with ``change(name, data) -> data or None (drop)``."""
    with zipfile.ZipFile(source) as old, zipfile.ZipFile(target, "w") as new:
        for item in old.infolist():
            data = change(item.filename, old.read(item.filename))
            if data is not None:
                new.writestr(item, data)
    return target


def _header(change):
    def edit(name, data):
        if name != HEADER:
            return data
        header = json.loads(data)
        change(header)
        return json.dumps(header)
    return edit


@pytest.mark.parametrize("damage, message", [
    (lambda p: p.write_bytes(p.read_bytes()[: len(p.read_bytes()) // 2]), "not a readable checkpoint"),
    (lambda p: p.write_bytes(b""), "not a readable checkpoint"),
    (lambda p: p.write_text("{}"), "not a readable checkpoint"),
    (lambda p: _rewrite(p, p.with_name("x"), lambda n, d: None if n == HEADER else d).replace(p), "no checkpoint.json"),
    (lambda p: _rewrite(p, p.with_name("x"), lambda n, d: None if n == "states/b.bin" else d).replace(p),
     "member 'states/b.bin' is missing"),
    (lambda p: _rewrite(p, p.with_name("x"), lambda n, d: d[:-1] if n == "states/a.bin" else d).replace(p),
     "has 255 bytes, the header says 256"),
    (lambda p: _rewrite(p, p.with_name("x"), lambda n, d: bytes([d[0] ^ 1]) + d[1:] if n == "states/b.bin" else d)
     .replace(p), "does not match its SHA-256"),
    (lambda p: _rewrite(p, p.with_name("x"), _header(lambda h: h.update(format_version=FORMAT_VERSION + 1)))
     .replace(p), f"format version {FORMAT_VERSION + 1}; this version reads {FORMAT_VERSION}"),
    (lambda p: _rewrite(p, p.with_name("x"), _header(lambda h: h.update(format="something else"))).replace(p),
     "is not an 'orthoglide-fmi checkpoint' header"),
    (lambda p: _rewrite(p, p.with_name("x"), _header(lambda h: h.pop("step_index"))).replace(p),
     "'step_index' is missing"),
    (lambda p: _rewrite(p, p.with_name("x"), lambda n, d: b"\xff{" if n == HEADER else d).replace(p),
     "checkpoint.json is not valid JSON"),
])
def test_a_damaged_file_is_refused_with_its_reason(tmp_path, damage, message):
    path = write_checkpoint(tmp_path / "run.ckpt", _checkpoint())
    damage(path)
    with pytest.raises(CheckpointError, match="checkpoint .*run.ckpt") as err:
        read_checkpoint(path)
    assert message in str(err.value)


def test_a_flipped_byte_inside_the_archive_is_refused(tmp_path):
    path = write_checkpoint(tmp_path / "run.ckpt", _checkpoint())
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as archive:  # a byte of the first state's compressed data
        info = archive.getinfo("states/a.bin")
    data[info.header_offset + 30 + len(info.filename) + 2] ^= 0x40
    path.write_bytes(bytes(data))
    with pytest.raises(CheckpointError, match="run.ckpt"):
        read_checkpoint(path)


@pytest.mark.parametrize("time, reason", [(0.1001, "not on the sample grid"), (-0.0025, "outside the run"),
                                          (1.0025, "outside the run"), (float("nan"), "not a finite time")])
def test_a_save_time_off_the_grid_or_outside_the_run_is_refused(time, reason):
    with pytest.raises(CheckpointError) as err:
        grid_step("--save-state-at", time, 0.0, 2.5e-3, 0, 400)
    text = str(err.value)
    assert text.startswith(f"--save-state-at = {time!r} s") and reason in text
    assert "in [0.0, 1.0] s (n = 0 .. 400)" in text


def test_a_time_on_the_grid_gives_its_step_index():
    assert [grid_step("T", t, 0.0, 2.5e-3, 0, 400) for t in (0.0, 0.1, 0.3, 1.0)] == [0, 40, 120, 400]
    assert grid_step("T", 0.5, 0.0, 2.5e-3, 200, 400) == 200
