"""The public Python API, exported by :mod:`orthoglide`: :func:`~.run.run` and its
:class:`~.run.Run` (:mod:`.run`), and :func:`~.tools.design`, :func:`~.tools.compare`,
:func:`~.tools.montecarlo`, :func:`~.tools.export_ssp`, :func:`~.tools.export_fmu`
(:mod:`.tools`). The command line is a thin layer over them."""

from .run import Run, run
from .tools import compare, design, export_fmu, export_ssp, montecarlo

__all__ = ["Run", "run", "design", "compare", "montecarlo", "export_ssp", "export_fmu"]
