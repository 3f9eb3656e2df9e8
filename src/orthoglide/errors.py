"""The errors of the application: build, scenarios, runs, analysis, interop, campaigns.

The command line reports a ``ValueError`` among them as a usage error (exit 2); a failure while
running (a ``RuntimeError`` among them) exits with 1.

Each derives from :class:`orthoglide_errors.OrthoglideError`.
"""

from __future__ import annotations

from orthoglide_errors import OrthoglideError

__all__ = ["BuildError", "DesignSettingError", "ScenarioError", "RunRejected", "RunFailed", "MissingColumnsError", "FigureError", "CompareError", "SspError", "ContainerError", "HostError", "HostUnsupported", "MonteCarloError", "ClusterError", "SchedulerLost", "WorkerEnvironmentError", "ReferenceRunError"]


class BuildError(OrthoglideError, RuntimeError):
    """An FMU could not be built or does not validate."""


class DesignSettingError(OrthoglideError, ValueError):
    """A design setting is unknown or out of range, or the settings do not fit together."""


class ScenarioError(OrthoglideError, ValueError):
    """A scenario setting is invalid (the message names it, its value and what is allowed)."""


class RunRejected(OrthoglideError, ValueError):
    """An FMU refused the configuration (at initialisation or at the first step): a usage error."""


class RunFailed(OrthoglideError, RuntimeError):
    """The co-simulation stopped on an FMU error; the partial result was written."""


class MissingColumnsError(OrthoglideError, ValueError):
    """A result DataFrame lacks columns that a metric or plot needs."""


class FigureError(OrthoglideError, ValueError):
    """A figure cannot be drawn or written (no run, an empty run, a file type that is not offered)."""


class CompareError(OrthoglideError, ValueError):
    """The files cannot be compared (missing file, malformed CSV, missing columns, other grid)."""


class SspError(OrthoglideError, ValueError):
    """An SSP cannot be written or read (the message names the file and the problem)."""


class ContainerError(OrthoglideError, ValueError):
    """The closed-loop FMU cannot be written (the message names the file and the problem)."""


class HostError(OrthoglideError, RuntimeError):
    """A host is missing, crashed, reported an error, timed out or wrote an unusable result."""

    def __init__(self, host: str, message: str, log: str = ""):
        text = f"{host}: {message}"
        if log.strip():
            tail = "\n    ".join(log.strip().splitlines()[-15:])
            text += f"\n  host output (last lines):\n    {tail}"
        super().__init__(text)
        self.host, self.message, self.log = host, message, log


class HostUnsupported(HostError, ValueError):
    """The host cannot run this SSP (an FMI version it does not load) or with these options
    (``--proxy`` other than with ecos, ``--clean-env`` with FMPy): a usage error, refused before the
    host is started."""


class MonteCarloError(OrthoglideError, ValueError):
    """A campaign setting is invalid (the message names the setting, its value and what is allowed)."""


class ClusterError(OrthoglideError, RuntimeError):
    """The Dask cluster could not be started, or failed the campaign (no worker, a bad worker)."""


class SchedulerLost(ClusterError):
    """The client lost its scheduler mid-campaign (the finished tasks are on disk)."""


class WorkerEnvironmentError(ClusterError):
    """A worker cannot run the campaign: the package is missing or differs from the client's."""


class ReferenceRunError(OrthoglideError, RuntimeError):
    """A reference cannot be made (the run did not cover its experiment)."""
