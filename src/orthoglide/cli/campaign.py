"""``orthoglide campaign paper|montecarlo``: the parser (with the Monte Carlo options) and the
handlers; the campaigns themselves are :mod:`orthoglide.campaigns`."""

from __future__ import annotations

import argparse
import contextlib
import shlex
import signal
import sys
import threading
from pathlib import Path

from .argtypes import integer, number
from .scenario_options import add_flavour_option

__all__ = ["add_campaign_parser", "add_montecarlo_arguments", "run_montecarlo_from_args"]

PAPER_DEFAULT_OUT = "results/paper"  # the campaign parser's --out default (the paper campaign's)
PAPER_FLAVOUR = "python"  # the paper campaign's report runs on the pythonfmu FMUs (native: cross-check)
MONTECARLO_FLAVOUR = "native"  # Monte Carlo runs the compiled FMUs by default (throughput)


def _cmd_campaign(args: argparse.Namespace) -> int:
    if args.kind == "montecarlo":
        return run_montecarlo_from_args(args)
    from ..campaigns.paper import run_paper_campaign

    report = run_paper_campaign(args.out or "results/paper", jobs=args.jobs, fmu_dir=args.fmus, quick=args.quick,
                                flavour=args.flavour or PAPER_FLAVOUR, cross_check=not args.no_cross_check)
    print(f"report: {report}")
    return 0


def add_campaign_parser(sub) -> None:
    """Register ``campaign`` on an argparse ``subparsers`` object."""
    p = sub.add_parser("campaign", help="run an experiment campaign")
    p.add_argument("kind", choices=("paper", "montecarlo"), help="paper: the experiments of the paper (§5-6); "
                   "montecarlo: every controller over N drawn plants on Dask")
    p.add_argument("--out", default=None, help="output folder (default: results/paper or results/montecarlo)")
    p.add_argument("--jobs", type=integer("--jobs", 1), default=2,
                   help="parallel processes of the paper campaign (default: 2)")
    p.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
    p.add_argument("--quick", action="store_true", help="paper: a reduced campaign (accelerations 1 and 5 "
                   "only) to check the pipeline")
    add_flavour_option(p, default=None)
    p.add_argument("--no-cross-check", action="store_true", help="paper: do not repeat the campaign with the "
                   "other flavour (by default REPORT.md compares the metrics of both flavours)")
    add_montecarlo_arguments(p)
    p.set_defaults(func=_cmd_campaign)


def add_montecarlo_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``campaign montecarlo`` to the ``campaign`` parser (which has --out, --fmus)."""
    from ..campaigns.montecarlo.config import TRACKING_TRAJECTORIES
    from ..simulation.scenarios import CONTROLLER_FMUS

    group = parser.add_argument_group("montecarlo", "options of `campaign montecarlo`")
    group.add_argument("--samples", type=integer("--samples", 1), default=None,
                       help="number of drawn plant parameter sets (required for montecarlo)")
    group.add_argument("--controllers", nargs="+", choices=tuple(CONTROLLER_FMUS), default=None,
                       metavar="NAME", help=f"controllers run on every plant: {', '.join(CONTROLLER_FMUS)} "
                       "(default: all)")
    group.add_argument("--trajectory", choices=TRACKING_TRAJECTORIES, default="triangle",
                       help="tracking figure (default: triangle)")
    group.add_argument("--max-acceleration", type=number("--max-acceleration", "m/s²", 0.0, strict=True), default=5.0,
                       help="peak platform acceleration of the figure [m/s²] (default: 5)")
    group.add_argument("--scheduler", default=None, metavar="ADDRESS",
                       help="existing Dask scheduler tcp://host:port, or tls://host:port with the three --tls-* "
                       "files (default: a LocalCluster)")
    group.add_argument("--tls-ca-file", default=None, metavar="CA.pem",
                       help="TLS: the certificate of the CA that signs the cluster's certificates (PEM)")
    group.add_argument("--tls-cert", default=None, metavar="CERT.pem",
                       help="TLS: the client's certificate, signed by that CA (PEM)")
    group.add_argument("--tls-key", default=None, metavar="KEY.pem",
                       help="TLS: the client certificate's private key (PEM, unencrypted; keep it private). "
                       "Without the --tls-* options a tls:// scheduler uses Dask's configuration "
                       "(distributed.comm.tls.ca-file, .client.cert, .client.key)")
    group.add_argument("--config", default=None, metavar="FILE.json",
                       help="cluster configuration file: a JSON object with any of the keys scheduler, "
                       "tls_ca_file, tls_cert, tls_key (paths relative to the file), cluster_timeout; "
                       "options given here override it")
    group.add_argument("--seed", type=integer("--seed", 0), default=0, help="seed of the draws (default: 0)")
    group.add_argument("--resume", action="store_true", help="keep the finished samples in --out and "
                       "compute only the others")
    group.add_argument("--workers", type=integer("--workers", 1), default=None,
                       help="LocalCluster worker processes (default: the machine's cores)")
    group.add_argument("--range", action="append", default=None, metavar="NAME=LOW:HIGH", dest="ranges",
                       help="uniform range of one drawn plant parameter, replacing its default (repeatable; "
                       "relative errors [1], leg-length errors [m]); e.g. platform_mass_error=-0.3:0.3")
    group.add_argument("--cluster-timeout", type=number("--cluster-timeout", "s", 0.0, strict=True), default=60.0,
                       help="seconds to wait for a first worker, for the workers' environment check, and for "
                       "a worker when none is left mid-campaign [s] (default: 60)")


def _resume_command(args: argparse.Namespace, out: str) -> str:
    """The command line that resumes this campaign (same settings, same folder)."""
    words = ["orthoglide", "campaign", "montecarlo", "--samples", str(args.samples), "--out", str(out),
             "--fmus", str(getattr(args, "fmus", "fmus")), "--seed", str(args.seed),
             "--trajectory", args.trajectory, "--max-acceleration", f"{args.max_acceleration:g}"]
    words += ["--flavour", getattr(args, "flavour", None) or MONTECARLO_FLAVOUR]
    if args.controllers:
        words += ["--controllers", *args.controllers]
    for text in args.ranges or ():
        words += ["--range", text]
    if args.scheduler:
        words += ["--scheduler", args.scheduler, *_tls_files(args).options()]
    return shlex.join(words + ["--resume"])


def _tls_files(args: argparse.Namespace):
    from ..campaigns.montecarlo.tls import TlsFiles

    return TlsFiles(getattr(args, "tls_ca_file", None), getattr(args, "tls_cert", None), getattr(args, "tls_key", None))


@contextlib.contextmanager
def _signals_interrupt():
    """SIGTERM (and SIGINT) raise CampaignInterrupted in the main thread, so that the campaign writes
    its tables and the client closes before the process ends."""
    from ..campaigns.montecarlo.interrupts import raise_or_hold

    def handler(number, _frame):
        raise_or_hold(number)  # at once, or when the client's current wait on Dask returns

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {s: signal.signal(s, handler) for s in (signal.SIGTERM, signal.SIGINT)}
    try:
        yield
    finally:
        for number, old in previous.items():
            signal.signal(number, old)


def run_montecarlo_from_args(args: argparse.Namespace) -> int:
    """Run ``campaign montecarlo`` from parsed arguments.

    Exit codes: 0 every task finished; 1 a task failed, or the cluster failed the campaign (no
    worker, a bad worker, the scheduler lost: the finished tasks are kept and the message says how
    to resume); 2 usage errors, also a bad TLS file (unreadable, expired, a key not the
    certificate's) and a scheduler that cannot be reached or refuses the client (a TLS handshake
    refused by either side, a tcp:// client at a TLS scheduler); 128 + signal number when stopped
    by SIGINT/SIGTERM (also resumable).
    """
    from ..campaigns.montecarlo import ClusterError, MonteCarloConfig, MonteCarloError, run_montecarlo
    from ..campaigns.montecarlo.config import DEFAULT_OUT, CampaignInterrupted, parse_range
    from ..campaigns.montecarlo.draws import PARAMETER_RANGES
    from ..simulation.flavours import flavour_dir
    from ..simulation.scenarios import CONTROLLER_FMUS

    out = getattr(args, "out", None)
    if out in (None, PAPER_DEFAULT_OUT):
        out = DEFAULT_OUT
    try:
        if getattr(args, "samples", None) is None:
            raise MonteCarloError("campaign montecarlo needs --samples N (N >= 1)")
        ranges = dict(PARAMETER_RANGES)
        ranges.update(parse_range(text) for text in (getattr(args, "ranges", None) or ()))
        config = MonteCarloConfig(samples=args.samples, controllers=tuple(args.controllers or CONTROLLER_FMUS),
                                  trajectory=args.trajectory, max_acceleration=args.max_acceleration,
                                  seed=args.seed, ranges=ranges,
                                  fmu_dir=flavour_dir(getattr(args, "fmus", "fmus"),
                                                      getattr(args, "flavour", None) or MONTECARLO_FLAVOUR))
        if args.scheduler is not None and args.workers is not None:
            print("orthoglide campaign: note: --workers is ignored with --scheduler", file=sys.stderr)
        with _signals_interrupt():
            result = run_montecarlo(config, out, scheduler=args.scheduler, workers=args.workers,
                                    resume=args.resume, cluster_timeout=getattr(args, "cluster_timeout", 60.0),
                                    tls=_tls_files(args))
    except MonteCarloError as err:
        print(f"orthoglide campaign: error: {err}", file=sys.stderr)
        return 2
    except ClusterError as err:
        print(f"orthoglide campaign: error: {err}", file=sys.stderr)
        _print_kept(out, args)
        return 1
    except CampaignInterrupted as err:
        print(f"orthoglide campaign: stopped by {err.name}", file=sys.stderr)
        _print_kept(out, args)
        return 128 + err.signal
    done = len(result.samples)
    print(f"{done} finished, {len(result.failures)} failed, {result.skipped} resumed of "
          f"{config.samples * len(config.controllers)} tasks; {result.runs} runs on {result.workers} worker(s) "
          f"in {result.wall_time_s:.1f} s ({result.runs_per_second:.2f} runs/s)")
    if result.breakdown is not None and result.breakdown.per_run():
        print(result.breakdown.describe())
    print(f"summary: {Path(out) / 'SUMMARY.md'}")
    return 1 if len(result.failures) else 0


def _print_kept(out: str, args: argparse.Namespace) -> None:
    """After an aborted campaign: what is kept on disk and the command that resumes it."""
    from ..campaigns.montecarlo.store import DATABASE, count_finished

    database = Path(out) / DATABASE
    kept = count_finished(database)
    if not kept:
        return
    print(f"orthoglide campaign: {kept} finished task(s) kept in {database}; resume with:\n  "
          f"{_resume_command(args, out)}", file=sys.stderr)
