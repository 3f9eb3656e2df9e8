"""Cross-check of the two FMU flavours: the paper campaign's metric tables computed from the
pythonfmu runs and from the native runs, side by side, with their largest difference.

The two flavours run the same equations in the same floating-point order (native/), so every
metric should agree to rounding; the section of REPORT.md shows how far they do.
"""

from __future__ import annotations

import math
from typing import Mapping

import pandas as pd

__all__ = ["TABLE_KEYS", "compare_tables", "largest_differences", "cross_check_markdown"]

#: table name -> the columns that identify a row (the other numeric columns are compared)
TABLE_KEYS = {
    "metrics": ("trajectory", "controller", "max_acceleration_mps2"),
    "disturbance": ("controller",),
    "tradeoff": ("setting",),
}


def _numeric_columns(df: pd.DataFrame, keys) -> list[str]:
    return [c for c in df.columns if c not in keys and pd.api.types.is_float_dtype(df[c])]


def compare_tables(first: pd.DataFrame, second: pd.DataFrame, keys, names: tuple[str, str]) -> pd.DataFrame:
    """Rows of both tables matched on ``keys``; each compared column as ``<col> (<name>)`` twice."""
    columns = _numeric_columns(first, keys)
    merged = first[list(keys) + columns].merge(second[list(keys) + columns], on=list(keys), how="outer",
                                               suffixes=(f" ({names[0]})", f" ({names[1]})"))
    ordered = list(keys) + [f"{c} ({n})" for c in columns for n in names]
    return merged[ordered]


def largest_differences(tables: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]],
                        names: tuple[str, str]) -> pd.DataFrame:
    """Per table and compared column: the largest |first - second| and |first - second| / |first|,
    and the row where the absolute one occurs. NaN in both (an infeasible setting) is no difference;
    NaN in one only is an infinite one."""
    rows = []
    for table, (first, second) in tables.items():
        keys = TABLE_KEYS[table]
        side = compare_tables(first, second, keys, names)
        for column in _numeric_columns(first, keys):
            a, b = side[f"{column} ({names[0]})"], side[f"{column} ({names[1]})"]
            both_nan = a.isna() & b.isna()
            diff = (a - b).abs().where(~both_nan, 0.0).fillna(math.inf)
            scale = a.abs().where(a.abs() > 0, 1.0)
            relative = (diff / scale).where(~both_nan, 0.0).fillna(math.inf)
            where = int(diff.values.argmax()) if len(diff) else 0
            row = side.iloc[where] if len(side) else None
            rows.append({"table": table, "column": column,
                         "largest_abs_difference": float(diff.max()) if len(diff) else 0.0,
                         "largest_rel_difference": float(relative.max()) if len(relative) else 0.0,
                         "at": ", ".join(f"{k} = {row[k]}" for k in keys) if row is not None and diff.max() > 0
                         else "-"})
    return pd.DataFrame(rows, columns=["table", "column", "largest_abs_difference", "largest_rel_difference", "at"])


def cross_check_markdown(tables: Mapping[str, tuple[pd.DataFrame, pd.DataFrame]], names: tuple[str, str],
                         markdown_table) -> str:
    """The REPORT.md section: the largest differences, then the tracking and load tables side by side."""
    largest = largest_differences(tables, names)
    worst = largest["largest_rel_difference"].max() if len(largest) else 0.0
    lines = [f"## Cross-check: {names[0]} and {names[1]} FMUs", "",
             f"The whole campaign was run a second time with the {names[1]} FMUs (same scenarios, designs, "
             f"seeds; its runs are in `runs_{names[1]}/`); every metric below is computed from each flavour's runs. "
             f"Largest relative difference over all metrics: {worst:.3g}.", "",
             markdown_table(largest, {"largest_abs_difference": ".3g", "largest_rel_difference": ".3g"}), ""]
    for table, title in (("metrics", "Tracking"), ("disturbance", "Disturbance rejection")):
        if table in tables:
            first, second = tables[table]
            side = compare_tables(first, second, TABLE_KEYS[table], names)
            keep = list(TABLE_KEYS[table]) + [c for c in side.columns if c.startswith(
                ("rmse_m", "force_noise_rms_N", "peak_error_m", "settling_time_s"))]
            formats = {c: (".6g" if c not in TABLE_KEYS[table] else "g") for c in keep}
            lines += [f"{title}, both flavours:", "", markdown_table(side[keep], formats), ""]
    return "\n".join(lines)
