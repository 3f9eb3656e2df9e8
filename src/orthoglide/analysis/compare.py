"""Compare two result CSVs column by column: largest deviation and FMPy's tube check."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
import pandas as pd
from fmpy.util import validate_signal
from ..errors import CompareError

__all__ = ["ColumnComparison", "compare_files", "CompareError", "load_result"]


@dataclass(frozen=True)
class ColumnComparison:
    """Result for one column: largest ``|a - b|``, the tolerance at that sample, tube outliers."""

    column: str
    max_abs_deviation: float
    at_time: float
    allowed: float
    within_pointwise: bool
    tube_outliers: int

    @property
    def ok(self) -> bool:
        return self.within_pointwise and self.tube_outliers == 0


def load_result(path: str | Path) -> pd.DataFrame:
    path = Path(path)
    if not path.is_file():
        raise CompareError(f"{path}: no such file")
    try:
        df = pd.read_csv(path)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as err:
        raise CompareError(f"{path}: not a readable CSV ({err})") from None
    if len(df.columns) == 0 or df.columns[0] != "time":
        raise CompareError(f"{path}: the first column must be 'time', found {list(df.columns[:1])}")
    bad = [c for c in df.columns if not pd.api.types.is_numeric_dtype(df[c])]
    if bad:
        raise CompareError(f"{path}: non-numeric column(s) {bad}")
    if len(df) < 2:
        raise CompareError(f"{path}: needs at least two rows, found {len(df)}")
    return df


def compare_files(result: str | Path, reference: str | Path, columns: Sequence[str] | None = None,
                  rtol: float = 1e-6, atol: float = 1e-9, tube_dx: int = 1, tube_dy: float | None = None
                  ) -> list[ColumnComparison]:
    """Compare ``result`` against ``reference`` on their common sample grid.

    A column passes when ``|a - b| <= atol + rtol·|b|`` at every sample AND FMPy's
    ``validate_signal`` tube finds no outlier; the tube is ``tube_dx`` samples wide and
    ``dy = max(tube_dy, atol / range)`` times the reference's range high (``tube_dy`` defaults to
    ``rtol``), so that it is never narrower than ``atol``.
    """
    for name, value in (("rtol", rtol), ("atol", atol)):
        if not (np.isfinite(value) and value >= 0):
            raise CompareError(f"{name} = {value!r} must be a finite number >= 0")
    a, b = load_result(result), load_result(reference)
    wanted = list(columns) if columns else [c for c in b.columns if c != "time"]
    for label, df, path in (("result", a, result), ("reference", b, reference)):
        missing = [c for c in wanted if c not in df.columns]
        if missing:
            raise CompareError(f"{label} {path} lacks column(s) {missing}")
    if len(a) != len(b) or not np.allclose(a["time"], b["time"], rtol=0, atol=1e-9):
        raise CompareError(f"the files have different time grids ({len(a)} vs {len(b)} rows, "
                           f"{a['time'].iloc[-1]} vs {b['time'].iloc[-1]} s)")
    t = a["time"].to_numpy()
    dy = rtol if tube_dy is None else tube_dy
    out = []
    for col in wanted:
        x, y = a[col].to_numpy(float), b[col].to_numpy(float)
        dev = np.abs(x - y)
        allowed = atol + rtol * np.abs(y)
        i = int(np.argmax(dev - allowed))
        spread = float(np.ptp(y))
        dy_col = max(dy, atol / spread) if spread > 0 else dy
        _, _, _, outliers = validate_signal(t, x, t.copy(), y, num=len(t), dx=max(1, tube_dx), dy=dy_col)
        out.append(ColumnComparison(col, float(dev.max()), float(t[i]), float(allowed[i]),
                                    bool(np.all(dev <= allowed)), int(np.count_nonzero(outliers))))
    return out
