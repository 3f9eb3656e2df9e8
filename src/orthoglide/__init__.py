"""orthoglide-fmi: FMI co-simulation of the Orthoglide robot under CTC, GPC and RGPC control.

The Python API (also ``help(orthoglide.run)``)::

    import orthoglide
    r = orthoglide.run(controller="rgpc", trajectory="triangle", max_acceleration=5)
    print(r.metrics())          # RMSE eq. 22, peak error, force noise, peak force per axis [m, N, s]
    r.plot("run.png")           # tracking errors, forces, platform path
    r.to_csv("run.csv")         # the result CSV and its JSON side-car

:func:`run` returns a :class:`Run`; :func:`design`, :func:`compare`, :func:`montecarlo`,
:func:`export_ssp` and :func:`export_fmu` are the commands of the same name; :class:`Scenario`
describes a run and :class:`OrthoglideError` is the base of every error of the project. The names
are imported on first use (``import orthoglide`` loads neither pandas, matplotlib nor FMPy).

Subpackages by concern: :mod:`.api` (the functions above), :mod:`.cli` (the ``orthoglide``
command line), :mod:`.simulation` (one scenario through the FMPy master), :mod:`.analysis` (metrics,
figures, reports), :mod:`.campaigns` (the paper campaign, Monte Carlo), :mod:`.interop` (SSP,
third-party hosts); :mod:`.build` builds the FMUs and :mod:`.progress` is the one progress display.
Imports go one way (cli -> api -> campaigns -> analysis/interop -> simulation);
tests/test_import_graph.py keeps it so.
"""

__version__ = "0.1.0"

__all__ = ["run", "Run", "Scenario", "design", "compare", "montecarlo", "export_ssp", "export_fmu",
           "OrthoglideError", "__version__"]

_API = {"run", "Run", "design", "compare", "montecarlo", "export_ssp", "export_fmu"}


def __getattr__(name: str):
    """The API names, imported on first use (PEP 562)."""
    if name in _API:
        from . import api

        return getattr(api, name)
    if name == "Scenario":
        from .simulation.scenarios import Scenario

        return Scenario
    if name == "OrthoglideError":
        from orthoglide_errors import OrthoglideError

        return OrthoglideError
    raise AttributeError(f"module 'orthoglide' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(__all__))
