"""``orthoglide plot``: the figure of one or more result CSVs, overlaid (joint tracking errors,
forces, platform path against the reference), as :meth:`orthoglide.Run.plot` draws it."""

from __future__ import annotations

import argparse

__all__ = ["add_plot_parser"]


def _cmd_plot(args: argparse.Namespace) -> int:
    from ..analysis.run_plots import FIGURE_FORMATS
    from ..api.run import Run

    if not args.out.lower().endswith(FIGURE_FORMATS):
        raise ValueError(f"--out {args.out}: the figure file must end in {', '.join(FIGURE_FORMATS)}")
    runs = [Run.from_csv(path) for path in args.results]
    runs[0].plot(args.out, others=runs[1:])
    print(f"wrote {args.out} ({len(runs)} run{'s' if len(runs) > 1 else ''})")
    return 0


def add_plot_parser(sub) -> None:
    """Register ``plot`` on an argparse ``subparsers`` object."""
    p = sub.add_parser("plot", help="draw result CSVs: joint tracking errors, forces, platform path against "
                       "the reference (several runs overlaid)",
                       description="Draw the joint tracking errors q_ref - q [mm] and the actuator forces [N] "
                       "per axis against time, and the platform path against the reference [mm], of one or more "
                       "result CSVs, overlaid, with a legend from their side-cars.")
    p.add_argument("results", nargs="+", metavar="RUN.csv", help="result CSVs of orthoglide run (or simulate, "
                   "host-run, with the columns of our system)")
    p.add_argument("--out", required=True, metavar="FIG", help="figure file: .png, .svg or .pdf")
    p.set_defaults(func=_cmd_plot)
