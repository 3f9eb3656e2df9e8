"""``orthoglide run``'s checkpoint options: ``--save-state-at T --state-out FILE`` saves every FMU's
state at T on the way, ``--restart FILE`` continues a saved run (docs/checkpoint.md).

A continuation takes everything from the file but what may change: ``--stop-time``, ``--out``,
``--fmus`` (the same FMU files elsewhere) and a new ``--save-state-at``/``--state-out``. Any other
option given with ``--restart`` is refused, also one equal to its default.
"""

from __future__ import annotations

import argparse
from typing import Callable

from orthoglide_control.sampling import SAMPLE_TIME

from .argtypes import compact, number

__all__ = ["add_checkpoint_options", "RESTART_OPTIONS", "checkpoint_settings"]

RESTART_OPTIONS = ("restart", "out", "stop_time", "fmus", "save_state_at", "state_out")  # allowed with --restart


def add_checkpoint_options(p: argparse.ArgumentParser) -> None:
    """``--save-state-at``, ``--state-out`` and ``--restart`` on the ``run`` parser ``p``."""
    p.add_argument("--save-state-at", type=number("--save-state-at", "s", 0.0), metavar="T",
                   help=f"save every FMU's state at time T [s] (on the {compact(SAMPLE_TIME)} s sample grid, "
                        "within the run) into --state-out; the run goes on to its stop time")
    p.add_argument("--state-out", metavar="FILE", help="checkpoint file written at --save-state-at (a zip: "
                   "JSON header with the scenario, and the FMU states; docs/checkpoint.md)")
    p.add_argument("--restart", metavar="FILE", help="continue the run saved in this checkpoint: rows from its "
                   "time on, equal to the uninterrupted run's; only --stop-time, --out, --fmus, "
                   "--save-state-at and --state-out may be given with it")


def _given(argv: list[str], make_parser: Callable[[], argparse.ArgumentParser]) -> dict[str, str]:
    """The options given on the command line ``argv`` (after ``run``): dest -> option string."""
    parser = make_parser()
    names = {}
    for action in parser._actions:
        action.default, action.required = argparse.SUPPRESS, False
        if action.option_strings:
            names[action.dest] = action.option_strings[0]
    given, _ = parser.parse_known_args(argv)
    return {dest: names.get(dest, dest) for dest in vars(given)}


def _stop_index(stop: float, h: float) -> int:
    return round(stop / h)


def checkpoint_settings(args: argparse.Namespace, make_parser: Callable[[], argparse.ArgumentParser]) -> dict:
    """The keyword arguments of :func:`orthoglide.simulation.runner.run_scenario` for ``args``
    (scenario, save_at, state_out, restart, record); raises a ``ValueError`` for a usage error
    (exit 2), with a message naming the option, its value and what is allowed.

    ``make_parser`` makes a parser with every ``run`` option (to tell which were given).
    """
    from orchestration.checkpoint import grid_step, read_checkpoint
    from orchestration.errors import CheckpointError

    from ..simulation.checkpoints import restart_scenario, scenario_record
    from ..simulation.scenarios import build_system
    from .scenario_options import scenario_from_args

    if (args.save_state_at is None) != (args.state_out is None):
        missing = "--state-out FILE" if args.state_out is None else "--save-state-at T"
        raise CheckpointError(f"--save-state-at and --state-out go together: give {missing} too")
    if args.restart is None:
        scenario = scenario_from_args(args)
        restart, first = None, 0
        spec, stop = build_system(scenario) if args.save_state_at is not None else (None, None)
        fmus, flavour = args.fmus, args.flavour
    else:
        argv = list(getattr(args, "argv", None) or [])
        given = _given(argv[1:], make_parser)
        refused = [option for dest, option in given.items() if dest not in RESTART_OPTIONS]
        if refused:
            raise CheckpointError(f"--restart continues the scenario saved in {args.restart}: {', '.join(refused)} "
                                  "cannot be given with it (allowed: --stop-time, --out, --fmus, --save-state-at, "
                                  "--state-out)")
        restart = read_checkpoint(args.restart)
        scenario, spec, stop, fmus, flavour = restart_scenario(
            restart, f"checkpoint {args.restart}", args.stop_time if "stop_time" in given else None,
            args.fmus if "fmus" in given else None)
        first = restart.step
        if _stop_index(stop, SAMPLE_TIME) <= first:
            raise CheckpointError(f"--stop-time: the run would end at {stop:g} s, not after the checkpoint's time "
                                  f"{restart.time:g} s; give a --stop-time > {restart.time:g} s")
    save_at = None
    if args.save_state_at is not None:
        n = grid_step("--save-state-at", args.save_state_at, 0.0, SAMPLE_TIME, first, _stop_index(stop, SAMPLE_TIME))
        save_at = n * SAMPLE_TIME
    record = scenario_record(scenario, spec, fmus, flavour) if save_at is not None else None
    return {"scenario": scenario, "save_at": save_at, "state_out": args.state_out, "restart": restart,
            "record": record}
