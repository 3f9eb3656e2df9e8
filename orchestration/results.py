"""Recording and writing results (:class:`SimulationResult`, a master's run): CSV with ``time`` [s] first and ``<component>.<variable>``
columns (readable by ``fmpy.util.read_csv`` and pandas), a JSON side-car with units and
provenance. Files are written atomically (temporary file, then rename)."""

from __future__ import annotations

import io
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping, Optional, Sequence

import numpy as np

__all__ = ["Recorder", "SimulationResult", "write_result", "atomic_write_text", "ensure_writable_folder"]


class Recorder:
    """Preallocated table of ``rows`` samples of ``columns`` (time first).

    Parameters
    ----------
    columns : sequence of str
        Column names after ``time``.
    rows : int
        Number of rows to preallocate.
    """

    def __init__(self, columns: Sequence[str], rows: int):
        self.columns = ["time", *columns]
        self._data = np.full((rows, len(self.columns)), np.nan)
        self.rows = 0

    def record(self, time: float, values: Sequence[float]) -> None:
        """Append one row: ``time`` then ``values``.

        Parameters
        ----------
        time : float
            Communication point [s].
        values : sequence of float
            One value per column after ``time``, each in its column's unit [per column].
        """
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

    Parameters
    ----------
    folder : str or pathlib.Path
        The output folder.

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
    """Write ``text`` to ``path`` through a temporary file in the same folder and a rename.

    Parameters
    ----------
    path : pathlib.Path
        File to write.
    text : str
        Its content.
    """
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
    """Write the CSV (17 significant digits: lossless and byte-reproducible) and ``<path>.json``.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV file.
    columns : sequence of str
        Column names.
    data : numpy.ndarray
        Rows, each value in its column's unit [per column].
    sidecar : mapping or None
        Content of ``<path>.json`` (none written if None).
    """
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


@dataclass
class SimulationResult:
    """Recorded rows (``time`` first), the unit of each column and, for a failed run, the error.

    Parameters
    ----------
    columns : list of str
        Column names, ``time`` first, then ``<component>.<variable>``.
    data : numpy.ndarray
        Recorded rows, one per communication point, each value in its column's unit [per column] (``units``).
    units : dict
        Column -> unit name (None for unitless).
    order : list of str
        Component step order.
    exchange : str
        ``"ordered"`` or ``"jacobi"``.
    step_size : float
        Communication step [s].
    error : BaseException or None
        The failure of a failed run.
    warnings : list of str
        Warnings of the run.
    loop : str or None
        ``"c"`` or ``"python"``: which loop ran the steps (None: none ran).
    """

    columns: list[str]
    data: np.ndarray
    units: dict[str, Optional[str]]
    order: list[str]
    exchange: str
    step_size: float
    error: Optional[BaseException] = None
    warnings: list[str] = field(default_factory=list)
    loop: Optional[str] = None  # "c" or "python": which loop ran the steps (None: none ran)

    @property
    def ok(self) -> bool:
        """Whether the run ended without an error."""
        return self.error is None

    def column(self, name: str) -> np.ndarray:
        """The recorded values of column ``name``, in its unit (:attr:`units`).

        Parameters
        ----------
        name : str
            Column name.
        """
        return self.data[:, self.columns.index(name)]

    def write(self, path, sidecar: dict | None = None):
        """Write the CSV and its JSON side-car (units, exchange, step, error, plus ``sidecar``).

        Parameters
        ----------
        path : str or pathlib.Path
            The CSV file; the side-car is ``<path>.json``.
        sidecar : dict or None
            More keys of the side-car.
        """
        meta = {"units": self.units, "exchange": self.exchange, "step_size_s": self.step_size, "loop": self.loop,
                "order": self.order, "rows": int(len(self.data)), "warnings": self.warnings,
                "error": None if self.error is None else str(self.error)}
        meta.update(sidecar or {})
        return write_result(path, self.columns, self.data, meta)
