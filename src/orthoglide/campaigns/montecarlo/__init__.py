"""Monte Carlo robustness campaign: the controllers over many drawn plants, on Dask distributed.

The paper evaluates one uncertainty case (:data:`~orthoglide.simulation.scenarios.PAPER_UNCERTAINTY`); a user
tuning a controller wants the distribution. ``orthoglide campaign montecarlo --samples N`` draws N
plant parameter sets, uniformly within :data:`~.draws.PARAMETER_RANGES`, and runs every chosen controller on
each:

- the tracking run (trajectory, peak acceleration) with the paper's sensor noise and the same run
  without it: RMSE (eq. 22 as printed), max error and force peak on the noisy run, force noise = RMS
  difference of the forces between the two;
- a noise-free hold run with a 1 kg step load at 0.1 s: peak error and settling time
  (:func:`orthoglide.analysis.load_step.load_step_metrics`).

Draws. Sample i takes its own generator ``default_rng(SeedSequence(seed, spawn_key=(i,)))``, the
i-th child of ``SeedSequence(seed)``: its parameters (drawn in the order of
:data:`~.draws.PARAMETER_RANGES`, then the seed of its sensor noise) depend on ``seed`` and ``i`` only,
not on N, so a campaign of 100 samples begins with the 10 of a campaign of 10.

Execution. A task is one (sample, controller) and its three simulations; consecutive tasks go to a
worker together as one Dask task (many at first, fewer towards the end: each batch takes a share of
the tasks left, :func:`~.execution._batch_size`). A worker process keeps each FMU instantiated
between runs (:mod:`.fast_tasks`, :class:`orchestration.rerun.RerunnableSystem`: the plant reset
with ``fmi2Reset`` and initialised again, the trajectory generator and the controller set back to
their state after initialisation with ``fmi2SetFMUstate``, the set-up once per process, the metrics
of 16 tasks at a time in numpy; the numbers of the reference path, :func:`~.worker.run_task`, to
the bit, which also runs any task that fails there). By default a
:class:`distributed.LocalCluster` over the machine's cores (processes, one thread each, on
127.0.0.1); or an existing cluster (``--scheduler tcp://host:port``, docs/cluster.md), whose workers
need this package installed: before the campaign every worker's environment (Python, library
versions, a hash of the package sources) is compared with the client's, and a worker that lacks the
package or differs is named in the error. The FMU files travel as bytes in a worker plugin
(:class:`~.worker.FmuBundle`), which the scheduler also hands to workers that join later; each
worker process writes them to its local directory once, loads its own instances from there and
prepares each controller's system, before the first batch (the compute phase, whose runs per second
the campaign prints, starts once every worker has done so). The
client keeps a bounded number of tasks in flight (a few batches per worker thread) and records the
finished tasks in the campaign's SQLite database, ``DIR/campaign.sqlite``, one transaction per
arriving batch (:mod:`.store`): memory does not grow with N, the number of files does not grow with
the tasks, an interrupted campaign (SIGINT, SIGTERM, a lost scheduler, the client killed at any
point: at most the batch being written is lost) keeps what finished, and ``--resume`` skips it. A
task never raises: a run that fails (an FMU error, a bad parameter)
comes back as a failure with the sample's parameters; a task whose workers died (``KilledWorker``)
is recorded the same way. Progress on stderr: samples done, runs per second, estimated time left;
at the end, where the time went per run (:mod:`.breakdown`).

Outputs in DIR: ``samples.csv`` (one row per sample x controller: the drawn parameters and the
metrics), ``failures.csv``, ``summary.csv`` (per controller and metric: median, 5th and 95th
percentiles), ``claims.csv`` (each paper claim's frequency with its 95 % Wilson interval),
``claims_per_sample.csv``, ``boxplots.png``, ``SUMMARY.md`` (with the sampled ranges) and
``campaign.sqlite`` (the settings, checked by ``--resume``, and every finished or failed task).

Modules: :mod:`.draws` (the seeded plants), :mod:`.config` (settings, their checks, the errors),
:mod:`.environment` (what a worker must share with the client), :mod:`.preflight` (the workers'
check), :mod:`.worker` (a batch of tasks on a Dask worker), :mod:`.client` (the Dask client, its watchdog
and clean-up), :mod:`.execution` (the batches in flight, :func:`run_montecarlo`), :mod:`.progress` (samples, runs/s, time left), :mod:`.store` (the
database, its merge of a task recorded twice, ``--resume`` and the export of the tables),
:mod:`.fast_tasks` (a worker's tasks on instances kept between runs), :mod:`.breakdown` (where the
time goes), :mod:`.tls` (the TLS
files' checks and the connection errors), :mod:`.statistics` (percentiles, claim frequencies
and intervals), :mod:`.plots` (box plots), :mod:`.summary` (the tables and SUMMARY.md). The
command line is :mod:`orthoglide.cli.campaign`.
"""

from .config import (DEFAULT_OUT, METRICS, TRACKING_TRAJECTORIES, CampaignInterrupted, ClusterError, MonteCarloConfig,
                     MonteCarloError, SchedulerLost, check_scheduler_address, parse_range)
from .environment import WorkerEnvironmentError, describe_environment
from .draws import PARAMETER_RANGES, Sample, draw_sample
from .execution import MonteCarloOutcome, run_montecarlo
from .plots import plot_distributions
from .statistics import sample_claims, summarize
from .worker import run_task

__all__ = [
    "PARAMETER_RANGES",
    "METRICS",
    "TRACKING_TRAJECTORIES",
    "DEFAULT_OUT",
    "MonteCarloConfig",
    "MonteCarloError",
    "ClusterError",
    "SchedulerLost",
    "WorkerEnvironmentError",
    "CampaignInterrupted",
    "describe_environment",
    "parse_range",
    "MonteCarloOutcome",
    "Sample",
    "draw_sample",
    "run_montecarlo",
    "run_task",
    "summarize",
    "sample_claims",
    "plot_distributions",
    "check_scheduler_address",
]
