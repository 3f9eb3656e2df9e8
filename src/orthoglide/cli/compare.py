"""``orthoglide compare``: a result CSV against a reference CSV, column by column (exit 0: within
tolerance, 1: not); the comparison itself is :func:`orthoglide.analysis.compare.compare_files`."""

from __future__ import annotations

import argparse

from .argtypes import integer, number

__all__ = ["add_compare_parser"]


def _cmd_compare(args: argparse.Namespace) -> int:
    from ..api.tools import compare

    if args.plot is not None:
        from ..analysis.run_plots import FIGURE_FORMATS

        if not args.plot.lower().endswith(FIGURE_FORMATS):
            raise ValueError(f"--plot {args.plot}: the figure file must end in {', '.join(FIGURE_FORMATS)}")
    table = compare(args.result, args.reference, columns=args.columns, rtol=args.rtol, atol=args.atol,
                    tube_dx=args.tube_dx, tube_dy=args.tube_dy, plot=args.plot)
    width = max(len(c) for c in table["column"])
    print(f"{'column':<{width}}  {'max |dev|':>11}  {'at t [s]':>9}  {'allowed':>11}  tube  ok")
    for r in table.itertuples():
        print(f"{r.column:<{width}}  {r.max_abs_deviation:11.4g}  {r.at_time_s:9.4f}  {r.allowed:11.4g}  "
              f"{r.tube_outliers:4d}  {'yes' if r.ok else 'NO'}")
    failed = int((~table["ok"]).sum())
    print(f"{len(table) - failed}/{len(table)} columns within tolerance (rtol={args.rtol}, atol={args.atol})")
    if args.plot is not None:
        print(f"wrote {args.plot}")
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
    p.add_argument("--plot", metavar="FIG", default=None, help="also draw both runs and their difference "
                   "(.png, .svg or .pdf), the samples beyond the tolerance marked; the failing columns, or "
                   "the actuator positions and forces if all pass (--columns: those)")
    p.set_defaults(func=_cmd_compare)
