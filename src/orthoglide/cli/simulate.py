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
    from ..api.run import run
    from ..simulation.runner import RunFailed, run_scenario

    settings = checkpoint_settings(args, _run_parser)
    checkpointing = settings["save_at"] is not None or args.restart is not None
    try:
        if checkpointing:  # the checkpoint path: its rows start at T, no noise-free twin lines up
            result = run_scenario(settings.pop("scenario"), args.out, progress=progress_callback("run"), **settings)
        else:
            result = run(settings["scenario"], out=args.out, progress=progress_callback("run"))
            result.save_metrics()  # the noise-free twin it needs may fail too
    except RunFailed as err:
        print(f"orthoglide run: simulation failed: {err}", file=sys.stderr)
        saved = settings["save_at"] is not None and Path(args.state_out).is_file()
        if settings["save_at"] is not None:
            print(f"orthoglide run: the state at {settings['save_at']:g} s was {'' if saved else 'not '}saved "
                  f"into {args.state_out}", file=sys.stderr)
        return 1
    if checkpointing:
        restarted = f", continued from {args.restart}" if args.restart else ""
        print(f"wrote {args.out} ({len(result.data)} rows, {result.exchange} exchange, order "
              f"{' -> '.join(result.order)}{restarted})")
        if settings["save_at"] is not None:
            print(f"saved every FMU's state at t = {settings['save_at']:g} s into {args.state_out}")
        return 0
    _report_run(args, result)
    return 0


def _report_run(args: argparse.Namespace, result) -> None:
    """What ``run`` prints: a line and the metrics table, the JSON of ``--json``, or nothing."""
    import json

    from ..analysis.run_summary import format_summary

    if args.quiet:
        return
    metrics = result.sidecar["metrics"]
    if args.json:
        print(json.dumps({"csv": str(args.out), "rows": len(result.data), "metrics": metrics}, indent=2))
        return
    side = result.sidecar
    print(f"wrote {args.out} ({len(result.data)} rows, {side['exchange']} exchange, order "
          f"{' -> '.join(side['order'])})")
    window = metrics["motion_window_s"]
    where = f"over the motion, t = {window[0]:g} .. {window[1]:g} s" if window else "over the whole run"
    print(f"metrics {where}; force noise against the same run without sensor noise"
          + (f"; load step at {metrics['load_time_s']:g} s" if metrics["load_time_s"] is not None else ""))
    print(format_summary(result.metrics()))


def _add_run_options(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    add_scenario_options(p)
    p.add_argument("--out", required=True, help="result CSV (a JSON side-car, with the metrics, is written "
                   "beside it)")
    shown = p.add_mutually_exclusive_group()
    shown.add_argument("--quiet", action="store_true", help="print nothing (the metrics still go into the "
                       "side-car)")
    shown.add_argument("--json", action="store_true", help="print the metrics as JSON (for scripts) instead of "
                       "the table")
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
    p = sub.add_parser("run", help="simulate one closed-loop scenario, write a result CSV and print its metrics",
                       description="Simulate one closed-loop scenario (trajectory -> controller -> plant), "
                       "write the result CSV and its JSON side-car, and print the metrics per axis and in "
                       "total: RMSE (the paper's eq. 22) and peak joint error [mm] over the motion, RMS "
                       "force noise (against the same run without sensor noise, simulated too) and peak "
                       "force [N], and after a step load its peak error [mm] and settling time [s].")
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
