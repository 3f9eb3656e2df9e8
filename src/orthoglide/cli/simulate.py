"""``orthoglide run`` (one closed-loop scenario) and ``orthoglide simulate`` (a system description),
both through the FMPy master into a result CSV with a JSON side-car."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from orthoglide_control.sampling import SAMPLE_TIME

from ..progress import progress_callback
from .argtypes import compact, number
from .checkpoint_options import add_checkpoint_options, checkpoint_settings
from .scenario_options import add_scenario_options

__all__ = ["add_run_parser"]


def _cmd_run(args: argparse.Namespace) -> int:
    from ..simulation.runner import RunFailed, run_scenario

    settings = checkpoint_settings(args, _run_parser)
    try:
        result = run_scenario(settings.pop("scenario"), args.out, progress=progress_callback("run"), **settings)
    except RunFailed as err:
        print(f"orthoglide run: simulation failed: {err}", file=sys.stderr)
        saved = settings["save_at"] is not None and Path(args.state_out).is_file()
        if settings["save_at"] is not None:
            print(f"orthoglide run: the state at {settings['save_at']:g} s was {'' if saved else 'not '}saved "
                  f"into {args.state_out}", file=sys.stderr)
        return 1
    restarted = f", continued from {args.restart}" if args.restart else ""
    print(f"wrote {args.out} ({len(result.data)} rows, {result.exchange} exchange, order "
          f"{' -> '.join(result.order)}{restarted})")
    if settings["save_at"] is not None:
        print(f"saved every FMU's state at t = {settings['save_at']:g} s into {args.state_out}")
    return 0


def _add_run_options(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    add_scenario_options(p)
    p.add_argument("--out", required=True, help="result CSV (a JSON side-car is written beside it)")
    add_checkpoint_options(p)
    return p


def _run_parser() -> argparse.ArgumentParser:
    """A parser of ``run``'s options alone (which of them a command line gives)."""
    return _add_run_options(argparse.ArgumentParser(prog="orthoglide run", add_help=False))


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
    _add_run_options(p)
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
