"""The other entry points of the Python API: an RST design (:func:`design`), the comparison of two
results (:func:`compare`), the Monte Carlo campaign (:func:`montecarlo`) and the exports for other
tools (:func:`export_ssp`, :func:`export_fmu`). Each is what the command of the same name runs."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Sequence

from ..errors import CompareError, DesignSettingError
from ..simulation.scenarios import Scenario
from .run import Run, scenario_of

__all__ = ["design", "design_json", "compare", "montecarlo", "export_ssp", "export_fmu"]


def design(controller: str, loop_delay_steps: int = 0, out: str | Path | None = None, **settings):
    """Design and check one of the paper's RST outer loops (``orthoglide design``); without
    ``settings``, the committed built-in design the controller FMUs carry.

    Parameters
    ----------
    controller : str
        ``ctc``, ``gpc`` or ``rgpc``.
    loop_delay_steps : int
        Extra loop delay of the host [samples]: 0 for our master, 1 for a Jacobi host.
    out : str or pathlib.Path or None
        Also write the design as JSON there, the file a controller FMU's ``rst_file`` reads.
    **settings
        Tuning values replacing the paper's: ``Te`` [s], ``xi`` [1], ``omega_r`` [rad/s], ``N`` [1]
        (CTC); ``N1``, ``N2``, ``Nu`` [samples], ``lam`` (GPC); ``deg_N``, ``deg_D``, ``D_pole``,
        ``noise_bound`` [m/s²], ``yd_upper``, ``yd_lower``, ``W`` (RGPC).

    Returns
    -------
    orthoglide_control.rst.RstController
        The design: ``R``, ``S``, ``T`` coefficients (ascending powers of z⁻¹), ``Te`` [s], ``design``.

    Raises
    ------
    DesignSettingError
        An unknown controller, delay or setting, or settings that do not fit together.
    UnstableDesignError, YoulaDesignError
        The design is unstable, or the RGPC templates are infeasible.
    """
    from orthoglide_control.builtin import builtin_design
    from orthoglide_control.designs import design as make_design
    from orthoglide_errors import OrthoglideError

    try:
        if settings:
            rst = make_design(controller, loop_delay_steps, **settings)
        else:  # the committed design, as `orthoglide design` without tuning options
            rst = builtin_design(controller, loop_delay_steps)
    except OrthoglideError:
        raise
    except (ValueError, TypeError) as err:
        raise DesignSettingError(f"design {controller}: {err}") from None
    if out is not None:
        Path(out).write_text(design_json(rst, loop_delay_steps), encoding="utf-8")
    return rst


def design_json(rst, loop_delay_steps: int = 0) -> str:
    """The JSON of ``orthoglide design --json``: the design and its analysis on the linear model.

    Parameters
    ----------
    rst : orthoglide_control.rst.RstController
        A design of :func:`design`.
    loop_delay_steps : int
        The loop delay it was designed for [samples].
    """
    from orthoglide_control.analysis import analyse

    data = rst.to_dict()
    data.update(analyse(rst, delay=loop_delay_steps).to_dict())
    return json.dumps(data, indent=2, allow_nan=False, default=str) + "\n"


def _path_of(result) -> str:
    if isinstance(result, Run):
        if result.path is None:
            raise CompareError("a Run to compare must have been written to a CSV: call its to_csv() first")
        return str(result.path)
    return str(result)


def compare(result, reference, rtol: float = 1e-6, atol: float = 1e-9, columns: Sequence[str] | None = None,
            tube_dx: int = 1, tube_dy: float | None = None, plot: str | Path | None = None):
    """Compare a result with a reference, column by column (``orthoglide compare``).

    A column passes when ``|a - b| <= atol + rtol·|b|`` at every sample and FMPy's tube check
    (``tube_dx`` samples wide, ``tube_dy`` of the reference's range high, default ``rtol``) finds no
    outlier (:func:`orthoglide.analysis.compare.compare_files`).

    Parameters
    ----------
    result, reference : str or pathlib.Path or Run
        Result CSVs (a :class:`Run` by the CSV it was written to).
    rtol : float
        Relative tolerance [1].
    atol : float
        Absolute tolerance, in each column's unit.
    columns : sequence of str or None
        Columns to compare (default: every column of the reference).
    tube_dx : int
        Tube width [samples].
    tube_dy : float or None
        Tube height as a fraction of the reference's range [1].
    plot : str or pathlib.Path or None
        Also draw both runs and their difference there (``.png``, ``.svg``, ``.pdf``), the samples
        beyond the tolerance marked.

    Returns
    -------
    pandas.DataFrame
        One row per column: ``column``, ``max_abs_deviation`` and ``allowed`` (the column's unit),
        ``at_time_s`` [s], ``tube_outliers``, ``ok``; ``attrs["ok"]``: every column passed.

    Raises
    ------
    CompareError
        A file is missing or malformed, lacks a column, or the grids differ.
    """
    import pandas as pd

    from ..analysis.compare import compare_files, load_result

    a, b = _path_of(result), _path_of(reference)
    rows = compare_files(a, b, columns=columns, rtol=rtol, atol=atol, tube_dx=tube_dx, tube_dy=tube_dy)
    table = pd.DataFrame([{"column": r.column, "max_abs_deviation": r.max_abs_deviation, "at_time_s": r.at_time,
                           "allowed": r.allowed, "tube_outliers": r.tube_outliers, "ok": r.ok} for r in rows])
    table.attrs["ok"] = bool(table["ok"].all())
    if plot is not None:
        from ..analysis.run_plots import difference_columns, plot_difference, save_figure

        da, db = load_result(a), load_result(b)
        failing = [r.column for r in rows if not r.ok]
        chosen = list(columns)[:6] if columns else difference_columns(da, db, failing)
        units = Run.from_csv(b).units
        save_figure(plot_difference(da, db, chosen, (Path(a).stem, Path(b).stem), rtol, atol, units), plot)
    return table


def montecarlo(samples: int, out: str | Path = "results/montecarlo", *, flavour: str = "native",
               fmus: str | Path = "fmus", scheduler: str | None = None, workers: int | None = None,
               resume: bool = False, progress: bool = True, **settings) -> dict:
    """The Monte Carlo robustness campaign (``orthoglide campaign montecarlo``): every controller on
    ``samples`` drawn plants, on Dask.

    Parameters
    ----------
    samples : int
        Number of drawn plants N (>= 1).
    out : str or pathlib.Path
        Output folder of the tables, the figure and SUMMARY.md.
    flavour : str
        ``native`` (default) or ``python``.
    fmus : str or pathlib.Path
        Folder of the build.
    scheduler : str or None
        ``tcp://host:port`` of a Dask scheduler (default: a local cluster).
    workers : int or None
        Worker processes of the local cluster (default: the machine's cores).
    resume : bool
        Keep the finished samples in ``out`` and compute only the others.
    progress : bool
        Show the progress on stderr.
    **settings
        Fields of :class:`~orthoglide.campaigns.montecarlo.MonteCarloConfig`: ``controllers``,
        ``trajectory``, ``max_acceleration`` [m/s²], ``seed``, ``noise_variance`` [m²], ``load_mass``
        [kg], ``load_time`` [s], ``ranges``, ...

    Returns
    -------
    dict of str to pandas.DataFrame
        ``samples`` (parameters and metrics per sample and controller), ``summary`` (percentiles),
        ``claims`` (each claim's frequency with its 95 % interval) and ``failures``.

    Raises
    ------
    MonteCarloError
        An invalid setting (named with its value and what is allowed).
    ClusterError
        The cluster failed the campaign (the finished samples are kept).
    """
    from ..campaigns.montecarlo import MonteCarloConfig, MonteCarloError, run_montecarlo
    from ..simulation.flavours import FLAVOURS, flavour_dir

    if flavour not in FLAVOURS:
        raise MonteCarloError(f"flavour = {flavour!r}; allowed: {', '.join(FLAVOURS)}")
    try:
        config = MonteCarloConfig(samples=samples, fmu_dir=flavour_dir(fmus, flavour), **settings)
    except TypeError as err:
        raise MonteCarloError(f"montecarlo: {err}") from None
    outcome = run_montecarlo(config, out, scheduler=scheduler, workers=workers, resume=resume, progress=progress)
    return {"samples": outcome.samples, "summary": outcome.summary, "claims": outcome.claims,
            "failures": outcome.failures}


def export_ssp(out: str | Path, scenario: Scenario | None = None, *, host: str = "ecos", flavour: str = "python",
               **settings) -> Path:
    """Write a scenario as an SSP 1.0 package for a third-party host (``orthoglide export-ssp``).

    Parameters
    ----------
    out : str or pathlib.Path
        The ``.ssp`` file.
    scenario : Scenario or None
        The scenario (default: ``Scenario()``), with ``settings`` replacing its fields as in
        :func:`orthoglide.run`.
    host : str
        ``ecos``, ``libcosim`` or ``fmpy-ssp``: its exchange sets the controllers' ``loop_delay_steps``.
    flavour : str
        ``python`` or ``native`` FMUs.
    **settings
        Scenario fields (``controller``, ``trajectory``, ``max_acceleration`` [m/s²], ...).

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    SspError, ScenarioError
        The host, the file name or a setting is not allowed.
    """
    from ..interop.ssp import HOST_EXCHANGE, HOSTS, SspError, export_ssp as write_ssp

    if host not in HOST_EXCHANGE:
        raise SspError(f"host = {host!r}; supported: {', '.join(HOSTS)}")
    chosen = scenario_of(scenario, flavour, **settings).replace(exchange=HOST_EXCHANGE[host])
    return write_ssp(chosen, out, host=host)


def export_fmu(out: str | Path, scenario: Scenario | None = None, *, fmus: str | Path = "fmus", **settings) -> Path:
    """Write a scenario's closed loop as one FMI 3.0 co-simulation FMU (``orthoglide export-fmu``).

    Parameters
    ----------
    out : str or pathlib.Path
        The ``.fmu`` file.
    scenario : Scenario or None
        The scenario (default: ``Scenario()``), with ``settings`` replacing its fields.
    fmus : str or pathlib.Path
        Folder of the build: the FMU holds its native FMI 3.0 FMUs (``<fmus>/native-fmi3``).
    **settings
        Scenario fields (``controller``, ``trajectory``, ``load_mass`` [kg], ...).

    Returns
    -------
    pathlib.Path
        ``out``.

    Raises
    ------
    ContainerError, ScenarioError
        The FMU cannot be written, or a setting is not allowed.
    """
    from native_fmus.fmi3 import FMI3_FOLDER

    from ..interop.container import CONTAINER_EXCHANGE, export_fmu as write_fmu

    chosen = scenario_of(scenario, "python", **settings)
    chosen = chosen.replace(fmu_dir=str(Path(fmus) / FMI3_FOLDER), exchange=CONTAINER_EXCHANGE)
    return write_fmu(chosen, out)
