"""The ``orthoglide`` command line.

Sub-commands: ``build`` (the FMUs), ``design`` (the RST designs), ``run`` (one closed-loop
scenario), ``simulate`` (a system description), ``plot`` (result CSVs), ``compare`` (two result CSVs), ``campaign`` (the
paper's experiments, Monte Carlo), ``export-ssp`` and ``host-run`` (third-party hosts), ``export-fmu``
(the closed loop as one FMU), ``references`` (check or update the reference results).
Usage errors exit with code 2 and a one-line message naming the bad value; a failed simulation
exits with 1 after writing what it recorded.

This module assembles the parser from one module per command group (:mod:`.build`,
:mod:`.design`, :mod:`.simulate`, :mod:`.plot`, :mod:`.compare`, :mod:`.campaign`, :mod:`.hosts`, :mod:`.references`) and maps
errors to exit codes.
"""

from __future__ import annotations

import argparse
import sys
import textwrap

from .build import add_build_parser
from .campaign import add_campaign_parser
from .compare import add_compare_parser
from .design import add_design_parser
from .export_fmu import add_export_fmu_parser
from .hosts import add_export_ssp_parser, add_host_run_parser
from .plot import add_plot_parser
from .references import add_references_parser
from .simulate import add_run_parser

__all__ = ["main", "build_parser", "DESCRIPTION"]

#: What ``orthoglide --help`` says the tool is.
DESCRIPTION = (
    "Simulate the Orthoglide, a parallel robot with three orthogonal linear actuators, under "
    "computed-torque (CTC), predictive (GPC) and robust predictive (RGPC) control, as FMI co-simulation "
    "units (FMUs): build the FMUs, run a scenario and read how well it tracks, plot and compare results, "
    "run the paper's experiments or a Monte Carlo campaign, and export the closed loop to other tools.")
EPILOG = """first steps:
  orthoglide build --out fmus                        build the FMUs (make fmus does it too)
  orthoglide run --controller rgpc --out run.csv     one run: its CSV and its metrics
  orthoglide plot run.csv --out run.png              its figure
Every command has --help. In Python: import orthoglide; orthoglide.run(controller="rgpc").metrics()"""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="orthoglide", description=textwrap.fill(DESCRIPTION, 88), epilog=EPILOG,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    parser.commands = sub  # _parse sets the run defaults from a scenario file

    add_build_parser(sub)
    add_design_parser(sub)
    add_run_parser(sub)
    add_plot_parser(sub)
    add_compare_parser(sub)
    add_campaign_parser(sub)
    add_export_ssp_parser(sub)
    add_host_run_parser(sub)
    add_export_fmu_parser(sub)
    add_references_parser(sub)

    return parser


def _parse(parser: argparse.ArgumentParser, argv: list[str] | None) -> argparse.Namespace:
    """Parse, with the values of ``--scenario FILE`` (run, export-ssp) or ``--config FILE`` (campaign
    montecarlo) as defaults that options override."""
    args = parser.parse_args(argv)
    if getattr(args, "scenario", None):
        from .scenario_file import load_scenario_file

        parser.commands.choices[args.command].set_defaults(**load_scenario_file(args.scenario))
        args = parser.parse_args(argv)
    elif getattr(args, "config", None):
        from .cluster_file import load_cluster_file

        parser.commands.choices[args.command].set_defaults(**load_cluster_file(args.config))
        args = parser.parse_args(argv)
    return args


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        args = _parse(parser, argv)
    except ValueError as err:
        print(f"orthoglide: error: {err}", file=sys.stderr)
        return 2
    args.argv = argv  # which options were given (run --restart refuses most)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"orthoglide {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, KeyError) as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else err
        print(f"orthoglide {args.command}: error: {message}", file=sys.stderr)
        return 2
