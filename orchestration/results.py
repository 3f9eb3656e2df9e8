"""Recording and writing results: CSV with ``time`` [s] first and ``<component>.<variable>``
columns (readable by ``fmpy.util.read_csv`` and pandas), a JSON side-car with units and
provenance. Files are written atomically (temporary file, then rename)."""

from __future__ import annotations

import io
import json
import os
import tempfile
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

__all__ = ["Recorder", "write_result", "atomic_write_text", "ensure_writable_folder"]


class Recorder:
    """Preallocated table of ``rows`` samples of ``columns`` (time first)."""

    def __init__(self, columns: Sequence[str], rows: int):
        self.columns = ["time", *columns]
        self._data = np.full((rows, len(self.columns)), np.nan)
        self.rows = 0

    def record(self, time: float, values: Sequence[float]) -> None:
        row = self._data[self.rows]
        row[0] = time
        row[1:] = values
        self.rows += 1

    def buffer(self) -> np.ndarray:
        """The whole preallocated table (C-contiguous float64), for a loop that writes rows itself
        and then sets :attr:`rows`."""
        return self._data

    @property
    def data(self) -> np.ndarray:
        """The rows recorded so far."""
        return self._data[: self.rows]


def ensure_writable_folder(folder: str | Path) -> Path:
    """Create ``folder`` if needed and check that files can be written in it (before a long run).

    Raises
    ------
    OSError
        With a message naming the folder and the reason.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".write-test.", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as err:
        reason = "a file is in the way" if isinstance(err, (FileExistsError, NotADirectoryError)) else err.strerror
        raise OSError(f"output folder {folder} is not writable: {reason}") from None
    return folder


def atomic_write_text(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", newline="\n") as handle:
            handle.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_result(path: str | Path, columns: Sequence[str], data: np.ndarray,
                 sidecar: Mapping | None = None) -> Path:
    """Write the CSV (17 significant digits: lossless and byte-reproducible) and ``<path>.json``."""
    path = Path(path)
    buffer = io.StringIO()
    buffer.write(",".join(f'"{c}"' for c in columns) + "\n")
    if len(data):
        np.savetxt(buffer, data, delimiter=",", fmt="%.17g")
    atomic_write_text(path, buffer.getvalue())
    if sidecar is not None:
        atomic_write_text(path.with_suffix(path.suffix + ".json"), json.dumps(sidecar, indent=2, sort_keys=True,
                                                                               default=str) + "\n")
    return path
