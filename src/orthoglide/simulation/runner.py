"""Run one scenario through the FMPy master and write its CSV with a JSON side-car; save a
checkpoint on the way, or continue one (:mod:`.checkpoints`)."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict
from pathlib import Path
from typing import Callable

from orchestration import ComponentPool, FmuError, Master, SimulationResult
from orchestration.checkpoint import Checkpoint, write_checkpoint
from orchestration.results import ensure_writable_folder

from .scenarios import SAMPLE_TIME, Scenario, build_system
from ..environment import installed_versions, lock_record
from ..errors import RunRejected, RunFailed

__all__ = ["run_scenario", "run_system", "RunFailed", "RunRejected", "provenance"]


_SIDECAR_VERSIONS = ("fmpy", "pythonfmu", "numpy", "orthoglide-fmi")  # a run's software, beside Python's


def _file_hash(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def provenance(spec, fmu_dir: str) -> dict:
    """FMU file hashes, the build's source hash, software versions and the lock the environment was
    installed from (:func:`orthoglide.environment.lock_record`: its SHA-256 and any package off it)
    for a side-car."""
    manifest = Path(fmu_dir) / "manifest.json"
    build = json.loads(manifest.read_text()) if manifest.exists() else {}
    return {"fmus": {c.name: {"path": str(c.path), "sha256": _file_hash(c.path)} for c in spec.components},
            "build_source_hash": build.get("source_hash"), "versions": installed_versions(_SIDECAR_VERSIONS),
            "lock": lock_record()}


def run_scenario(scenario: Scenario, out: str | Path | None = None,
                 progress: Callable[[int, int], None] | None = None,
                 reuse_extraction: bool = False, pool: ComponentPool | None = None,
                 save_at: float | None = None, state_out: str | Path | None = None,
                 restart: Checkpoint | None = None, record: dict | None = None) -> SimulationResult:
    """Simulate ``scenario``; write ``out`` (CSV) and ``out.json`` if given, also on failure.
    ``pool``: take the loaded FMUs from it and give them back (:class:`~orchestration.ComponentPool`).
    ``save_at`` [s], ``state_out``, ``restart``, ``record``: as :func:`run_system`.

    Raises
    ------
    RunFailed
        After writing the partial result, if an FMU reported an error.
    """
    spec, stop = build_system(scenario)
    sidecar = {"scenario": {k: (dict(v) if k == "params" else v) for k, v in asdict(scenario).items()},
               "seed": scenario.seed}
    return run_system(spec, stop, SAMPLE_TIME, scenario.exchange, out, progress, sidecar,
                      fmu_dir=scenario.fmu_dir, reuse_extraction=reuse_extraction, pool=pool,
                      save_at=save_at, state_out=state_out, restart=restart, record=record)


def run_system(spec, stop: float, step_size: float, exchange: str = "ordered", out: str | Path | None = None,
               progress: Callable[[int, int], None] | None = None, sidecar: dict | None = None,
               fmu_dir: str = "fmus", reuse_extraction: bool = False,
               pool: ComponentPool | None = None, save_at: float | None = None,
               state_out: str | Path | None = None, restart: Checkpoint | None = None,
               record: dict | None = None) -> SimulationResult:
    """Simulate a :class:`~orchestration.SystemSpec`; write ``out`` (and ``out.json``) also on failure.

    With ``save_at`` (a time [s] on the grid) every FMU's state at that time is written into the
    checkpoint file ``state_out`` with ``record`` (what rebuilds the system) as soon as the run
    passes it; with ``restart`` the run continues that checkpoint, its rows from the checkpoint's
    time on.

    Raises
    ------
    RunRejected
        An FMU could not be loaded, or refused its parameters at initialisation or the first step
        (nothing simulated).
    RunFailed
        An FMU failed later; the partial result was written.
    """
    if out is not None:
        ensure_writable_folder(Path(out).parent)
    on_save = None
    if save_at is not None:
        ensure_writable_folder(Path(state_out).parent)
        on_save = lambda checkpoint: write_checkpoint(state_out, checkpoint)  # noqa: E731
    try:
        result = Master(spec, step_size, exchange, reuse_extraction, pool).run(
            stop, progress=progress, save_at=save_at, on_save=on_save, restart=restart, application=record)
    except FmuError as err:  # an FMU that cannot even be loaded: nothing was simulated, a usage error
        raise RunRejected(str(err)) from None
    if out is not None:
        meta = {"system": spec.to_dict(), "stop_time_s": stop, **provenance(spec, fmu_dir), **(sidecar or {})}
        if save_at is not None:
            meta["state_saved"] = {"file": str(state_out), "time_s": save_at}
        if restart is not None:
            meta["restarted_from"] = {"time_s": restart.time, "step_index": restart.step}
        result.write(out, meta)
    if not result.ok:
        if isinstance(result.error, KeyboardInterrupt):
            raise result.error
        if len(result.data) <= 1:
            raise RunRejected(str(result.error))
        where = f"; partial result ({len(result.data)} rows) in {out}" if out is not None else ""
        raise RunFailed(f"{result.error}{where}")
    return result
