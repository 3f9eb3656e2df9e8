"""The ``orthoglide`` command line (entry point :func:`main`), one module per command group:
:mod:`.build`, :mod:`.design`, :mod:`.simulate` (``run``, ``simulate``), :mod:`.compare`,
:mod:`.campaign` (``campaign paper|montecarlo``), :mod:`.hosts` (``export-ssp``, ``host-run``);
:mod:`.app` assembles them. Shared: :mod:`.argtypes` (checked option values),
:mod:`.scenario_options` (the scenario options of ``run`` and ``export-ssp``) and
:mod:`.scenario_file` (``--scenario FILE.json``)."""

from .app import build_parser, main

__all__ = ["main", "build_parser"]
