"""``orthoglide export-ssp`` and ``orthoglide host-run``: the FMUs in third-party hosts.

Wired into :mod:`orthoglide.cli.app` by :func:`add_export_ssp_parser` and :func:`add_host_run_parser`.
``export-ssp`` takes the scenario options of ``run`` (:func:`orthoglide.cli.scenario_options.add_scenario_options`)
except ``--exchange``: the target host decides it.
"""

from __future__ import annotations

import argparse
import sys

from .scenario_options import add_scenario_options, scenario_from_args

__all__ = ["add_export_ssp_parser", "add_host_run_parser"]


def _cmd_export_ssp(args: argparse.Namespace) -> int:
    from ..api.tools import export_ssp
    from ..interop.ssp import HOST_EXCHANGE

    args.exchange = HOST_EXCHANGE[args.host]
    path = export_ssp(args.out, scenario_from_args(args), host=args.host)
    print(f"wrote {path} for {args.host} ({HOST_EXCHANGE[args.host]} exchange: controllers' "
          f"loop_delay_steps = {1 if HOST_EXCHANGE[args.host] == 'jacobi' else 0} unless overridden)")
    return 0


def add_export_ssp_parser(subparsers) -> argparse.ArgumentParser:
    """``orthoglide export-ssp``: write the SSP of a scenario for a host."""
    from ..interop.ssp import HOSTS

    p = subparsers.add_parser(
        "export-ssp", help="write the scenario as an SSP 1.0 package (FMUs, parameter set, connections) "
                           "for a third-party host")
    add_scenario_options(p, exchange=False)
    p.add_argument("--host", choices=HOSTS, default="ecos",
                   help="host the SSP targets; sets the controllers' loop_delay_steps for its exchange "
                        "scheme (all supported hosts are Jacobi: 1) (default: ecos)")
    p.add_argument("--out", required=True, help="the .ssp file to write")
    p.set_defaults(func=_cmd_export_ssp)
    return p


def _cmd_host_run(args: argparse.Namespace) -> int:
    from ..errors import HostUnsupported
    from ..interop.hosts import HostError, run_host

    try:
        run = run_host(args.host, args.ssp, out=args.out, stop_time=args.stop_time, proxy=args.proxy,
                       timeout=args.timeout, clean=args.clean_env, all_cpus=args.all_cpus)
    except HostUnsupported as err:  # a usage error: the host was not started
        print(f"orthoglide host-run: error: {err}", file=sys.stderr)
        return 2
    except HostError as err:
        print(f"orthoglide host-run: {err}", file=sys.stderr)
        return 1
    print(f"wrote {args.out} ({len(run.data)} rows from {run.host}{' via proxyfmu' if args.proxy else ''}, "
          f"{run.wall_time_s:.2f} s)")
    return 0


def add_host_run_parser(subparsers) -> argparse.ArgumentParser:
    """``orthoglide host-run``: run an SSP in a third-party host and write our result CSV."""
    from ..interop.hosts import HOST_MODULES
    from ..interop.hosts.common import DEFAULT_TIMEOUT

    def positive(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not value > 0 or value != value or value == float("inf"):
            raise argparse.ArgumentTypeError(f"{value!r} must be a finite number > 0")
        return value

    p = subparsers.add_parser("host-run", help="simulate an SSP in ecos, libcosim or FMPy's simulate_ssp and "
                              "write a result CSV with our columns")
    p.add_argument("ssp", help="the .ssp file (orthoglide export-ssp)")
    p.add_argument("--host", required=True, choices=tuple(HOST_MODULES), help="the co-simulation host")
    p.add_argument("--out", required=True, help="result CSV (a JSON side-car is written beside it)")
    p.add_argument("--stop-time", type=positive, default=None,
                   help="end of the run [s] (default: the SSP's DefaultExperiment stopTime)")
    p.add_argument("--proxy", action="store_true",
                   help="ecos only: run every FMU in its own proxyfmu process")
    p.add_argument("--clean-env", action="store_true",
                   help="ecos, libcosim: run the host with a clean environment (as env -i: no LD_PRELOAD, "
                        "PYTHONHOME, PYTHONPATH, no Python on PATH; libcosim through its C library in a C "
                        "host, no Python in the process): native FMUs need nothing, the pythonfmu FMUs "
                        "load the Python they were built with themselves")
    p.add_argument("--all-cpus", action="store_true",
                   help="ecos, libcosim: let the host spread over every CPU. By default it is kept on the one it "
                        "starts on: its thread pool hands every step of our microsecond FMUs to another core "
                        "and back, which costs more than it spreads (docs/hosts); a system of FMUs needing "
                        "milliseconds per step, or a busy CPU, may run faster with this")
    p.add_argument("--timeout", type=positive, default=DEFAULT_TIMEOUT,
                   help=f"wall-clock limit of the host run [s] (default: {DEFAULT_TIMEOUT:g})")
    p.set_defaults(func=_cmd_host_run)
    return p
