"""One closed-loop run as a Python object: :func:`run` simulates a scenario and returns a
:class:`Run` (its data as a :class:`pandas.DataFrame` with units, its metrics, its figure, its
CSV); :meth:`Run.from_csv` reads back a result CSV with its side-car."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
from typing import Callable, Iterable

from ..errors import ScenarioError
from ..simulation.scenarios import Scenario

__all__ = ["Run", "run", "scenario_of"]

_NOISE_PARAMS = ("plant.position_noise_variance", "plant.velocity_noise_variance")


def scenario_of(scenario: Scenario | None = None, flavour: str = "python", **settings) -> Scenario:
    """The :class:`~orthoglide.simulation.scenarios.Scenario` of ``scenario`` (default: the default
    scenario) with ``settings`` replacing its fields, the FMUs of ``flavour``.

    Parameters
    ----------
    scenario : Scenario or None
        The starting scenario.
    flavour : str
        ``python`` (the pythonfmu FMUs of ``fmu_dir``) or ``native`` (``fmu_dir/native``).
    **settings
        Fields of the scenario (``controller``, ``trajectory``, ``max_acceleration`` [m/s²],
        ``size`` [m], ``noise_variance`` [m²], ``seed``, ``load_mass`` [kg], ``load_time`` [s],
        ``uncertainty``, ``stop_time`` [s], ``exchange``, ``params``, ``fmu_dir``, ...).

    Raises
    ------
    ScenarioError
        For a name that is no field of the scenario, or a flavour that is not one.
    """
    from ..simulation.flavours import FLAVOURS, flavour_dir

    fields = [f.name for f in dataclasses.fields(Scenario)]
    unknown = sorted(set(settings) - set(fields))
    if unknown:
        raise ScenarioError(f"unknown scenario setting(s) {unknown}; allowed: {', '.join(fields)}")
    if flavour not in FLAVOURS:
        raise ScenarioError(f"flavour = {flavour!r}; allowed: {', '.join(FLAVOURS)}")
    base = scenario if scenario is not None else Scenario()
    if "params" in settings:
        settings["params"] = dict(settings["params"] or {})
    chosen = base.replace(**settings)
    return chosen.replace(fmu_dir=flavour_dir(chosen.fmu_dir, flavour))


def _is_noisy(scenario: Scenario) -> bool:
    values = [scenario.noise_variance] + [scenario.params[k] for k in _NOISE_PARAMS if k in scenario.params]
    try:
        return any(float(v) > 0 for v in values)
    except (TypeError, ValueError):
        return True


def _clean_twin(scenario: Scenario) -> Scenario:
    """The same scenario without sensor noise (also when ``params`` set the noise)."""
    params = dict(scenario.params)
    for key in _NOISE_PARAMS:
        if key in params:
            params[key] = 0.0
    return scenario.replace(noise_variance=0.0, params=params)


def _frame(result):
    import pandas as pd

    df = pd.DataFrame(result.data, columns=result.columns)
    df.attrs["units"] = {"time": "s", **{k: v for k, v in result.units.items()}}
    return df


class Run:
    """A closed-loop run: its data, scenario and side-car.

    Parameters
    ----------
    data : pandas.DataFrame
        ``time`` [s] and ``<component>.<variable>`` columns, each in its unit
        (``data.attrs["units"]``: column -> unit).
    scenario : Scenario or None
        The scenario simulated (None for a result of another system).
    sidecar : dict or None
        The JSON side-car (units, parameters, hashes, versions, metrics).
    path : path or None
        The CSV the run was written to or read from.
    """

    def __init__(self, data, scenario: Scenario | None = None, sidecar: dict | None = None,
                 path: str | Path | None = None):
        self.data = data
        self.scenario = scenario
        self.sidecar = dict(sidecar or {})
        self.path = None if path is None else Path(path)
        self._clean = None if scenario is None or _is_noisy(scenario) else self
        self._metrics = None

    # -- reading ---------------------------------------------------------------------------------
    @classmethod
    def from_csv(cls, path: str | Path) -> "Run":
        """Read a result CSV and its side-car ``<path>.json`` (if there is one).

        Parameters
        ----------
        path : str or pathlib.Path
            Result CSV of ``orthoglide run``, ``simulate`` or ``host-run``.

        Raises
        ------
        CompareError
            If the file is missing or not a result CSV (its first column ``time``, numbers only).
        """
        from ..analysis.compare import load_result

        df = load_result(path)
        side = Path(str(path) + ".json")
        sidecar = json.loads(side.read_text()) if side.is_file() else {}
        df.attrs["units"] = {"time": "s", **(sidecar.get("units") or {})}
        scenario = None
        if isinstance(sidecar.get("scenario"), dict):
            fields = {f.name for f in dataclasses.fields(Scenario)}
            scenario = Scenario(**{k: v for k, v in sidecar["scenario"].items() if k in fields})
        return cls(df, scenario, sidecar, path)

    @property
    def units(self) -> dict:
        """Column -> unit (``None`` for a unitless column)."""
        return dict(self.data.attrs.get("units", {}))

    @property
    def label(self) -> str:
        """A short name for legends: the controller, figure and peak acceleration, or the file name."""
        s = self.scenario
        if s is None:
            return self.path.stem if self.path else "run"
        controller = Path(s.controller).stem if s.controller.endswith(".fmu") else s.controller
        what = s.trajectory if s.trajectory == "hold" else f"{s.trajectory} {s.max_acceleration:g} m/s²"
        text = f"{controller}, {what}"
        if s.load_mass > 0:
            text += f", {s.load_mass:g} kg at {s.load_time:g} s"
        return text

    # -- metrics ---------------------------------------------------------------------------------
    def clean(self) -> "Run | None":
        """The same run without sensor noise (simulated on first use; the run itself if it has no
        noise; None without a scenario)."""
        if self._clean is None and self.scenario is not None:
            self._clean = run(_clean_twin(self.scenario))
        return self._clean

    def windows(self) -> tuple[float | None, float | None, float | None]:
        """``(t_start, t_end, load_time)`` [s] of :meth:`metrics`: the motion of the figure, up to the
        end of the record (None, None for a hold, a record that ends before the motion, or without a
        scenario), and the time of the step load (None: no load, or none within the record)."""
        s = self.scenario
        if s is None:
            return None, None, None
        from ..simulation.scenarios import reference_trajectory

        traj = reference_trajectory(s)
        last = float(self.data["time"].iloc[-1])
        moves = traj.duration > 0 and last > traj.start_delay  # a record that ends before the motion: all of it
        start, end = (traj.start_delay, min(traj.end_time, last)) if moves else (None, None)
        mass = float(s.params.get("plant.load_mass", s.load_mass))
        load_time = float(s.params.get("plant.load_time", s.load_time))
        return start, end, (load_time if mass > 0 and load_time <= last else None)  # a step after the record: none

    def metrics(self):
        """The run's metrics per axis (``x``, ``y``, ``z``) and in total.

        RMSE eq. 22 [m], peak joint error [m], RMS force noise [N] (against the same run without
        sensor noise, simulated on first use), peak force [N], and after a step load its peak error
        [m] and settling time [s] (on the run without noise); the tracking and force numbers over the
        motion of the figure. The totals are the numbers of REPORT.md for the same scenario
        (:func:`orthoglide.analysis.run_summary.run_summary`).

        Returns
        -------
        orthoglide.analysis.run_summary.MetricsTable
            A :class:`pandas.DataFrame` that prints as a table in mm, N and s: index ``x, y, z, total``; columns ``rmse_m``, ``max_error_m``, ``force_noise_rms_N``,
            ``force_peak_N``, ``load_peak_error_m``, ``settling_time_s`` (NaN where not measured;
            units in ``attrs["units"]``).
        """
        if self._metrics is None:
            from ..analysis.run_summary import run_summary

            start, end, load_time = self.windows()
            clean = self.clean()
            self._metrics = run_summary(self.data, None if clean is None else clean.data, t_start=start,
                                        t_end=end, load_time=load_time)
        return self._metrics

    def metrics_dict(self) -> dict:
        """:meth:`metrics` as JSON-ready data (the side-car's ``metrics``): units, one object per
        row (NaN as null, an unsettled error as ``"inf"``), the motion window [s] and load time [s]."""
        from ..analysis.run_summary import summary_to_dict

        start, end, load_time = self.windows()
        data = summary_to_dict(self.metrics())
        data["motion_window_s"] = None if start is None else [start, end]
        data["load_time_s"] = load_time
        return data

    def save_metrics(self) -> Path:
        """Add :meth:`metrics_dict` to the side-car of the CSV the run was written to, as
        ``metrics``; returns the side-car's path."""
        from orchestration.results import atomic_write_text

        if self.path is None:
            raise ScenarioError("the run has no CSV yet: call its to_csv() first")
        self.sidecar["metrics"] = self.metrics_dict()
        side = Path(str(self.path) + ".json")
        atomic_write_text(side, json.dumps(self.sidecar, indent=2, sort_keys=True, default=str) + "\n")
        return side

    # -- figures and files -----------------------------------------------------------------------
    def plot(self, out: str | Path | None = None, others: Iterable["Run"] = (), labels: Iterable[str] | None = None):
        """The run's figure: joint tracking errors [mm], forces [N] and platform path against the
        reference [mm], with ``others`` overlaid (the figure of ``orthoglide plot``).

        Parameters
        ----------
        out : str or pathlib.Path or None
            Write the figure there (``.png``, ``.svg`` or ``.pdf``).
        others : iterable of Run
            More runs drawn on the same axes.
        labels : iterable of str or None
            The legend of this run and of ``others``, in order (default: each run's :attr:`label`).

        Returns
        -------
        matplotlib.figure.Figure
            The figure.
        """
        from ..analysis.run_plots import plot_runs, save_figure

        runs = [self, *others]
        names = unique_labels(runs) if labels is None else [str(x) for x in labels]
        if len(names) != len(runs) or len(set(names)) != len(names):
            raise ScenarioError(f"labels = {names!r}: one distinct label per run is needed ({len(runs)} runs)")
        fig = plot_runs(dict(zip(names, (r.data for r in runs))))
        if out is not None:
            save_figure(fig, out)
        return fig

    def to_csv(self, path: str | Path) -> Path:
        """Write the data as a result CSV (17 significant digits) with its JSON side-car
        ``<path>.json`` (units, scenario, provenance and the metrics if computed).

        Parameters
        ----------
        path : str or pathlib.Path
            The CSV file.
        """
        from orchestration.results import write_result

        sidecar = dict(self.sidecar)
        sidecar["units"] = {k: v for k, v in self.units.items() if k != "time"}
        if self._metrics is not None:
            sidecar["metrics"] = self.metrics_dict()
        self.path = write_result(path, list(self.data.columns), self.data.to_numpy(dtype=float), sidecar)
        self.sidecar = sidecar
        return self.path

    def __repr__(self) -> str:
        t = self.data["time"]
        return f"Run({self.label!r}, {len(self.data)} rows, t = {t.iloc[0]:g} .. {t.iloc[-1]:g} s)"


def unique_labels(runs: list[Run]) -> list[str]:
    """Each run's :attr:`Run.label`, prefixed by its file name where two labels are equal."""
    labels = [r.label for r in runs]
    return [f"{r.path.stem}: {lab}" if labels.count(lab) > 1 and r.path else
            (f"{lab} ({i + 1})" if labels.count(lab) > 1 else lab) for i, (r, lab) in enumerate(zip(runs, labels))]


def run(scenario: Scenario | None = None, *, flavour: str = "python", out: str | Path | None = None,
        progress: Callable[[int, int], None] | None = None, **settings) -> Run:
    """Simulate one closed-loop scenario (trajectory -> controller -> plant) with the FMPy master.

    Parameters
    ----------
    scenario : Scenario or None
        The scenario (default: ``Scenario()``, GPC on the 1 m/s² triangle).
    flavour : str
        ``python`` (the pythonfmu FMUs in ``fmu_dir``, default ``fmus``) or ``native``.
    out : str or pathlib.Path or None
        Also write the result CSV and its side-car there (also the partial result of a failure).
    progress : callable or None
        ``progress(done, total)`` after each step.
    **settings
        Scenario fields replacing those of ``scenario``: ``controller`` (``ctc``, ``gpc``, ``rgpc``
        or an FMU path), ``trajectory``, ``max_acceleration`` [m/s²], ``size`` [m],
        ``noise_variance`` [m²], ``seed``, ``load_mass`` [kg], ``load_time`` [s], ``uncertainty``,
        ``stop_time`` [s], ``exchange``, ``params`` (``{"plant.platform_mass_error": 0.2}``),
        ``fmu_dir``.

    Returns
    -------
    Run
        The run.

    Raises
    ------
    ScenarioError
        A setting is invalid (the message names it, its value and what is allowed).
    RunRejected
        An FMU refused the configuration (nothing simulated).
    RunFailed
        An FMU failed during the run (the partial result is in ``out`` if given).

    Examples
    --------
    >>> import orthoglide
    >>> r = orthoglide.run(controller="rgpc")                   # doctest: +SKIP
    >>> r.metrics().loc["total", "rmse_m"]                      # doctest: +SKIP
    """
    from ..simulation.runner import run_scenario

    chosen = scenario_of(scenario, flavour, **settings)
    result = run_scenario(chosen, out, progress=progress)
    sidecar = {}
    if out is not None:
        sidecar = json.loads(Path(str(out) + ".json").read_text())
    else:
        sidecar = {"units": result.units, "exchange": result.exchange, "step_size_s": result.step_size,
                   "order": result.order, "loop": result.loop,
                   "scenario": {k: (dict(v) if k == "params" else v)
                                for k, v in dataclasses.asdict(chosen).items()}}
    return Run(_frame(result), chosen, sidecar, out)

