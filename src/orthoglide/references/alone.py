"""Each FMU alone in FMPy: its reference results, and their check against a build.

An FMU is simulated with ``fmpy.simulate_fmu`` over its DefaultExperiment (start, stop, step size),
without start values, either with no input (every input at its start value) or with the input file
``<model>_in.csv``; the outputs of :class:`~orthoglide.references.experiments.ModelReference` are
recorded at every communication point. FMPy treats the three flavours alike (FMI 2.0 or 3.0 chosen by
the modelDescription; FMI 3.0's independent variable ``time`` is FMPy's own first column), so one
reference serves the pythonfmu, the native FMI 2.0 and the native FMI 3.0 build of a model.

The CSVs have quoted column names (the modelDescription's), ``time`` first and 17 significant
digits, which read back to the same doubles: a comparison with zero tolerance is a bit-for-bit one.
"""

from __future__ import annotations

import math
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv

from native_fmus.ls_ref import LS_REF_FOLDER
from orchestration.results import write_result

from ..analysis.compare import CompareError, compare_files
from .experiments import DRIVEN_OUT, IN, OUT, ModelReference
from ..errors import ReferenceRunError

__all__ = ["ReferenceRunError", "Difference", "simulate_alone", "driven_inputs", "write_csv", "write_model_references",
           "compare_csv", "check_model", "embedded_references"]


@dataclass(frozen=True)
class Difference:
    """One column of a result that differs from its reference: the largest ``size`` of the
    difference [the column's unit] and the ``time`` [s] where it is; ``note`` for a run that cannot
    be compared at all (another time grid, a missing column)."""

    what: str
    column: str
    time: float
    size: float
    note: str = ""

    def __str__(self) -> str:
        if self.note:
            return f"{self.what}: {self.note}"
        return f"{self.what}: column {self.column!r} differs by {self.size:.6g} at t = {self.time:.6g} s"


def write_csv(path: Path, columns: tuple[str, ...] | list[str], data: np.ndarray) -> Path:
    """Write ``data`` (rows × columns, ``time`` first) as a reference CSV (quoted names, %.17g)."""
    return write_result(path, list(columns), np.asarray(data, dtype=float))


def _as_rows(result: np.ndarray, columns) -> np.ndarray:
    return np.column_stack([np.asarray(result[c], dtype=float) for c in columns])


def _grid(fmu: Path) -> np.ndarray:
    """The DefaultExperiment's communication points [s], computed as FMPy does (start + k·step)."""
    experiment = read_model_description(str(fmu)).defaultExperiment
    start, stop, step = (float(getattr(experiment, a)) for a in ("startTime", "stopTime", "stepSize"))
    return start + np.arange(round((stop - start) / step) + 1) * step


def driven_inputs(fmu: Path, entry: ModelReference) -> tuple[list[str], np.ndarray]:
    """Columns and rows of ``<model>_in.csv`` for ``fmu`` (inputs from their start values)."""
    md = read_model_description(str(fmu))
    start = {v.name: float(v.start) for v in md.modelVariables if v.causality == "input"}
    t = _grid(fmu)
    inputs = entry.driven(t, start)
    names = [v.name for v in md.modelVariables if v.causality == "input"]  # the modelDescription's order
    return ["time", *names], np.column_stack([t, *(inputs[n] for n in names)])


def simulate_alone(fmu: Path, entry: ModelReference, input_csv: Path | None = None) -> np.ndarray:
    """Rows × (``time``, ``entry.columns``) of ``fmu`` run alone over its DefaultExperiment."""
    signals = read_csv(str(input_csv)) if input_csv is not None else None
    result = simulate_fmu(str(fmu), input=signals, output=list(entry.columns))
    return _as_rows(result, ("time", *entry.columns))


def _checked(fmu: Path, rows: np.ndarray) -> np.ndarray:
    stop = float(read_model_description(str(fmu)).defaultExperiment.stopTime)
    if not math.isclose(rows[-1, 0], stop, rel_tol=0, abs_tol=1e-9) or not np.all(np.isfinite(rows)):
        raise ReferenceRunError(f"{fmu}: the run alone ended at t = {rows[-1, 0]:g} s of the DefaultExperiment's "
                             f"{stop:g} s (or gave a non-finite output): no reference can be made from it")
    return rows


def write_model_references(fmu: Path, entry: ModelReference, folder: Path) -> list[Path]:
    """Write the references of ``entry`` made with ``fmu`` into ``folder``; the files written."""
    folder.mkdir(parents=True, exist_ok=True)
    name, columns = entry.model_identifier, ("time", *entry.columns)
    written = [write_csv(folder / f"{name}{OUT}", columns, _checked(fmu, simulate_alone(fmu, entry)))]
    if entry.driven is not None:
        input_columns, inputs = driven_inputs(fmu, entry)
        written.append(write_csv(folder / f"{name}{IN}", input_columns, inputs))
        rows = _checked(fmu, simulate_alone(fmu, entry, folder / f"{name}{IN}"))
        written.append(write_csv(folder / f"{name}{DRIVEN_OUT}", columns, rows))
    return written


def compare_csv(what: str, result: Path, reference: Path, rtol: float = 0.0, atol: float = 0.0) -> list[Difference]:
    """The columns of ``result`` that differ from ``reference`` beyond ``atol + rtol·|reference|``
    (``orthoglide compare``'s test, time included), as :class:`Difference` s naming ``what``."""
    try:
        columns = [str(n) for n in read_csv(str(reference)).dtype.names]
        rows = compare_files(result, reference, columns=columns, rtol=rtol, atol=atol)
    except CompareError as err:
        return [Difference(what, "", math.nan, math.nan, note=str(err))]
    return [Difference(what, r.column, r.at_time, r.max_abs_deviation) for r in rows if not r.ok]


def check_model(fmu: Path, entry: ModelReference, references: Path, rtol: float = 0.0,
                atol: float = 0.0) -> list[Difference]:
    """Run ``fmu`` alone in each experiment of ``entry`` and compare with the CSVs of the folder
    ``references`` (``references/<model>/`` or an FMU's own ``extra/`` folder); the differences."""
    name = entry.model_identifier
    runs = [(f"{name}{OUT}", None)]
    if entry.driven is not None:
        runs.append((f"{name}{DRIVEN_OUT}", references / f"{name}{IN}"))
    differences = []
    with tempfile.TemporaryDirectory(prefix="orthoglide_ref_") as tmp:
        for file, input_csv in runs:
            what = f"{name} ({fmu}) against {references / file}"
            if not (references / file).is_file() or (input_csv is not None and not input_csv.is_file()):
                differences.append(Difference(what, "", math.nan, math.nan, note="the reference file is missing"))
                continue
            out = write_csv(Path(tmp) / file, ("time", *entry.columns), simulate_alone(fmu, entry, input_csv))
            differences += compare_csv(what, out, references / file, rtol, atol)
    return differences


def embedded_references(fmu: Path, folder: Path) -> Path:
    """Extract the FMI-LS-REF folder of ``fmu`` into ``folder``; the folder holding its files."""
    with zipfile.ZipFile(fmu) as archive:
        for name in archive.namelist():
            if name.startswith(LS_REF_FOLDER + "/"):
                archive.extract(name, folder)
    return Path(folder) / LS_REF_FOLDER
