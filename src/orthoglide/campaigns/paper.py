"""The paper's experiments (§5-6) as one campaign: runs in parallel processes, then the tables,
the figures and a report that sets each claim of the paper beside what was measured.

Runs (each a :class:`~orthoglide.simulation.scenarios.Scenario` through the FMPy master):

- tracking: triangle and circle at peak accelerations 1..5 m/s², CTC/GPC/RGPC, with the paper-style
  uncertainty and friction, once with the sensor noise (variance 1e-9 m²) and once without, so that
  the control-signal noise is the RMS difference of the forces between the two;
- disturbance: the 1 kg step load on the platform held at rest, per controller (with and without
  noise; the settling time is measured on the noise-free run);
- trade-off (§6): RGPC designs over a few Youla templates, each on the 5 m/s² triangle (noise on the
  forces, tracking) and on the load step (settling).

Besides the runs, the delay-0 designs are analysed on the linear model (:mod:`..analysis.loops`):
the §5.2 Bode comparison, the Youla templates of Fig. 9 and the noise sensitivity.
"""

from __future__ import annotations

import dataclasses
import json
import math
import multiprocessing
import traceback
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping

import numpy as np
import pandas as pd

from orchestration.results import atomic_write_text, ensure_writable_folder
from orthoglide_model.parameters import NOMINAL_FORCE

from ..analysis.force_metrics import force_excess_share
from ..analysis.load_step import load_step_metrics
from ..analysis.table import metrics_table, run_metrics
from ..progress import progress_callback
from ..simulation.scenarios import Scenario, reference_trajectory

__all__ = ["RunJob", "paper_jobs", "run_jobs", "run_paper_campaign", "TRADEOFF_SETTINGS",
           "ACCELERATIONS", "CONTROLLERS", "SHAPES", "LOAD_MASS", "LOAD_TIME"]

ACCELERATIONS = (1.0, 2.0, 3.0, 4.0, 5.0)  # peak platform acceleration [m/s²]
CONTROLLERS = ("ctc", "gpc", "rgpc")
SHAPES = ("triangle", "circle")
LOAD_MASS = 1.0  # [kg], paper §6
LOAD_TIME = 0.1  # [s]
LOAD_STOP = 0.6  # [s]
TRADEOFF_ACCELERATION = 5.0  # [m/s²]

def _envelopes(factor: float) -> dict:
    """The default y/d step envelopes with every time multiplied by ``factor`` (slower if > 1)."""
    from orthoglide_control.designs import DEFAULTS

    def scaled(bounds):
        return tuple((t * factor if math.isfinite(t) else t, v) for t, v in bounds)
    defaults = DEFAULTS[("rgpc", 0)]
    return {"yd_upper": scaled(defaults["yd_upper"]), "yd_lower": scaled(defaults["yd_lower"])}


# RGPC templates of the trade-off table (paper §6: the envelopes set the compromise between the
# noise on the forces and the disturbance rejection): label -> overrides of designs.design
TRADEOFF_SETTINGS: Mapping[str, Callable[[], dict]] = {
    "|u|<=3": lambda: {"noise_bound": 3.0},
    "|u|<=4.5 (default)": lambda: {},
    "|u|<=8": lambda: {"noise_bound": 8.0},
    "|u|<=15": lambda: {"noise_bound": 15.0},
    "|u|<=40": lambda: {"noise_bound": 40.0},
    "|u|<=4.5, D pole 0.8": lambda: {"D_pole": 0.8},
    "y/d envelope 2x slower, |u|<=2.5": lambda: {**_envelopes(2.0), "noise_bound": 2.5},
    "y/d envelope 0.7x (faster), |u|<=15": lambda: {**_envelopes(0.7), "noise_bound": 15.0},
}


@dataclass(frozen=True)
class RunJob:
    """One simulation of the campaign: a file key, its scenario and labels for the tables."""

    key: str
    scenario: Scenario
    labels: Mapping[str, object] = field(default_factory=dict)


def _tracking_jobs(fmu_dir: str, accelerations) -> list[RunJob]:
    jobs = []
    for shape in SHAPES:
        for a in accelerations:
            for controller in CONTROLLERS:
                for noisy in (True, False):
                    key = f"{shape}_{controller}_a{a:g}_{'noisy' if noisy else 'clean'}"
                    sc = Scenario(controller=controller, trajectory=shape, max_acceleration=a,
                                  noise_variance=1e-9 if noisy else 0.0, fmu_dir=fmu_dir)
                    jobs.append(RunJob(key, sc, {"group": "tracking", "trajectory": shape,
                                                 "controller": controller, "max_acceleration": a,
                                                 "noisy": noisy}))
    return jobs


def _load_scenario(controller: str, fmu_dir: str, noisy: bool, params=None) -> Scenario:
    return Scenario(controller=controller, trajectory="hold", noise_variance=1e-9 if noisy else 0.0,
                    load_mass=LOAD_MASS, load_time=LOAD_TIME, stop_time=LOAD_STOP, fmu_dir=fmu_dir,
                    params=params or {})


def _load_jobs(fmu_dir: str) -> list[RunJob]:
    return [RunJob(f"load_{c}_{'noisy' if noisy else 'clean'}", _load_scenario(c, fmu_dir, noisy),
                   {"group": "load", "controller": c, "noisy": noisy})
            for c in CONTROLLERS for noisy in (True, False)]


def write_tradeoff_designs(folder: Path) -> dict[str, str | None]:
    """Design every RGPC trade-off setting; label -> JSON path, or None with the reason logged."""
    from orthoglide_control.builtin import builtin_design
    from orthoglide_control.designs import design
    from orthoglide_control.youla import YoulaDesignError

    folder.mkdir(parents=True, exist_ok=True)
    paths: dict[str, str | None] = {}
    reasons = {}
    for i, (label, overrides) in enumerate(TRADEOFF_SETTINGS.items()):
        settings = overrides()
        try:  # the default setting is the committed built-in design, the others are solved here
            rst = design("rgpc", **settings) if settings else builtin_design("rgpc")
        except YoulaDesignError as err:
            paths[label], reasons[label] = None, str(err)
            continue
        path = folder / f"rgpc_setting{i}.json"
        path.write_text(rst.to_json())
        paths[label] = str(path.resolve())
    (folder / "infeasible.json").write_text(json.dumps(reasons, indent=2))
    return paths


def _tradeoff_jobs(fmu_dir: str, designs: Mapping[str, str | None]) -> list[RunJob]:
    jobs = []
    for i, (label, path) in enumerate(designs.items()):
        if path is None:
            continue
        params = {"controller.rst_file": path}
        for noisy in (True, False):
            sc = Scenario(controller="rgpc", trajectory="triangle", max_acceleration=TRADEOFF_ACCELERATION,
                          noise_variance=1e-9 if noisy else 0.0, fmu_dir=fmu_dir, params=params)
            jobs.append(RunJob(f"tradeoff{i}_triangle_{'noisy' if noisy else 'clean'}", sc,
                               {"group": "tradeoff", "setting": label, "noisy": noisy, "run": "triangle"}))
        jobs.append(RunJob(f"tradeoff{i}_load_clean", _load_scenario("rgpc", fmu_dir, False, params),
                           {"group": "tradeoff", "setting": label, "noisy": False, "run": "load"}))
    return jobs


def paper_jobs(fmu_dir: str, designs_dir: Path, quick: bool = False) -> tuple[list[RunJob], dict]:
    """Every run of the paper campaign (``quick``: accelerations 1 and 5 only)."""
    accelerations = (1.0, 5.0) if quick else ACCELERATIONS
    designs = write_tradeoff_designs(designs_dir)
    jobs = _tracking_jobs(fmu_dir, accelerations) + _load_jobs(fmu_dir) + _tradeoff_jobs(fmu_dir, designs)
    return jobs, designs


def _run_one(job: RunJob, runs_dir: str) -> tuple[str, str | None]:
    """Worker: simulate one job into ``runs_dir/<key>.csv``; returns (key, error or None)."""
    from ..simulation.runner import run_scenario

    try:
        run_scenario(job.scenario, Path(runs_dir) / f"{job.key}.csv", reuse_extraction=True)
    except Exception as err:  # one failed run must not lose the others
        return job.key, f"{type(err).__name__}: {err}\n{traceback.format_exc(limit=3)}"
    return job.key, None


def run_jobs(jobs: list[RunJob], runs_dir: Path, workers: int = 2,
             progress: Callable[[int, int], None] | None = None) -> dict[str, str | None]:
    """Run ``jobs`` over ``workers`` processes; key -> error message (None when it succeeded)."""
    if not (isinstance(workers, int) and workers >= 1):
        raise ValueError(f"jobs = {workers!r} must be an integer >= 1")
    runs_dir.mkdir(parents=True, exist_ok=True)
    status: dict[str, str | None] = {}
    if workers == 1:
        for job in jobs:
            key, error = _run_one(job, str(runs_dir))
            status[key] = error
            if progress:
                progress(len(status), len(jobs))
        return status
    context = multiprocessing.get_context("spawn")  # clean interpreters: each loads its own FMUs
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        futures = [pool.submit(_run_one, job, str(runs_dir)) for job in jobs]
        for future in as_completed(futures):
            key, error = future.result()
            status[key] = error
            if progress:
                progress(len(status), len(jobs))
    return status


# -- analysis ------------------------------------------------------------------------------------
def _read(runs_dir: Path, key: str) -> pd.DataFrame:
    return pd.read_csv(runs_dir / f"{key}.csv")


def tracking_table(jobs: list[RunJob], runs_dir: Path, ok: set[str]) -> pd.DataFrame:
    rows = []
    for job in jobs:
        lab = job.labels
        if lab.get("group") != "tracking" or not lab["noisy"]:
            continue
        clean_key = job.key.replace("_noisy", "_clean")
        if job.key not in ok or clean_key not in ok:
            continue
        traj = reference_trajectory(job.scenario)
        rows.append(run_metrics(_read(runs_dir, job.key), trajectory=lab["trajectory"],
                                controller=lab["controller"], max_acceleration_mps2=lab["max_acceleration"],
                                clean_df=_read(runs_dir, clean_key), t_start=traj.start_delay,
                                t_end=traj.end_time))
    return metrics_table(rows)


def force_excess_table(jobs: list[RunJob], runs_dir: Path, ok: set[str],
                       limit: float = NOMINAL_FORCE) -> pd.DataFrame:
    """Per controller, the share of samples of the noisy tracking runs with a force beyond ``limit`` [N]."""
    shares: dict[str, list[float]] = {}
    for job in jobs:
        lab = job.labels
        if lab.get("group") == "tracking" and lab["noisy"] and job.key in ok:
            shares.setdefault(lab["controller"], []).append(force_excess_share(_read(runs_dir, job.key), limit))
    return pd.DataFrame([{"controller": c, "force_limit_N": limit, "share_of_samples_above": float(np.mean(v))}
                         for c, v in shares.items()])


def disturbance_table(runs_dir: Path, ok: set[str]) -> pd.DataFrame:
    rows = []
    for c in CONTROLLERS:
        key = f"load_{c}_clean"
        if key not in ok:
            continue
        peak, settling = load_step_metrics(_read(runs_dir, key), LOAD_TIME)
        rows.append({"controller": c, "load_mass_kg": LOAD_MASS, "peak_error_m": peak,
                     "settling_time_s": settling})
    return pd.DataFrame(rows, columns=["controller", "load_mass_kg", "peak_error_m", "settling_time_s"])


def tradeoff_table(designs: Mapping[str, str | None], jobs: list[RunJob], runs_dir: Path,
                   ok: set[str]) -> pd.DataFrame:
    rows = []
    index = {label: i for i, label in enumerate(designs)}
    for label, path in designs.items():
        i = index[label]
        keys = [f"tradeoff{i}_triangle_noisy", f"tradeoff{i}_triangle_clean", f"tradeoff{i}_load_clean"]
        if path is None or not all(k in ok for k in keys):
            rows.append({"setting": label, "feasible": path is not None, "force_noise_rms_N": math.nan,
                         "settling_time_s": math.nan, "rmse_m": math.nan, "load_peak_error_m": math.nan})
            continue
        job = next(j for j in jobs if j.key == keys[0])
        traj = reference_trajectory(job.scenario)
        run = run_metrics(_read(runs_dir, keys[0]), trajectory="triangle", controller="rgpc",
                          max_acceleration_mps2=TRADEOFF_ACCELERATION, clean_df=_read(runs_dir, keys[1]),
                          t_start=traj.start_delay, t_end=traj.end_time)
        peak, settling = load_step_metrics(_read(runs_dir, keys[2]), LOAD_TIME)
        rows.append({"setting": label, "feasible": True, "force_noise_rms_N": run.force_noise_rms_N,
                     "settling_time_s": settling, "rmse_m": run.rmse_m, "load_peak_error_m": peak})
    return pd.DataFrame(rows)


def draw_figures(out: Path, runs_dir: Path, ok: set[str], metrics: pd.DataFrame,
                 tradeoff: pd.DataFrame) -> dict[str, Path]:
    from ..analysis import plots as P

    figures = {}
    for shape in SHAPES:
        keys = {c: f"{shape}_{c}_a5_noisy" for c in CONTROLLERS}
        if all(k in ok for k in keys.values()):
            runs = {c: _read(runs_dir, k) for c, k in keys.items()}
            figures[f"paths_{shape}"] = P.plot_workspace_paths(runs, out / f"fig10_paths_{shape}.png")
            figures[f"errors_{shape}"] = P.plot_tracking_errors(runs, out / f"fig11_errors_{shape}.png")
            clean = {c: _read(runs_dir, k.replace("_noisy", "_clean")) for c, k in keys.items()}
            figures[f"noise_{shape}"] = P.plot_force_noise(runs, clean, out / f"fig13_force_noise_{shape}.png")
    if len(metrics):
        figures["rmse"] = P.plot_rmse_vs_acceleration(metrics, out / "fig12_rmse_vs_acceleration.png")
    load = {c: _read(runs_dir, f"load_{c}_clean") for c in CONTROLLERS if f"load_{c}_clean" in ok}
    if load:
        figures["load"] = P.plot_load_step(load, LOAD_TIME, out / "fig14_load_step.png")
    feasible = tradeoff[tradeoff["feasible"] & tradeoff["force_noise_rms_N"].notna()] if len(tradeoff) else tradeoff
    if len(feasible):
        figures["tradeoff"] = P.plot_tradeoff(feasible, out / "rgpc_tradeoff.png")
    return figures


def _tables(all_jobs: list[RunJob], designs, runs_dir: Path, ok: set[str]) -> dict[str, pd.DataFrame]:
    return {"metrics": tracking_table(all_jobs, runs_dir, ok), "disturbance": disturbance_table(runs_dir, ok),
            "tradeoff": tradeoff_table(designs, all_jobs, runs_dir, ok)}


def _cross_check(all_jobs: list[RunJob], designs, out: Path, fmu_dir: str, flavour: str, jobs: int,
                 tables: dict[str, pd.DataFrame]) -> tuple[str, dict[str, str]]:
    """Run every job again with the other flavour's FMUs into ``runs_<flavour>/``; the REPORT section
    and the failures (keys prefixed with the flavour)."""
    from ..analysis.cross_check import cross_check_markdown
    from ..analysis.report import markdown_table
    from ..simulation.flavours import flavour_dir, other_flavour

    other = other_flavour(flavour)
    other_dir = flavour_dir(fmu_dir, other)
    other_jobs = [dataclasses.replace(job, scenario=job.scenario.replace(fmu_dir=other_dir)) for job in all_jobs]
    runs_dir = out / f"runs_{other}"
    print(f"cross-check: {len(other_jobs)} runs with the {other} FMUs ({other_dir}) -> {runs_dir}")
    status = run_jobs(other_jobs, runs_dir, jobs, progress=progress_callback("cross-check", unit="run", lines=True))
    ok = {k for k, e in status.items() if e is None}
    other_tables = _tables(other_jobs, designs, runs_dir, ok)
    pairs = {name: (tables[name], other_tables[name]) for name in tables}
    failures = {f"{other}:{k}": e for k, e in status.items() if e is not None}
    return cross_check_markdown(pairs, (flavour, other), markdown_table), failures


def _require_fmus(fmu_dir: str) -> None:
    """Every FMU the campaign runs must exist: a missing build is a usage error, before any run."""
    from ..simulation.scenarios import CONTROLLER_FMUS

    names = ("TrajectoryGenerator.fmu", "OrthoglidePlant.fmu", *CONTROLLER_FMUS.values())
    missing = [n for n in names if not (Path(fmu_dir) / n).is_file()]
    if missing:
        raise ValueError(f"{', '.join(missing)} not found in {fmu_dir}: run "
                         "`orthoglide build` (or `make fmus`) first")


def run_paper_campaign(out: str | Path = "results/paper", jobs: int = 2, fmu_dir: str = "fmus",
                       quick: bool = False, flavour: str = "python", cross_check: bool = True) -> Path:
    """Run the campaign into ``out`` and return the path of ``REPORT.md``.

    ``fmu_dir`` is the build folder (``orthoglide build --out``); ``flavour`` picks the FMUs whose
    runs make the report (``python``: ``fmu_dir``, ``native``: ``fmu_dir/native``). With
    ``cross_check`` every run is repeated with the other flavour and REPORT.md compares the metrics.
    """
    from ..analysis.loops import write_loop_analysis
    from ..analysis.report import write_report
    from ..simulation.flavours import flavour_dir

    out = ensure_writable_folder(out)  # an unwritable folder fails here, before any run
    _require_fmus(flavour_dir(fmu_dir, flavour))
    runs_dir = out / "runs"
    all_jobs, designs = paper_jobs(flavour_dir(fmu_dir, flavour), out / "designs", quick=quick)
    print(f"{len(all_jobs)} runs ({flavour} FMUs) on {jobs} process(es) -> {runs_dir}")
    status = run_jobs(all_jobs, runs_dir, jobs, progress=progress_callback("campaign", unit="run", lines=True))
    ok = {k for k, e in status.items() if e is None}
    failures = {k: e for k, e in status.items() if e is not None}
    tables = _tables(all_jobs, designs, runs_dir, ok)
    metrics, disturbance, tradeoff = tables["metrics"], tables["disturbance"], tables["tradeoff"]
    excess = force_excess_table(all_jobs, runs_dir, ok)
    for name, table in tables.items():
        atomic_write_text(out / f"{name}.csv", table.to_csv(index=False, float_format="%.9g"))
    figures = draw_figures(out, runs_dir, ok, metrics, tradeoff)
    loops = write_loop_analysis(out)  # §5.2 Bode comparison, Fig. 9, noise sensitivity (linear model)
    infeasible = json.loads((out / "designs" / "infeasible.json").read_text())
    section = None
    if cross_check:
        section, other_failures = _cross_check(all_jobs, designs, out, fmu_dir, flavour, jobs, tables)
        failures.update(other_failures)
    return write_report(out, metrics, disturbance, tradeoff, figures, failures, infeasible, quick=quick,
                        force_excess=excess, loops=loops, cross_check=section)
