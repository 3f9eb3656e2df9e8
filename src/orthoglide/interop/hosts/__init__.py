"""Third-party co-simulation hosts driven on an exported SSP (``orthoglide host-run``).

One module per host: :mod:`.fmpy_ssp` (FMPy's ``simulate_ssp``), :mod:`.ecos` (ecospy's native
``ecos`` CLI, optionally every FMU in its own ``proxyfmu`` process) and :mod:`.libcosim`
(libcosimpy). Each runs the host in a child process with a time limit and converts the host's
samples into our result CSV columns (``time``, then ``component.variable`` for every Real
output). See docs/hosts/ for what each host does differently.
"""

from __future__ import annotations

from importlib import import_module
from pathlib import Path

from .common import DEFAULT_TIMEOUT, HostError, HostRun, write_host_result

__all__ = ["HOST_MODULES", "HostError", "HostRun", "run_host", "host_available", "write_host_result"]

HOST_MODULES = {"ecos": "ecos", "libcosim": "libcosim", "fmpy-ssp": "fmpy_ssp"}


def _module(host: str):
    if host not in HOST_MODULES:
        raise HostError(host, f"unknown host; supported: {', '.join(HOST_MODULES)}")
    return import_module(f".{HOST_MODULES[host]}", __name__)


def host_available(host: str) -> tuple[bool, str]:
    """(True, "") if ``host`` can run here, else (False, the reason)."""
    return _module(host).available()


def run_host(host: str, ssp: str | Path, out: str | Path | None = None, stop_time: float | None = None,
             proxy: bool = False, timeout: float = DEFAULT_TIMEOUT, clean: bool = False,
             all_cpus: bool = False) -> HostRun:
    """Run ``ssp`` in ``host``; write our CSV (+ JSON side-car) to ``out`` if given. ``clean``: the
    host process gets a clean environment (no Python, nothing inherited): for SSPs of native FMUs.
    ``all_cpus``: ecos and libcosim may spread over every CPU (by default they are kept on the one
    they start on: :mod:`.affinity`); FMPy's ``simulate_ssp`` runs in this process either way."""
    ok, reason = host_available(host)
    if not ok:
        raise HostError(host, f"not available: {reason}")
    options = {"all_cpus": all_cpus} if host in ("ecos", "libcosim") else {}
    run = _module(host).run(ssp, stop_time=stop_time, timeout=timeout, proxy=proxy, clean=clean, **options)
    if out is not None:
        write_host_result(run, out, {"ssp": str(ssp), "proxy": proxy, "clean_environment": clean,
                                     "all_cpus": all_cpus})
    return run
