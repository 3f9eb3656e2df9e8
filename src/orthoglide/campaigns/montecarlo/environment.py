"""What a worker must share with the client, and the check that it does.

A campaign's numbers depend on the code that drives the FMUs and computes the metrics (the
``orthoglide`` package and the model packages it bundles into the Python FMUs) and on the libraries
under it. The FMU files themselves travel from the client (:mod:`.worker`), so a worker cannot run
another copy of them; what it can hold is another build of the *packages*: an older install, a
source tree on its ``PYTHONPATH``, other library versions. :func:`describe_environment` gives the
identity of one process (interpreter, library versions, a SHA-256 of every package's ``*.py``
sources); :func:`~.preflight.check_workers` runs it on every worker before a campaign, and every
task repeats the check on its worker once (:func:`environment_mismatch`), so a worker that joins
later is held to it too.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Mapping

from .config import ClusterError
from ...errors import WorkerEnvironmentError

__all__ = ["PACKAGES", "LIBRARIES", "WorkerEnvironmentError", "describe_environment", "environment_mismatch",
           "describe_differences", "ADVICE"]

#: The project's packages whose sources decide the results (the master and metrics, the model,
#: control and FMU-support packages the Python FMUs bundle).
PACKAGES = ("orthoglide", "orchestration", "orthoglide_model", "orthoglide_control", "fmu_support")
#: Distributions whose versions must match between client and workers.
LIBRARIES = ("orthoglide-fmi", "fmpy", "numpy", "scipy", "pandas")

ADVICE = ("install the client's build of orthoglide-fmi on every worker (`pip install -e .` of the same commit, "
          "same library versions; docs/cluster.md)")

_OWN: dict[str, str] = {}  # this process' identity, computed once


def is_fmu_resources(entry: str) -> bool:
    """Whether a ``sys.path`` entry is the ``resources/`` folder of an unzipped FMU (pythonfmu's
    loader puts it there, first, for the FMU script's bundled packages)."""
    folder = Path(entry)
    return folder.name == "resources" and (folder.parent / "modelDescription.xml").is_file()


def installed_path() -> list[str]:
    """``sys.path`` without the FMUs' ``resources/`` folders: where this process' packages are installed."""
    return [entry for entry in sys.path if not is_fmu_resources(entry)]


def _package_hash(name: str) -> str:
    """The installed package's source hash and folder: found on :func:`installed_path`, not in
    ``sys.modules`` (after a pythonfmu FMU ran here, that may hold the FMU's bundled copy)."""
    from importlib.machinery import PathFinder

    from fmu_support.build_info import source_hash

    spec = PathFinder.find_spec(name, installed_path())
    if spec is None or not spec.submodule_search_locations:
        return "not installed"
    folder = list(spec.submodule_search_locations)[0]
    return f"{source_hash([folder])[:12]} ({folder})"


def describe_environment() -> dict[str, str]:
    """The identity of this process: Python ``major.minor``, platform, the versions of
    :data:`LIBRARIES` and, per package of :data:`PACKAGES`, the first 12 hex digits of the SHA-256 of
    its sources followed by its folder (computed once per process)."""
    if not _OWN:
        import platform
        from importlib.metadata import PackageNotFoundError, version

        env = {"python": "%d.%d" % sys.version_info[:2], "platform": f"{sys.platform}-{platform.machine()}"}
        for dist in LIBRARIES:
            try:
                env[dist] = version(dist)
            except PackageNotFoundError:
                env[dist] = "not installed"
        for name in PACKAGES:
            env[f"{name} sources"] = _package_hash(name)
        _OWN.update(env)
    return dict(_OWN)


def describe_differences(expected: Mapping[str, str], actual: Mapping[str, str]) -> str:
    """``"key: actual (client: expected); ..."`` over the keys that differ ('' if none).

    A package's folder may differ between machines; only its source hash is compared."""
    def core(value: str | None) -> str | None:
        return value.split(" (", 1)[0] if isinstance(value, str) else value

    keys = [k for k in expected if core(expected.get(k)) != core(actual.get(k))]
    return "; ".join(f"{k}: {actual.get(k, 'missing')} (client: {expected[k]})" for k in keys)


def environment_mismatch(expected: Mapping[str, str] | None) -> str | None:
    """On a worker: what differs from the client's ``expected`` identity, or None."""
    if expected is None:
        return None
    differences = describe_differences(expected, describe_environment())
    return differences or None
