"""The ``orthoglide`` command line.

Sub-commands: ``build`` (the FMUs), ``design`` (the RST designs), ``run`` (one closed-loop
scenario), ``simulate`` (a system description), ``compare`` (two result CSVs), ``campaign`` (the
paper's experiments, Monte Carlo), ``export-ssp`` and ``host-run`` (third-party hosts).
Usage errors exit with code 2 and a one-line message naming the bad value; a failed simulation
exits with 1 after writing what it recorded.
"""

from __future__ import annotations

import argparse
import sys

from .argtypes import integer, number

__all__ = ["main", "build_parser"]


def _cmd_build(args: argparse.Namespace) -> int:
    from .build import build_fmus

    manifest = build_fmus(args.out, only=args.only or None)
    print(f"{len(manifest['fmus'])} FMU(s) in {args.out} (source {manifest['source_hash'][:12]})")
    return 0


def _progress_bar(label: str, unit: str = "step", lines: bool = False):
    """A progress callback ``(done, total)``: a tqdm bar on a terminal; elsewhere (CI logs) a line
    every 10 % if ``lines``, else nothing."""
    if not sys.stderr.isatty():
        if not lines:
            return None
        shown = [-1]

        def report(done: int, total: int) -> None:
            tenth = 10 * done // max(total, 1)
            if tenth > shown[0]:
                shown[0] = tenth
                print(f"{label}: {done}/{total} {unit}s", file=sys.stderr, flush=True)
        return report

    from tqdm import tqdm

    bar = tqdm(total=None, desc=label, unit=unit, leave=False, file=sys.stderr)

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()
        if done >= total:
            bar.close()
    return update


def scenario_from_args(args: argparse.Namespace):
    from .scenarios import Scenario, parse_param

    params = dict(getattr(args, "file_params", None) or {})
    params.update(parse_param(p) for p in args.param or [])
    return Scenario(controller=args.controller, trajectory=args.trajectory,
                    max_acceleration=args.max_acceleration, size=args.size,
                    noise_variance=args.noise_variance, seed=args.seed, load_mass=args.load_mass,
                    load_time=args.load_time, uncertainty=not args.no_uncertainty,
                    stop_time=args.stop_time, exchange=args.exchange, params=params, fmu_dir=args.fmus)


def _cmd_run(args: argparse.Namespace) -> int:
    from .runner import RunFailed, run_scenario

    scenario = scenario_from_args(args)
    try:
        result = run_scenario(scenario, args.out, progress=_progress_bar("run"))
    except RunFailed as err:
        print(f"orthoglide run: simulation failed: {err}", file=sys.stderr)
        return 1
    print(f"wrote {args.out} ({len(result.data)} rows, {result.exchange} exchange, order "
          f"{' -> '.join(result.order)})")
    return 0


def _cmd_simulate(args: argparse.Namespace) -> int:
    from orchestration import SystemSpec

    from .runner import RunFailed, run_system

    spec = SystemSpec.load(args.system)
    try:
        result = run_system(spec, args.stop_time, args.step_size, args.exchange, args.out,
                            progress=_progress_bar("simulate"), fmu_dir=args.fmus)
    except RunFailed as err:
        print(f"orthoglide simulate: simulation failed: {err}", file=sys.stderr)
        return 1
    print(f"wrote {args.out} ({len(result.data)} rows, order {' -> '.join(result.order)})")
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    from .compare import compare_files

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


def _cmd_campaign(args: argparse.Namespace) -> int:
    if args.kind == "montecarlo":
        from .montecarlo import run_montecarlo_from_args

        return run_montecarlo_from_args(args)
    from .campaign import run_paper_campaign

    report = run_paper_campaign(args.out or "results/paper", jobs=args.jobs, fmu_dir=args.fmus, quick=args.quick)
    print(f"report: {report}")
    return 0


def add_scenario_options(p: argparse.ArgumentParser, exchange: bool = True) -> None:
    """The scenario options shared by ``run`` and ``export-ssp`` (``exchange``: offer --exchange)."""
    from .scenarios import TRAJECTORIES

    p.add_argument("--controller", default="gpc", help="ctc, gpc, rgpc or the path of an FMU with the "
                   "standard controller I/O (default: gpc)")
    p.add_argument("--trajectory", default="triangle", choices=TRAJECTORIES, help="reference figure "
                   "(default: triangle)")
    p.add_argument("--max-acceleration", type=number("--max-acceleration", "m/s²", 0.0, strict=True), default=1.0,
                   help="peak platform acceleration of the figure [m/s²] (default: 1)")
    p.add_argument("--size", type=number("--size", "m", 0.0, strict=True), default=0.05,
                   help="triangle edge / circle diameter [m] (default: 0.05)")
    p.add_argument("--noise-variance", type=number("--noise-variance", "m²", 0.0), default=1e-9,
                   help="position-sensor noise variance [m²] (default: 1e-9, the paper's)")
    p.add_argument("--seed", type=integer("--seed", 0), default=0, help="seed of the sensor noise (default: 0)")
    p.add_argument("--load-mass", type=number("--load-mass", "kg", 0.0), default=0.0,
                   help="step load on the platform [kg] (default: 0, none)")
    p.add_argument("--load-time", type=number("--load-time", "s", 0.0), default=0.0, help="time of the load step [s]")
    p.add_argument("--stop-time", type=number("--stop-time", "s", 0.0, strict=True), default=None,
                   help="end of the run [s] (default: end of the figure + 0.1 s)")
    if exchange:
        p.add_argument("--exchange", choices=("ordered", "jacobi"), default="ordered",
                       help="ordered: dependency-ordered exchange, no added delay (default); jacobi: "
                            "reproduce a Jacobi host (one more sample of delay, delay-1 designs)")
    p.add_argument("--no-uncertainty", action="store_true", help="plant = nominal model (default: the "
                   "paper-style parameter and leg-length errors)")
    p.add_argument("--param", action="append", metavar="COMPONENT.NAME=VALUE",
                   help="start value of any FMU parameter (components: trajectory, controller, plant)")
    p.add_argument("--scenario", metavar="FILE.json", help="scenario file: a JSON object with any of the "
                   "keys controller, trajectory, max_acceleration, size, noise_variance, seed, load_mass, "
                   "load_time, uncertainty, stop_time, exchange, params; options given here override it")
    p.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")


def _add_run_parser(sub) -> None:
    p = sub.add_parser("run", help="simulate one closed-loop scenario and write a result CSV")
    add_scenario_options(p)
    p.add_argument("--out", required=True, help="result CSV (a JSON side-car is written beside it)")
    p.set_defaults(func=_cmd_run)

    p = sub.add_parser("simulate", help="co-simulate a system description (JSON: components with FMU "
                       "paths and parameters, connections 'a.x -> b.y') with the FMPy master")
    p.add_argument("system", help="system description (JSON)")
    p.add_argument("--stop-time", type=number("--stop-time", "s", 0.0, strict=True), required=True, help="end time [s]")
    p.add_argument("--step-size", type=number("--step-size", "s", 0.0, strict=True), default=2.5e-3,
                   help="communication step [s] (default: 2.5e-3, the controllers' sample time)")
    p.add_argument("--exchange", choices=("ordered", "jacobi"), default="ordered", help="data exchange")
    p.add_argument("--fmus", default="fmus", help="folder with manifest.json for the side-car (default: fmus)")
    p.add_argument("--out", required=True, help="result CSV")
    p.set_defaults(func=_cmd_simulate)


def _add_compare_parser(sub) -> None:
    p = sub.add_parser("compare", help="compare a result CSV with a reference CSV (exit 0: within "
                       "tolerance, 1: not)")
    p.add_argument("result")
    p.add_argument("reference")
    p.add_argument("--columns", nargs="+", help="columns to compare (default: all of the reference)")
    p.add_argument("--rtol", type=number("--rtol", "", 0.0), default=1e-6, help="relative tolerance (1e-6)")
    p.add_argument("--atol", type=number("--atol", "", 0.0), default=1e-9,
                   help="absolute tolerance in each column's unit (1e-9)")
    p.add_argument("--tube-dx", type=int, default=1, help="FMPy tube width in samples (1)")
    p.add_argument("--tube-dy", type=number("--tube-dy", "", 0.0), default=None,
                   help="FMPy tube height as a fraction of the reference's range (default: rtol)")
    p.set_defaults(func=_cmd_compare)


def _add_campaign_parser(sub) -> None:
    from .montecarlo import add_montecarlo_arguments

    p = sub.add_parser("campaign", help="run an experiment campaign")
    p.add_argument("kind", choices=("paper", "montecarlo"), help="paper: the experiments of the paper (§5-6); "
                   "montecarlo: every controller over N drawn plants on Dask")
    p.add_argument("--out", default=None, help="output folder (default: results/paper or results/montecarlo)")
    p.add_argument("--jobs", type=integer("--jobs", 1), default=2,
                   help="parallel processes of the paper campaign (default: 2)")
    p.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
    p.add_argument("--quick", action="store_true", help="paper: a reduced campaign (accelerations 1 and 5 "
                   "only) to check the pipeline")
    add_montecarlo_arguments(p)
    p.set_defaults(func=_cmd_campaign)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="orthoglide", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    parser.commands = sub  # _parse sets the run defaults from a scenario file

    p = sub.add_parser("build", help="build the FMUs into a folder (default fmus/)")
    p.add_argument("--out", default="fmus", help="destination folder (default: fmus)")
    p.add_argument("--only", nargs="*", help="model identifiers to build (default: all)")
    p.set_defaults(func=_cmd_build)

    from .design_cli import add_design_parser

    add_design_parser(sub)
    _add_run_parser(sub)
    _add_compare_parser(sub)
    _add_campaign_parser(sub)

    from .host_cli import add_export_ssp_parser, add_host_run_parser

    add_export_ssp_parser(sub)
    add_host_run_parser(sub)

    return parser


def _parse(parser: argparse.ArgumentParser, argv: list[str] | None) -> argparse.Namespace:
    """Parse, with the values of ``--scenario FILE`` (run, export-ssp) as defaults that options override."""
    args = parser.parse_args(argv)
    if getattr(args, "scenario", None):
        from .scenario_file import load_scenario_file

        parser.commands.choices[args.command].set_defaults(**load_scenario_file(args.scenario))
        args = parser.parse_args(argv)
    return args


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = _parse(parser, argv)
    except ValueError as err:
        print(f"orthoglide: error: {err}", file=sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print(f"orthoglide {args.command}: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, KeyError) as err:
        message = err.args[0] if isinstance(err, KeyError) and err.args else err
        print(f"orthoglide {args.command}: error: {message}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
