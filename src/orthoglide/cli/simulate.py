"""``orthoglide run`` (one closed-loop scenario) and ``orthoglide simulate`` (a system description),
both through the FMPy master into a result CSV with a JSON side-car."""

from __future__ import annotations

import argparse
import sys

from orthoglide_control.sampling import SAMPLE_TIME

from ..progress import progress_callback
from .argtypes import compact, number
from .scenario_options import add_scenario_options, scenario_from_args

__all__ = ["add_run_parser"]


def _cmd_run(args: argparse.Namespace) -> int:
    from ..simulation.runner import RunFailed, run_scenario

    scenario = scenario_from_args(args)
    try:
        result = run_scenario(scenario, args.out, progress=progress_callback("run"))
    except RunFailed as err:
        print(f"orthoglide run: simulation failed: {err}", file=sys.stderr)
        return 1
    print(f"wrote {args.out} ({len(result.data)} rows, {result.exchange} exchange, order "
          f"{' -> '.join(result.order)})")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from orchestration import SystemSpec

    from ..simulation.runner import RunFailed, run_system

    spec = SystemSpec.load(args.system)
    try:
        result = run_system(spec, args.stop_time, args.step_size, args.exchange, args.out,
                            progress=progress_callback("simulate"), fmu_dir=args.fmus)
    except RunFailed as err:
        print(f"orthoglide simulate: simulation failed: {err}", file=sys.stderr)
        return 1
    print(f"wrote {args.out} ({len(result.data)} rows, order {' -> '.join(result.order)})")
    return 0


def add_run_parser(sub) -> None:
    """Register ``run`` and ``simulate`` on an argparse ``subparsers`` object."""
    p = sub.add_parser("run", help="simulate one closed-loop scenario and write a result CSV")
    add_scenario_options(p)
    p.add_argument("--out", required=True, help="result CSV (a JSON side-car is written beside it)")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("simulate", help="co-simulate a system description (JSON: components with FMU "
                       "paths and parameters, connections 'a.x -> b.y') with the FMPy master")
    p.add_argument("system", help="system description (JSON)")
    p.add_argument("--stop-time", type=number("--stop-time", "s", 0.0, strict=True), required=True, help="end time [s]")
    p.add_argument("--step-size", type=number("--step-size", "s", 0.0, strict=True), default=SAMPLE_TIME,
                   help=f"communication step [s] (default: {compact(SAMPLE_TIME)}, the controllers' sample time)")
    p.add_argument("--exchange", choices=("ordered", "jacobi"), default="ordered", help="data exchange")
    p.add_argument("--fmus", default="fmus", help="folder with manifest.json for the side-car (default: fmus)")
    p.add_argument("--out", required=True, help="result CSV")
    p.set_defaults(func=_cmd_simulate)
