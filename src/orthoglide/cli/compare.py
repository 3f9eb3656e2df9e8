"""``orthoglide compare``: a result CSV against a reference CSV, column by column (exit 0: within
tolerance, 1: not); the comparison itself is :func:`orthoglide.analysis.compare.compare_files`."""

from __future__ import annotations

import argparse

from .argtypes import integer, number

__all__ = ["add_compare_parser"]


def _cmd_compare(args: argparse.Namespace) -> int:
    from ..analysis.compare import compare_files

    rows = compare_files(args.result, args.reference, columns=args.columns, rtol=args.rtol, atol=args.atol,
                         tube_dx=args.tube_dx, tube_dy=args.tube_dy)
    width = max(len(r.column) for r in rows)
    print(f"{'column':<{width}}  {'max |dev|':>11}  {'at t [s]':>9}  {'allowed':>11}  tube  ok")
    for r in rows:
        print(f"{r.column:<{width}}  {r.max_abs_deviation:11.4g}  {r.at_time:9.4f}  {r.allowed:11.4g}  "
              f"{r.tube_outliers:4d}  {'yes' if r.ok else 'NO'}")
    failed = [r.column for r in rows if not r.ok]
    print(f"{len(rows) - len(failed)}/{len(rows)} columns within tolerance (rtol={args.rtol}, atol={args.atol})")
    return 1 if failed else 0


def add_compare_parser(sub) -> None:
    """Register ``compare`` on an argparse ``subparsers`` object."""
    p = sub.add_parser("compare", help="compare a result CSV with a reference CSV (exit 0: within "
                       "tolerance, 1: not)")
    p.add_argument("result")
    p.add_argument("reference")
    p.add_argument("--columns", nargs="+", help="columns to compare (default: all of the reference)")
    p.add_argument("--rtol", type=number("--rtol", "", 0.0), default=1e-6, help="relative tolerance (1e-6)")
    p.add_argument("--atol", type=number("--atol", "", 0.0), default=1e-9,
                   help="absolute tolerance in each column's unit (1e-9)")
    p.add_argument("--tube-dx", type=integer("--tube-dx", 0), default=1, help="FMPy tube width in samples (1)")
    p.add_argument("--tube-dy", type=number("--tube-dy", "", 0.0), default=None,
                   help="FMPy tube height as a fraction of the reference's range (default: rtol)")
    p.set_defaults(func=_cmd_compare)
