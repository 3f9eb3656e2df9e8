"""The append-only record files of a Monte Carlo campaign: one file per client session
(``samples/records-NNNN.log``), one line per finished task, framed so that a torn or damaged record
is recognised and ignored (its task then counts as not done and ``--resume`` runs it again).

A record is one line::

    LENGTH CRC32 SAMPLE CONTROLLER STATUS JSON\\n

``LENGTH`` (decimal) and ``CRC32`` (8 hex digits, zlib's) cover everything after the CRC's space and
before the newline; ``STATUS`` is ``ok`` or ``failed``; ``JSON`` (no raw newline) holds the task's
row or failure. Only the client writes these files, a batch of records at a time, each batch in one
``write`` followed by ``fsync``: a process killed mid-write leaves at most a torn last line (no
newline, or a length or checksum that does not match), which :func:`scan` skips. A session never
appends to an older file, so a torn line stays the last line of its file."""

from __future__ import annotations

import json
import os
import re
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterator

__all__ = ["RECORD_FILES", "task_key", "encode", "decode", "RecordWriter", "Scan", "scan", "record_files", "read_payload"]

RECORD_FILES = "records-*.log"
_NAME = re.compile(r"^records-(\d{4,})\.log$")


def task_key(index: int, controller: str) -> str:
    """The name of one (sample, controller) task, e.g. ``s000042_gpc``."""
    return f"s{index:06d}_{controller}"


def encode(sample: int, controller: str, ok: bool, payload: dict) -> bytes:
    """One framed record line (see the module's docstring)."""
    body = (f"{sample} {controller} {'ok' if ok else 'failed'} ".encode()
            + json.dumps(payload, separators=(",", ":"), sort_keys=True).encode())
    return b"%d %08x %s\n" % (len(body), zlib.crc32(body), body)


def decode(line: bytes) -> tuple[int, str, bool, bytes] | None:
    """(sample, controller, ok, JSON bytes) of a whole, intact record line, else None."""
    if not line.endswith(b"\n"):
        return None
    parts = line[:-1].split(b" ", 2)
    if len(parts) != 3 or not parts[0].isdigit() or len(parts[1]) != 8:
        return None
    length, crc, body = parts
    try:
        if int(length) != len(body) or int(crc, 16) != zlib.crc32(body):
            return None
        sample, controller, status, payload = body.split(b" ", 3)
        return int(sample), controller.decode(), status == b"ok", payload
    except ValueError:
        return None


def record_files(samples_dir: Path) -> list[Path]:
    """The record files of ``samples_dir`` in the order they were written."""
    if not samples_dir.is_dir():
        return []
    found = [(int(m.group(1)), p) for p in samples_dir.iterdir() if (m := _NAME.match(p.name))]
    return [p for _, p in sorted(found)]


def _fsync_folder(folder: Path) -> None:
    """Make a new file's name durable (its folder's entry), where the platform allows it."""
    try:
        fd = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


class RecordWriter:
    """Appends records to a new file ``records-NNNN.log`` of ``samples_dir`` (created on the first
    :meth:`append`, numbered after the existing ones)."""

    def __init__(self, samples_dir: Path):
        self.samples_dir, self.path, self._fd = samples_dir, None, None

    def append(self, lines: list[bytes]) -> None:
        """Write ``lines`` (from :func:`encode`) in one write, then fsync: on return they are on disk."""
        if not lines:
            return
        if self._fd is None:
            files = record_files(self.samples_dir)
            number = int(_NAME.match(files[-1].name).group(1)) + 1 if files else 0
            self.path = self.samples_dir / f"records-{number:04d}.log"
            self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_APPEND, 0o644)
            _fsync_folder(self.samples_dir)
        data = memoryview(b"".join(lines))
        while data:
            written = os.write(self._fd, data)
            data = data[written:]
        os.fsync(self._fd)

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


@dataclass
class Scan:
    """What the record files hold: per task key, where its record is (``(file number, offset)``),
    the first intact ``ok`` record if any, else the last intact ``failed`` one; and how many lines
    were torn or damaged (skipped)."""

    files: list[Path]
    done: dict[str, int] = field(default_factory=dict)
    failed: dict[str, int] = field(default_factory=dict)
    damaged: int = 0

    def position(self, key: str) -> tuple[bool, int] | None:
        """(ok, packed position) of ``key``'s record, None if the task has none."""
        if key in self.done:
            return True, self.done[key]
        if key in self.failed:
            return False, self.failed[key]
        return None


_OFFSET_BITS = 44  # a position packs (file number, byte offset < 16 TiB) into one int: small in memory


def _lines(path: Path) -> Iterator[tuple[int, bytes]]:
    offset = 0
    with open(path, "rb") as handle:
        for line in handle:
            yield offset, line
            offset += len(line)


def scan(samples_dir: Path) -> Scan:
    """Read every record file of ``samples_dir`` once, keeping positions, not contents."""
    result = Scan(record_files(samples_dir))
    for number, path in enumerate(result.files):
        for offset, line in _lines(path):
            decoded = decode(line)
            if decoded is None:
                result.damaged += 1
                continue
            sample, controller, ok, _ = decoded
            key, position = task_key(sample, controller), number << _OFFSET_BITS | offset
            if ok:
                result.done.setdefault(key, position)
                result.failed.pop(key, None)
            elif key not in result.done:
                result.failed[key] = position
    return result


class _Reader:
    """Reads records by position, keeping each record file open once."""

    def __init__(self, files: list[Path]):
        self.files, self.handles = files, {}

    def payload(self, position: int) -> dict:
        number, offset = position >> _OFFSET_BITS, position & ((1 << _OFFSET_BITS) - 1)
        handle = self.handles.get(number)
        if handle is None:
            handle = self.handles[number] = open(self.files[number], "rb")
        handle.seek(offset)
        return json.loads(decode(handle.readline())[3])

    def close(self) -> None:
        for handle in self.handles.values():
            handle.close()


def read_payload(files: list[Path]) -> _Reader:
    """A reader of the records of ``files`` by the positions of :func:`scan` (close it after use)."""
    return _Reader(files)
