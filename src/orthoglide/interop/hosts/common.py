"""What every host driver shares: the environments of a host process, a subprocess runner that
never hangs, the conversion of a host's samples into our result CSV, and :class:`HostError`.

A native host (ecos, proxyfmu, libcosim's C tools) needs nothing to load our pythonfmu FMUs: their
Linux binary is a shim (``fmu_support/loader/pythonfmu_shim.c``) that loads the libpython the FMU
was built against and starts it with the build's virtual environment, so no ``LD_PRELOAD``,
``PYTHONHOME`` or ``PYTHONPATH`` is set. :func:`host_environment` is the caller's environment
(with the host's own folders on ``PATH``), :func:`clean_environment` the one of ``env -i``.
"""

from __future__ import annotations

import math

import os
import signal
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from orchestration import write_result
from ...errors import HostError, HostUnsupported

__all__ = ["HostError", "HostRun", "host_environment", "clean_environment", "run_process", "read_system",
           "write_host_result", "host_scratch", "DEFAULT_TIMEOUT"]

DEFAULT_TIMEOUT = 600.0  # [s] wall-clock limit of one host run


@dataclass
class HostRun:
    """A converted host result: columns (``time`` first), rows, and what the run did."""

    host: str
    columns: list[str]
    data: np.ndarray
    command: list[str]
    wall_time_s: float
    notes: list[str]


def host_environment(base: Mapping[str, str] | None = None, extra_path: Sequence[str | Path] = ()
                     ) -> dict[str, str]:
    """Environment of a native host process: ``base`` (default: ours) as it is, with ``extra_path``
    first on ``PATH`` (e.g. the folder of ``proxyfmu``). Nothing is added for the pythonfmu FMUs."""
    env = dict(os.environ if base is None else base)
    if extra_path:
        env["PATH"] = os.pathsep.join([*(str(p) for p in extra_path), env.get("PATH", "")])
    return env


def clean_environment(extra_path: Sequence[str | Path] = ()) -> dict[str, str]:
    """Environment of a host process as ``env -i PATH=<extra_path>`` gives it: nothing inherited (no
    ``LD_PRELOAD``, ``PYTHONHOME``, ``PYTHONPATH``), and ``PATH`` holds ``extra_path`` alone (the
    host's own folder: no Python on it). Native FMUs need nothing else, and neither do our pythonfmu
    FMUs (their shim finds the Python they were built with)."""
    env = {"PATH": os.pathsep.join(str(p) for p in extra_path)} if extra_path else {}
    on_path = [Path(d) / name for d in env.get("PATH", "").split(os.pathsep) if d
               for name in ("python", "python3")]
    if any(p.exists() for p in on_path):
        raise HostError("host", f"clean environment: a Python is on PATH ({[str(p) for p in on_path if p.exists()]})")
    return env


def _kill_group(process: subprocess.Popen) -> None:
    try:
        os.killpg(process.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass


def run_process(host: str, command: Sequence[str], cwd: str | Path, env: Mapping[str, str],
                timeout: float = DEFAULT_TIMEOUT, stdin_text: str | None = None) -> tuple[str, float]:
    """Run ``command`` in its own process group; return (combined output, wall time [s]).

    Raises :class:`HostError` on a missing executable, a non-zero exit, a signal (crash) or the
    timeout; the whole process group (proxyfmu children included) is killed on a timeout.
    """
    t0 = time.perf_counter()
    try:
        process = subprocess.Popen(list(command), cwd=str(cwd), env=dict(env), stdout=subprocess.PIPE,
                                   stderr=subprocess.STDOUT, stdin=subprocess.PIPE if stdin_text is not None
                                   else subprocess.DEVNULL, start_new_session=True, text=True,
                                   errors="replace")
    except FileNotFoundError as err:
        raise HostError(host, f"cannot start {command[0]}: {err.strerror}") from None
    except PermissionError as err:
        raise HostError(host, f"cannot start {command[0]}: {err.strerror} (not executable?)") from None
    try:
        output, _ = process.communicate(stdin_text, timeout=timeout)
    except subprocess.TimeoutExpired:
        _kill_group(process)
        output, _ = process.communicate()
        raise HostError(host, f"no result after the time limit of {timeout:g} s; the host and its "
                        "children were killed", output or "") from None
    except BaseException:
        _kill_group(process)
        process.wait()
        raise
    finally:
        # children (proxyfmu instances) must not outlive a failed host
        if process.returncode is not None and process.returncode != 0:
            _kill_group(process)
    wall = time.perf_counter() - t0
    code = process.returncode
    if code < 0:
        name = signal.Signals(-code).name if -code in signal.Signals._value2member_map_ else str(-code)
        raise HostError(host, f"{Path(command[0]).name} crashed (signal {name})", output)
    if code != 0:
        raise HostError(host, f"{Path(command[0]).name} exited with code {code}", output)
    return output, wall


def host_scratch(prefix: str):
    """A temporary folder for one host run (removed afterwards), where our master unzips FMUs: a
    memory file system when there is a usable one (``orchestration.extraction.unzip_root``; the
    user's ``$TMPDIR`` or ``$ORTHOGLIDE_UNZIP_DIR`` first). The host gets its subfolder ``tmp`` as
    ``TMPDIR``: ecos and libcosim unzip the SSP and every FMU into their temporary folder, and
    ecos 0.7.2 leaves its copy of the SSP there after every run (measured: one
    ``ecos_ssp_<uuid>`` folder of 0.7 MB per run)."""
    from orchestration.extraction import unzip_root

    return tempfile.TemporaryDirectory(prefix=prefix, dir=unzip_root())


def write_host_result(run: HostRun, out: str | Path, sidecar: Mapping | None = None) -> Path:
    """Write ``run`` as our result CSV (``time`` then ``component.variable``) + JSON side-car."""
    meta = {"host": run.host, "command": run.command, "wall_time_s": run.wall_time_s,
            "rows": int(len(run.data)), "notes": run.notes}
    meta.update(sidecar or {})
    return write_result(out, run.columns, run.data, meta)


def check_columns(host: str, wanted: Sequence[str], available: Sequence[str], log: str = "") -> None:
    missing = [c for c in wanted if c not in available]
    if missing:
        raise HostError(host, f"the host's result lacks column(s) {missing[:6]}"
                        f"{' ...' if len(missing) > 6 else ''}", log)


def read_system(host: str, ssp, stop_time: float | None):
    """The SSP's system and its grid (step h [s], stop time [s], number of steps) for ``host``.

    Raises
    ------
    HostError
        An unreadable SSP, no step size, or a stop time that is not a whole number of steps.
    HostUnsupported
        An FMU of an FMI version the host cannot load (:mod:`.fmi_versions`).
    """
    from ..ssp import HOSTS, SspError, read_ssp
    from .fmi_versions import fmu_versions, refusal

    try:
        system = read_ssp(ssp)
    except SspError as err:
        raise HostError(host, str(err)) from None
    reason = refusal(host, fmu_versions(ssp, [c.source for c in system.components]), HOSTS)
    if reason:
        raise HostUnsupported(host, reason)
    h = system.step_size
    stop = system.stop_time if stop_time is None else float(stop_time)
    if not (math.isfinite(h) and h > 0):
        raise HostError(host, f"{ssp}: no step size in the SSD (osp:FixedStepAlgorithm baseStepSize)")
    steps = round((stop - system.start_time) / h)
    if steps < 1 or abs(system.start_time + steps * h - stop) > 1e-9 * max(1.0, stop):
        raise HostError(host, f"stop time {stop!r} s is not a positive multiple of the step size {h} s")
    return system, h, stop, steps
