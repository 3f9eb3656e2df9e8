"""Monte Carlo robustness campaign: the controllers over many drawn plants, on Dask distributed.

The paper evaluates one uncertainty case (:data:`~orthoglide.scenarios.PAPER_UNCERTAINTY`); a user
tuning a controller wants the distribution. ``orthoglide campaign montecarlo --samples N`` draws N
plant parameter sets, uniformly within :data:`PARAMETER_RANGES`, and runs every chosen controller on
each:

- the tracking run (trajectory, peak acceleration) with the paper's sensor noise and the same run
  without it: RMSE (eq. 22 as printed), max error and force peak on the noisy run, force noise = RMS
  difference of the forces between the two;
- a noise-free hold run with a 1 kg step load at 0.1 s: peak error and settling time
  (:func:`orthoglide.metrics.load_step_metrics`).

Draws. Sample i takes its own generator ``default_rng(SeedSequence(seed, spawn_key=(i,)))``, the
i-th child of ``SeedSequence(seed)``: its parameters (drawn in the order of
:data:`PARAMETER_RANGES`, then the seed of its sensor noise) depend on ``seed`` and ``i`` only,
not on N, so a campaign of 100 samples begins with the 10 of a campaign of 10.

Execution. One Dask task per (sample, controller) runs its three simulations. By default a
:class:`distributed.LocalCluster` over the machine's cores (processes, one thread each); or an
existing cluster (``--scheduler tcp://host:port``), whose workers need this package installed.
The FMU files travel as bytes (scattered once to every worker); each worker process writes them
to its local directory once and loads its own instances from there. A task never raises: a run
that fails (an FMU error, a bad parameter) comes back as a failure with the sample's parameters;
a task lost with its worker is recorded the same way. The client writes each finished task to
``DIR/samples/<key>.csv`` (or ``<key>.failed.json``) atomically, so an interrupted campaign
keeps what finished and ``--resume`` skips it.

Outputs in DIR: ``samples.csv`` (one row per sample x controller: the drawn parameters and the
metrics), ``failures.csv``, ``summary.csv`` (per controller and metric: median, 5th and 95th
percentiles), ``claims.csv`` (each paper claim per sample), ``boxplots.png``, ``SUMMARY.md`` and
``campaign.json`` (the settings, checked by ``--resume``).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import re
import sys
import time
import traceback
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import pandas as pd

from .argtypes import integer, number

__all__ = [
    "PARAMETER_RANGES",
    "METRICS",
    "MonteCarloConfig",
    "MonteCarloError",
    "ClusterError",
    "MonteCarloOutcome",
    "Sample",
    "draw_sample",
    "run_montecarlo",
    "summarize",
    "sample_claims",
    "add_montecarlo_arguments",
    "run_montecarlo_from_args",
    "check_scheduler_address",
]

#: Uniform ranges of the drawn plant parameters: relative errors [1] of the masses (±20 %) and
#: frictions (±40 %) against the controllers' nominal model, absolute leg-length errors [m] (±0.3 mm).
PARAMETER_RANGES: Mapping[str, tuple[float, float]] = {
    "platform_mass_error": (-0.2, 0.2),      # [1]
    "carriage_mass_error": (-0.2, 0.2),      # [1]
    "rotor_mass_error": (-0.2, 0.2),         # [1]
    "leg_mass_error": (-0.2, 0.2),           # [1]
    "viscous_friction_error": (-0.4, 0.4),   # [1]
    "coulomb_friction_error": (-0.4, 0.4),   # [1]
    "leg_length_error_1": (-3e-4, 3e-4),     # [m]
    "leg_length_error_2": (-3e-4, 3e-4),     # [m]
    "leg_length_error_3": (-3e-4, 3e-4),     # [m]
}

#: Metrics of one (sample, controller), in the column order of ``samples.csv``.
METRICS = ("rmse_m", "max_error_m", "force_noise_rms_N", "force_peak_N", "load_peak_error_m",
           "load_settling_time_s")
TRACKING_TRAJECTORIES = ("triangle", "circle")
PAPER_DEFAULT_OUT = "results/paper"  # the campaign parser's --out default (the paper campaign's)
DEFAULT_OUT = "results/montecarlo"
NOISE_SEED_LIMIT = 2**31 - 1  # the plant's seed parameter range [0, 2^31 - 1]
_SCHEDULER = re.compile(r"^(?P<scheme>tcp|tls)://(?P<host>\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(?P<port>\d+)$")


class MonteCarloError(ValueError):
    """A campaign setting is invalid (the message names the setting, its value and what is allowed)."""


class ClusterError(RuntimeError):
    """The Dask cluster could not be started."""


# -- draws -----------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Sample:
    """One drawn plant: its index, the plant parameter values and the seed of its sensor noise."""

    index: int
    parameters: Mapping[str, float]
    noise_seed: int


def draw_sample(seed: int, index: int,
                ranges: Mapping[str, tuple[float, float]] = PARAMETER_RANGES) -> Sample:
    """The plant of sample ``index`` of a campaign seeded with ``seed`` (independent of N).

    Examples
    --------
    >>> a, b = draw_sample(0, 3), draw_sample(0, 3)
    >>> a == b and abs(a.parameters["platform_mass_error"]) <= 0.2
    True
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    values = {name: float(rng.uniform(low, high)) for name, (low, high) in ranges.items()}
    return Sample(index, values, int(rng.integers(0, NOISE_SEED_LIMIT, endpoint=True)))


# -- settings --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class MonteCarloConfig:
    """Settings of a campaign.

    Attributes
    ----------
    samples : int
        Number of drawn plants N (>= 1).
    controllers : sequence of str
        Controllers run on every plant (``ctc``, ``gpc``, ``rgpc``).
    trajectory : str
        Tracking figure, ``triangle`` or ``circle``.
    max_acceleration : float
        Peak platform acceleration of the figure [m/s²].
    size : float
        Triangle edge / circle diameter [m].
    seed : int
        Seed of every draw (parameters and sensor-noise seeds).
    noise_variance : float
        Position-sensor noise variance of the noisy tracking run [m²].
    load_mass, load_time, load_stop_time : float
        Step load on the platform [kg], its time [s] and the end of the load run [s].
    ranges : mapping
        Plant parameter -> (low, high) of its uniform draw.
    overrides : mapping
        Sample index -> plant parameter values replacing the drawn ones (what-if studies, tests).
    fmu_dir : str
        Folder of the built FMUs (on the client).
    """

    samples: int
    controllers: Sequence[str] = ("ctc", "gpc", "rgpc")
    trajectory: str = "triangle"
    max_acceleration: float = 5.0
    size: float = 0.05
    seed: int = 0
    noise_variance: float = 1e-9
    load_mass: float = 1.0
    load_time: float = 0.1
    load_stop_time: float = 0.6
    ranges: Mapping[str, tuple[float, float]] = field(default_factory=lambda: dict(PARAMETER_RANGES))
    overrides: Mapping[int, Mapping[str, float]] = field(default_factory=dict)
    fmu_dir: str = "fmus"

    def validate(self) -> None:
        """Raise :class:`MonteCarloError` naming the first invalid setting."""
        from .scenarios import CONTROLLER_FMUS

        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or self.samples < 1:
            raise MonteCarloError(f"--samples = {self.samples!r} must be an integer >= 1")
        if not self.controllers:
            raise MonteCarloError("--controllers is empty; allowed: " + ", ".join(CONTROLLER_FMUS))
        unknown = [c for c in self.controllers if c not in CONTROLLER_FMUS]
        if unknown:
            raise MonteCarloError(f"--controllers: unknown controller(s) {', '.join(map(repr, unknown))}; "
                                  f"allowed: {', '.join(CONTROLLER_FMUS)}")
        if len(set(self.controllers)) != len(self.controllers):
            raise MonteCarloError(f"--controllers = {list(self.controllers)} names a controller twice")
        if self.trajectory not in TRACKING_TRAJECTORIES:
            raise MonteCarloError(f"--trajectory = {self.trajectory!r}; allowed: {', '.join(TRACKING_TRAJECTORIES)}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise MonteCarloError(f"--seed = {self.seed!r} must be an integer >= 0")
        for name, strict in (("max_acceleration", True), ("size", True), ("load_stop_time", True),
                             ("noise_variance", False), ("load_mass", False), ("load_time", False)):
            value = getattr(self, name)
            ok = isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
            if not ok or (value <= 0 if strict else value < 0):
                raise MonteCarloError(f"{name.replace('_', '-')} = {value!r} must be a finite number "
                                      f"{'>' if strict else '>='} 0")
        if self.load_stop_time <= self.load_time:
            raise MonteCarloError(f"load_stop_time = {self.load_stop_time!r} s must be after load_time = "
                                  f"{self.load_time!r} s")
        for name, bounds in self.ranges.items():
            low, high = bounds
            if not (math.isfinite(low) and math.isfinite(high) and low <= high):
                raise MonteCarloError(f"range of {name} = {bounds!r} must be finite with low <= high")
        folder = Path(self.fmu_dir)
        for file in self.fmu_files():
            if not (folder / file).is_file():
                raise MonteCarloError(f"{folder / file} not found: run `orthoglide build` (or `make fmus`) first")

    def fmu_files(self) -> list[str]:
        """The FMU file names a campaign needs (trajectory, plant, chosen controllers)."""
        from .scenarios import CONTROLLER_FMUS

        return (["TrajectoryGenerator.fmu", "OrthoglidePlant.fmu"]
                + [CONTROLLER_FMUS[c] for c in self.controllers if c in CONTROLLER_FMUS])

    def sample(self, index: int) -> Sample:
        """Sample ``index`` with its overrides applied."""
        drawn = draw_sample(self.seed, index, self.ranges)
        extra = self.overrides.get(index)
        if not extra:
            return drawn
        return Sample(index, {**drawn.parameters, **extra}, drawn.noise_seed)

    def identity(self) -> dict:
        """The settings that make two campaigns' samples comparable (not N, not the controllers)."""
        data = asdict(self)
        for name in ("samples", "controllers", "fmu_dir"):
            data.pop(name)
        data["ranges"] = {k: list(v) for k, v in self.ranges.items()}
        data["overrides"] = {str(k): dict(v) for k, v in sorted(self.overrides.items())}
        return data


def check_scheduler_address(address: str) -> str:
    """Return ``address`` if it reads ``tcp://host:port`` (or ``tls://``), else raise MonteCarloError."""
    match = _SCHEDULER.match(address.strip()) if isinstance(address, str) else None
    if match is None or not 1 <= int(match["port"]) <= 65535:
        raise MonteCarloError(f"--scheduler = {address!r} must read tcp://HOST:PORT (port 1..65535), "
                              "e.g. tcp://127.0.0.1:8786")
    return address.strip()


# -- worker side -----------------------------------------------------------------------------------
_WORKER_FMU_DIRS: dict[str, str] = {}  # bundle digest -> folder, per worker process


def _worker_fmu_dir(bundle: Mapping[str, bytes], digest: str) -> str:
    """Write the FMU bundle once per worker process (its local directory) and return the folder."""
    cached = _WORKER_FMU_DIRS.get(digest)
    if cached is not None and Path(cached).is_dir():
        return cached
    try:
        from distributed import get_worker

        base = Path(get_worker().local_directory)
    except (ImportError, ValueError):  # not on a Dask worker (called in-process)
        import tempfile

        base = Path(tempfile.gettempdir())
    folder = base / f"orthoglide-fmus-{digest[:16]}-{os.getpid()}"
    folder.mkdir(parents=True, exist_ok=True)
    for name, data in bundle.items():
        target = folder / name
        if not target.exists() or target.stat().st_size != len(data):
            tmp = folder / f".{name}.tmp"
            tmp.write_bytes(data)
            os.replace(tmp, target)
    _WORKER_FMU_DIRS[digest] = str(folder)
    return str(folder)


def _frame(result) -> pd.DataFrame:
    return pd.DataFrame(result.data, columns=result.columns)


def run_task(bundle: Mapping[str, bytes] | None, digest: str | None, task: Mapping) -> dict:
    """Worker: the three simulations of one (sample, controller); never raises.

    ``task`` holds ``sample``, ``controller``, ``parameters`` (plant parameter values),
    ``noise_seed`` and the campaign settings of :class:`MonteCarloConfig`. Returns
    ``{"ok": True, "row": {...}, "runs": 3}`` or ``{"ok": False, "stage": ..., "error": ..., "runs": k}``.
    """
    from . import metrics as M
    from .runner import run_scenario
    from .scenarios import Scenario, reference_trajectory

    stage, runs = "set-up", 0
    try:
        fmu_dir = _worker_fmu_dir(bundle, digest) if bundle is not None else task["fmu_dir"]
        params = {f"plant.{name}": value for name, value in task["parameters"].items()}
        tracking = Scenario(controller=task["controller"], trajectory=task["trajectory"],
                            max_acceleration=task["max_acceleration"], size=task["size"],
                            noise_variance=task["noise_variance"], seed=task["noise_seed"],
                            params=params, fmu_dir=fmu_dir)
        load = Scenario(controller=task["controller"], trajectory="hold", noise_variance=0.0,
                        load_mass=task["load_mass"], load_time=task["load_time"],
                        stop_time=task["load_stop_time"], params=params, fmu_dir=fmu_dir)
        results = {}
        for stage, scenario in (("tracking with noise", tracking),
                                ("tracking without noise", tracking.replace(noise_variance=0.0)),
                                ("load step", load)):
            runs += 1
            results[stage] = _frame(run_scenario(scenario, reuse_extraction=True))
        stage = "metrics"
        traj = reference_trajectory(tracking)
        row = M.run_metrics(results["tracking with noise"], trajectory=task["trajectory"],
                            controller=task["controller"], max_acceleration_mps2=task["max_acceleration"],
                            clean_df=results["tracking without noise"], t_start=traj.start_delay,
                            t_end=traj.end_time)
        peak, settling = M.load_step_metrics(results["load step"], task["load_time"])
    except Exception as err:  # one failed run must not lose the others
        return {"ok": False, "stage": stage, "runs": runs,
                "error": f"{type(err).__name__}: {err}".strip(),
                "traceback": traceback.format_exc(limit=4)}
    return {"ok": True, "runs": runs,
            "row": {"rmse_m": row.rmse_m, "max_error_m": row.max_error_m,
                    "force_noise_rms_N": row.force_noise_rms_N, "force_peak_N": row.force_peak_N,
                    "load_peak_error_m": peak, "load_settling_time_s": settling}}


# -- client side -----------------------------------------------------------------------------------
@dataclass
class MonteCarloOutcome:
    """What a campaign produced (tables as written) and how it ran.

    ``executed`` counts the tasks (sample x controller) computed by this call, ``skipped`` those
    found finished in ``samples/`` (``--resume``); ``runs`` the simulations started and
    ``runs_per_second`` their throughput over the compute phase.
    """

    out: Path
    samples: pd.DataFrame
    failures: pd.DataFrame
    summary: pd.DataFrame
    claims: pd.DataFrame
    executed: int
    skipped: int
    runs: int
    wall_time_s: float
    workers: int

    @property
    def runs_per_second(self) -> float:
        return self.runs / self.wall_time_s if self.wall_time_s > 0 else math.nan


def _task_key(index: int, controller: str) -> str:
    return f"s{index:06d}_{controller}"


def _writable(out: Path) -> None:
    try:
        out.mkdir(parents=True, exist_ok=True)
        probe = out / ".write-test"
        probe.write_text("")
        probe.unlink()
    except OSError as err:
        raise MonteCarloError(f"--out {str(out)!r} is not a writable folder: {err.strerror or err}") from None


def _prepare_out(config: MonteCarloConfig, out: Path, resume: bool) -> Path:
    """Check ``out``, record the settings; without ``resume`` forget previous samples."""
    from orchestration.results import atomic_write_text

    _writable(out)
    samples_dir = out / "samples"
    settings = out / "campaign.json"
    identity = config.identity()
    if resume and settings.exists():
        previous = json.loads(settings.read_text())
        changed = sorted(k for k in set(previous) | set(identity) if previous.get(k) != identity.get(k))
        if changed:
            detail = ", ".join(f"{k}: {previous.get(k)!r} then, {identity.get(k)!r} now" for k in changed)
            raise MonteCarloError(f"--resume: {out} holds a campaign with other settings ({detail}); "
                                  "use another --out or drop --resume")
    elif not resume and samples_dir.exists():
        for old in list(samples_dir.glob("s*_*.csv")) + list(samples_dir.glob("s*_*.failed.json")):
            old.unlink()
    samples_dir.mkdir(exist_ok=True)
    atomic_write_text(settings, json.dumps(identity, indent=2, sort_keys=True) + "\n")
    return samples_dir


def _bundle(config: MonteCarloConfig) -> tuple[dict[str, bytes], str]:
    folder = Path(config.fmu_dir)
    names = config.fmu_files() + (["manifest.json"] if (folder / "manifest.json").exists() else [])
    bundle = {name: (folder / name).read_bytes() for name in names}
    digest = hashlib.sha256()
    for name in sorted(bundle):
        digest.update(name.encode() + b"\0" + hashlib.sha256(bundle[name]).digest())
    return bundle, digest.hexdigest()


def _task(config: MonteCarloConfig, sample: Sample, controller: str) -> dict:
    return {"sample": sample.index, "controller": controller, "parameters": dict(sample.parameters),
            "noise_seed": sample.noise_seed, "trajectory": config.trajectory,
            "max_acceleration": float(config.max_acceleration), "size": float(config.size),
            "noise_variance": float(config.noise_variance), "load_mass": float(config.load_mass),
            "load_time": float(config.load_time), "load_stop_time": float(config.load_stop_time),
            "fmu_dir": config.fmu_dir}


def _labels(task: Mapping) -> dict:
    return {"sample": task["sample"], "controller": task["controller"], **task["parameters"],
            "noise_seed": task["noise_seed"]}


def _record(samples_dir: Path, task: Mapping, outcome: Mapping) -> None:
    """Write one finished task atomically: ``<key>.csv`` (one row) or ``<key>.failed.json``."""
    from orchestration.results import atomic_write_text

    key = _task_key(task["sample"], task["controller"])
    failed = samples_dir / f"{key}.failed.json"
    if outcome.get("ok"):
        row = pd.DataFrame([{**_labels(task), **outcome["row"]}])
        atomic_write_text(samples_dir / f"{key}.csv", row.to_csv(index=False, float_format="%.17g"))
        failed.unlink(missing_ok=True)
    else:
        record = {**_labels(task), "stage": outcome.get("stage", "worker"), "error": outcome.get("error", ""),
                  "traceback": outcome.get("traceback", "")}
        atomic_write_text(failed, json.dumps(record, indent=2, sort_keys=True) + "\n")


def _open_client(scheduler: str | None, workers: int | None, connect_timeout: float):
    """(client, cluster or None, number of workers)."""
    from distributed import Client, LocalCluster

    if scheduler is not None:
        address = check_scheduler_address(scheduler)
        try:
            client = Client(address, timeout=connect_timeout)
        except (OSError, TimeoutError) as err:
            raise MonteCarloError(f"--scheduler = {address!r}: cannot connect within {connect_timeout:g} s "
                                  f"({type(err).__name__}: {err})") from None
        return client, None, len(client.scheduler_info().get("workers", {}))
    n = workers or os.cpu_count() or 1
    try:
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None)
    except Exception as err:
        raise ClusterError(f"could not start a LocalCluster of {n} worker process(es): {type(err).__name__}: "
                           f"{err} (a script that starts a campaign needs `if __name__ == \"__main__\":`, "
                           "the worker processes import it)") from err
    try:
        client = Client(cluster)
    except BaseException:
        cluster.close()
        raise
    return client, cluster, n


def _compute(client, config: MonteCarloConfig, tasks: list[dict], samples_dir: Path,
             progress: bool) -> int:
    """Run ``tasks`` on ``client``, recording each as it finishes; the number of simulations started."""
    from distributed import as_completed
    from tqdm import tqdm

    bundle, digest = _bundle(config)
    [bundle_future] = client.scatter([bundle], broadcast=True)
    futures = {}
    for priority, task in enumerate(tasks):
        future = client.submit(run_task, bundle_future, digest, task, pure=False, priority=-priority)
        futures[future] = task
    runs = 0
    bar = tqdm(total=len(futures), desc="montecarlo", unit="task", file=sys.stderr,
               disable=not (progress and sys.stderr.isatty()))
    try:
        for future in as_completed(futures):
            task = futures[future]
            try:
                outcome = future.result()
            except Exception as err:  # the worker died or the task could not run there
                outcome = {"ok": False, "stage": "worker", "runs": 0, "error": f"{type(err).__name__}: {err}"}
            runs += int(outcome.get("runs", 0))
            _record(samples_dir, task, outcome)
            bar.update(1)
    except BaseException:
        client.cancel(list(futures))
        raise
    finally:
        bar.close()
    return runs


def _merge(config: MonteCarloConfig, samples_dir: Path) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The campaign's finished rows and failures (tasks of this N and these controllers only)."""
    names = list(config.ranges)
    rows, failures = [], []
    for i in range(config.samples):
        for c in config.controllers:
            key = _task_key(i, c)
            done, failed = samples_dir / f"{key}.csv", samples_dir / f"{key}.failed.json"
            if done.exists():
                rows.append(pd.read_csv(done))
            elif failed.exists():
                failures.append(json.loads(failed.read_text()))
    columns = ["sample", "controller", *names, "noise_seed", *METRICS]
    samples = pd.concat(rows, ignore_index=True)[columns] if rows else pd.DataFrame(columns=columns)
    fail_columns = ["sample", "controller", "stage", "error", *names, "noise_seed"]
    failed = pd.DataFrame([{k: f.get(k) for k in fail_columns} for f in failures], columns=fail_columns)
    return samples, failed


def _quantile(values: np.ndarray, q: float) -> float:
    """Linear-interpolated quantile that keeps ``inf`` (a run that never settled) meaningful."""
    x = np.sort(values[~np.isnan(values)])
    if x.size == 0:
        return math.nan
    pos = q * (x.size - 1)
    lo, hi = int(math.floor(pos)), int(math.ceil(pos))
    if x[lo] == x[hi] or pos == lo:
        return float(x[lo])
    return float(x[lo] + (x[hi] - x[lo]) * (pos - lo))


def summarize(samples: pd.DataFrame, controllers: Sequence[str]) -> pd.DataFrame:
    """Per controller and metric: number of samples, median, 5th and 95th percentiles.

    ``inf`` (a load step not settled within the run) is kept as a value: a percentile that falls
    among such samples is ``inf``.
    """
    rows = []
    for c in controllers:
        group = samples[samples["controller"] == c]
        for metric in METRICS:
            values = group[metric].to_numpy(dtype=float)
            rows.append({"controller": c, "metric": metric, "n": int(np.count_nonzero(~np.isnan(values))),
                         "median": _quantile(values, 0.5), "p05": _quantile(values, 0.05),
                         "p95": _quantile(values, 0.95)})
    return pd.DataFrame(rows, columns=["controller", "metric", "n", "median", "p05", "p95"])


def _claim_checks():
    from .report import ACCURACY_FACTOR, NOISE_FACTOR

    return (
        ("gpc_better_than_ctc", "GPC tracks better than CTC (lower RMSE)", ("ctc", "gpc"),
         lambda m: m["gpc"]["rmse_m"] < m["ctc"]["rmse_m"]),
        ("rgpc_better_than_ctc", "RGPC tracks better than CTC (lower RMSE)", ("ctc", "rgpc"),
         lambda m: m["rgpc"]["rmse_m"] < m["ctc"]["rmse_m"]),
        ("rgpc_less_noise", f"RGPC has far less noise on the forces ({NOISE_FACTOR:g}x below CTC and GPC)",
         ("ctc", "gpc", "rgpc"),
         lambda m: m["rgpc"]["force_noise_rms_N"] * NOISE_FACTOR < min(m["ctc"]["force_noise_rms_N"],
                                                                       m["gpc"]["force_noise_rms_N"])),
        ("rgpc_keeps_accuracy", f"RGPC keeps the tracking accuracy of GPC (RMSE within {ACCURACY_FACTOR:g}x)",
         ("gpc", "rgpc"), lambda m: m["rgpc"]["rmse_m"] <= ACCURACY_FACTOR * m["gpc"]["rmse_m"]),
        ("rgpc_slower_load", "RGPC rejects the 1 kg load step more slowly than GPC (longer settling)",
         ("gpc", "rgpc"), lambda m: m["rgpc"]["load_settling_time_s"] > m["gpc"]["load_settling_time_s"]),
    )


def sample_claims(samples: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """The paper's claims (DESIGN.md §6) per sample, and how often each holds.

    A claim is checked on a sample when every controller it names finished on that sample. The
    growth of the RMSE with the acceleration is not checked (one acceleration per campaign).
    Returns (per-sample table: ``sample`` and one boolean-or-empty column per claim; totals: claim,
    text, samples checked, samples where it holds, fraction).
    """
    checks = _claim_checks()
    per_sample = []
    for index, group in samples.groupby("sample", sort=True):
        by_controller = {row["controller"]: row for _, row in group.iterrows()}
        entry = {"sample": int(index)}
        for key, _, needs, check in checks:
            entry[key] = bool(check(by_controller)) if all(c in by_controller for c in needs) else None
        per_sample.append(entry)
    table = pd.DataFrame(per_sample, columns=["sample", *(c[0] for c in checks)])
    totals = []
    for key, text, _, _ in checks:
        column = table[key].dropna() if len(table) else pd.Series(dtype=object)
        holds = int(sum(bool(v) for v in column))
        totals.append({"claim": key, "text": text, "checked": int(len(column)), "holds": holds,
                       "fraction": holds / len(column) if len(column) else math.nan})
    return table, pd.DataFrame(totals, columns=["claim", "text", "checked", "holds", "fraction"])


_PLOT_LABELS = {"rmse_m": ("RMSE, eq. 22 as printed [mm]", 1e3), "max_error_m": ("max error [mm]", 1e3),
                "force_noise_rms_N": ("force noise RMS [N]", 1.0), "force_peak_N": ("force peak [N]", 1.0),
                "load_peak_error_m": ("load-step peak error [mm]", 1e3),
                "load_settling_time_s": ("load-step settling time [s]", 1.0)}


def plot_distributions(samples: pd.DataFrame, controllers: Sequence[str], out: Path) -> Path | None:
    """Box plots of every metric per controller (one panel per metric); None without samples."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    present = [c for c in controllers if (samples["controller"] == c).any()]
    if not present:
        return None
    fig = Figure(figsize=(12.0, 7.0), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 3).ravel()
    for ax, metric in zip(axes, METRICS):
        label, scale = _PLOT_LABELS[metric]
        data, names = [], []
        for c in present:
            v = samples.loc[samples["controller"] == c, metric].to_numpy(dtype=float) * scale
            finite = v[np.isfinite(v)]
            unsettled = v.size - finite.size
            data.append(finite if finite.size else np.array([np.nan]))
            names.append(c.upper() + (f"\n({unsettled} not settled)" if unsettled else ""))
        ax.boxplot(data, tick_labels=names, showfliers=True)
        allv = np.concatenate([d[np.isfinite(d)] for d in data]) if data else np.array([])
        if allv.size and allv.min() > 0 and allv.max() / allv.min() > 20:
            ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, axis="y", alpha=0.3)
    n = samples["sample"].nunique()
    fig.suptitle(f"Monte Carlo robustness: distributions over {n} drawn plant(s)")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, format="png", dpi=110)
    return out


def _short_error(text) -> str:
    """The first line of an error and, if the FMU logged one, its first error line (the reason)."""
    lines = [line.strip() for line in str(text or "").splitlines() if line.strip()]
    if not lines:
        return ""
    reason = next((line for line in lines[1:] if line.startswith(("[ERROR]", "[FATAL]"))), None)
    return lines[0] + (f" -- {reason}" if reason else "")


def _write_summary_md(out: Path, config: MonteCarloConfig, samples: pd.DataFrame, failures: pd.DataFrame,
                      summary: pd.DataFrame, totals: pd.DataFrame, figure: Path | None) -> Path:
    from orchestration.results import atomic_write_text

    from .report import markdown_table

    ranges = ", ".join(f"`{k}` in [{lo:g}, {hi:g}]" for k, (lo, hi) in config.ranges.items())
    finished = samples.groupby("controller").size().to_dict() if len(samples) else {}
    lines = [
        "# Monte Carlo robustness campaign", "",
        f"{config.samples} drawn plant(s) x {len(config.controllers)} controller(s) "
        f"({', '.join(c.upper() for c in config.controllers)}); {config.trajectory} of size "
        f"{config.size * 1e3:g} mm at a peak acceleration of {config.max_acceleration:g} m/s²; seed {config.seed}.",
        "",
        "Each plant differs from the controllers' nominal model by uniformly drawn parameters: " + ranges
        + " (relative errors [1], leg-length errors [m]). Sample i's draw comes from "
        "`default_rng(SeedSequence(seed, spawn_key=(i,)))` and does not depend on the number of samples; "
        "it also draws the seed of the sample's sensor noise.", "",
        f"Per plant and controller: the tracking run with position-sensor noise (variance "
        f"{config.noise_variance:g} m²) and without (force noise = RMS difference of the forces), and a "
        f"noise-free hold run with a {config.load_mass:g} kg step load at {config.load_time:g} s "
        "(settling to within max(5 % of the peak, 2 µm) of the joint-error norm; inf: not settled "
        f"by {config.load_stop_time:g} s). RMSE is eq. 22 as printed (a mean of norms divided by 3).", "",
        "Finished: " + (", ".join(f"{c.upper()} {finished.get(c, 0)}/{config.samples}" for c in config.controllers))
        + f"; failed tasks: {len(failures)}.", "",
        "## How often the paper's claims hold", "",
        "| claim | holds in | of samples | fraction |", "|---|---|---|---|",
    ]
    for _, t in totals.iterrows():
        fraction = f"{t['fraction'] * 100:.0f} %" if t["checked"] else "not measured"
        lines.append(f"| {t['text']} | {t['holds']} | {t['checked']} | {fraction} |")
    lines += ["", "(The growth of the RMSE with the acceleration is a claim over accelerations: see the paper "
              "campaign.)", "", "## Distributions (median, 5th and 95th percentiles)", "",
              markdown_table(summary, {"median": ".4g", "p05": ".4g", "p95": ".4g"}), ""]
    if figure is not None:
        lines += [f"![Distributions per controller]({figure.name})", ""]
    if len(failures):
        lines += ["## Failed tasks", "", "Each with the sample's parameters in `failures.csv`.", ""]
        lines += [f"- sample {int(f['sample'])}, {f['controller']} ({f['stage']}): {_short_error(f['error'])}"
                  for _, f in failures.iterrows()]
        lines += [""]
    lines += ["Files: `samples.csv` (one row per sample x controller), `summary.csv`, `claims.csv` (each claim "
              "per sample), `failures.csv`, `boxplots.png`, `campaign.json` (settings), `samples/` (one file per "
              "finished task; `--resume` skips them).", ""]
    path = out / "SUMMARY.md"
    atomic_write_text(path, "\n".join(lines))
    return path


def _write_tables(config: MonteCarloConfig, out: Path, samples_dir: Path):
    from orchestration.results import atomic_write_text

    samples, failures = _merge(config, samples_dir)
    summary = summarize(samples, config.controllers)
    claims, totals = sample_claims(samples)
    for name, df in (("samples.csv", samples), ("failures.csv", failures), ("summary.csv", summary),
                     ("claims.csv", claims)):
        atomic_write_text(out / name, df.to_csv(index=False, float_format="%.10g"))
    figure = plot_distributions(samples, config.controllers, out / "boxplots.png")
    _write_summary_md(out, config, samples, failures, summary, totals, figure)
    return samples, failures, summary, claims


def run_montecarlo(config: MonteCarloConfig, out: str | Path = DEFAULT_OUT, *, scheduler: str | None = None,
                   workers: int | None = None, resume: bool = False, progress: bool = True, client=None,
                   connect_timeout: float = 10.0) -> MonteCarloOutcome:
    """Run the campaign ``config`` into ``out`` and write its tables, figure and SUMMARY.md.

    Parameters
    ----------
    config : MonteCarloConfig
        The campaign.
    out : path
        Output folder (created).
    scheduler : str, optional
        Address ``tcp://host:port`` of an existing Dask scheduler; default: a LocalCluster.
    workers : int, optional
        Worker processes of the LocalCluster (default: the machine's cores); ignored with
        ``scheduler`` or ``client``.
    resume : bool
        Keep the tasks already finished in ``out/samples/`` (the settings must match) and compute
        only the others; without it, previous samples in ``out`` are discarded.
    progress : bool
        Show a progress bar (on a terminal).
    client : distributed.Client, optional
        Use this client (its cluster stays open).
    connect_timeout : float
        Seconds to wait for ``scheduler`` [s].

    Raises
    ------
    MonteCarloError
        For an invalid setting, an unwritable ``out`` or an unreachable scheduler.
    """
    config.validate()
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, int) or workers < 1):
        raise MonteCarloError(f"--workers = {workers!r} must be an integer >= 1")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    out = Path(out)
    samples_dir = _prepare_out(config, out, resume)
    tasks, skipped = [], 0
    for i in range(config.samples):
        sample = config.sample(i)
        for c in config.controllers:
            if resume and (samples_dir / f"{_task_key(i, c)}.csv").exists():
                skipped += 1
            else:
                tasks.append(_task(config, sample, c))
    runs, wall, n_workers = 0, 0.0, 0
    try:
        if tasks:
            own = client is None
            if own:
                client, cluster, n_workers = _open_client(scheduler, workers, connect_timeout)
            else:
                cluster, n_workers = None, len(client.scheduler_info().get("workers", {}))
            try:
                start = time.perf_counter()
                runs = _compute(client, config, tasks, samples_dir, progress)
                wall = time.perf_counter() - start
            finally:
                if own:
                    client.close()
                    if cluster is not None:
                        cluster.close()
    finally:  # also on Ctrl-C: the finished tasks are in the tables
        samples, failures, summary, claims = _write_tables(config, out, samples_dir)
    return MonteCarloOutcome(out, samples, failures, summary, claims, executed=len(tasks), skipped=skipped,
                             runs=runs, wall_time_s=wall, workers=n_workers)


# -- command line ----------------------------------------------------------------------------------
def add_montecarlo_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the options of ``campaign montecarlo`` to the ``campaign`` parser (which has --out, --fmus)."""
    from .scenarios import CONTROLLER_FMUS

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
                       help="existing Dask scheduler tcp://host:port (default: a LocalCluster)")
    group.add_argument("--seed", type=integer("--seed", 0), default=0, help="seed of the draws (default: 0)")
    group.add_argument("--resume", action="store_true", help="keep the finished samples in --out and "
                       "compute only the others")
    group.add_argument("--workers", type=integer("--workers", 1), default=None,
                       help="LocalCluster worker processes (default: the machine's cores)")


def run_montecarlo_from_args(args: argparse.Namespace) -> int:
    """Run ``campaign montecarlo`` from parsed arguments; 0 on success, 1 if a task failed, 2 on usage errors."""
    from .scenarios import CONTROLLER_FMUS

    out = getattr(args, "out", None)
    if out in (None, PAPER_DEFAULT_OUT):
        out = DEFAULT_OUT
    try:
        if getattr(args, "samples", None) is None:
            raise MonteCarloError("campaign montecarlo needs --samples N (N >= 1)")
        config = MonteCarloConfig(samples=args.samples, controllers=tuple(args.controllers or CONTROLLER_FMUS),
                                  trajectory=args.trajectory, max_acceleration=args.max_acceleration,
                                  seed=args.seed, fmu_dir=getattr(args, "fmus", "fmus"))
        if args.scheduler is not None and args.workers is not None:
            print("orthoglide campaign: note: --workers is ignored with --scheduler", file=sys.stderr)
        result = run_montecarlo(config, out, scheduler=args.scheduler, workers=args.workers,
                                resume=args.resume)
    except MonteCarloError as err:
        print(f"orthoglide campaign: error: {err}", file=sys.stderr)
        return 2
    except ClusterError as err:
        print(f"orthoglide campaign: error: {err}", file=sys.stderr)
        return 1
    done = len(result.samples)
    print(f"{done} finished, {len(result.failures)} failed, {result.skipped} resumed of "
          f"{config.samples * len(config.controllers)} tasks; {result.runs} runs on {result.workers} worker(s) "
          f"in {result.wall_time_s:.1f} s ({result.runs_per_second:.2f} runs/s)")
    print(f"summary: {Path(out) / 'SUMMARY.md'}")
    return 1 if len(result.failures) else 0
