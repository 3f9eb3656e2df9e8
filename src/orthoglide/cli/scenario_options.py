"""The scenario options shared by ``run`` and ``export-ssp``, and the
:class:`~orthoglide.simulation.scenarios.Scenario` they describe."""

from __future__ import annotations

import argparse

from .argtypes import integer, number

__all__ = ["add_scenario_options", "scenario_from_args", "add_flavour_option"]


def scenario_from_args(args: argparse.Namespace):
    """The scenario of parsed options (``--param`` over the scenario file's ``params``)."""
    from ..simulation.flavours import flavour_dir
    from ..simulation.scenarios import Scenario, parse_param

    params = dict(getattr(args, "file_params", None) or {})
    params.update(parse_param(p) for p in args.param or [])
    return Scenario(controller=args.controller, trajectory=args.trajectory,
                    max_acceleration=args.max_acceleration, size=args.size,
                    noise_variance=args.noise_variance, seed=args.seed, load_mass=args.load_mass,
                    load_time=args.load_time, uncertainty=not args.no_uncertainty,
                    stop_time=args.stop_time, exchange=args.exchange, params=params,
                    fmu_dir=flavour_dir(args.fmus, args.flavour))


def add_flavour_option(p: argparse.ArgumentParser, default: str | None = "python") -> None:
    """``--flavour python|native``: the pythonfmu FMUs of --fmus or their native twins in --fmus/native."""
    from ..simulation.flavours import FLAVOURS

    p.add_argument("--flavour", choices=FLAVOURS, default=default,
                   help="FMU flavour: python (pythonfmu, in --fmus) or native (compiled C99 twins with the "
                        "same interface, in --fmus/native; no Python needed by the host)"
                        + (f" (default: {default})" if default else
                           " (default: python for campaign paper, native for campaign montecarlo)"))


def add_scenario_options(p: argparse.ArgumentParser, exchange: bool = True) -> None:
    """The scenario options shared by ``run`` and ``export-ssp`` (``exchange``: offer --exchange)."""
    from ..simulation.scenarios import TRAJECTORIES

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
                   help="start value of any FMU parameter (components: trajectory, controller, plant), "
                        "converted to the type the FMU declares (Real, Integer, Boolean true/false, String)")
    p.add_argument("--scenario", metavar="FILE.json", help="scenario file: a JSON object with any of the "
                   "keys controller, trajectory, max_acceleration, size, noise_variance, seed, load_mass, "
                   "load_time, uncertainty, stop_time, exchange, params; options given here override it")
    p.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
    add_flavour_option(p)
