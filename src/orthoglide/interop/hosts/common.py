"""What every host driver shares: the environment a native host needs to load pythonfmu FMUs,
a subprocess runner that never hangs, the conversion of a host's samples into our result CSV,
and :class:`HostError`.

pythonfmu's Linux binary (``binaries/linux64/<Model>.so``) calls the CPython API but does not
link ``libpython``; inside a Python process (FMPy, libcosimpy) the symbols are already there, a
native host (ecos, proxyfmu, libcosim's C++ tools, Simulink) must preload the library. The
interpreter it then starts embedded does not know our virtual environment either: without
``PYTHONHOME``/``PYTHONPATH`` the FMU's ``import numpy`` fails. :func:`native_environment`
sets both (DESIGN.md §4).
"""

from __future__ import annotations

import math

import os
import signal
import site
import subprocess
import sys
import sysconfig
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np

from orchestration import write_result

__all__ = ["HostError", "HostRun", "libpython_path", "native_environment", "clean_environment", "run_process", "read_system",
           "write_host_result", "host_scratch", "DEFAULT_TIMEOUT"]

DEFAULT_TIMEOUT = 600.0  # [s] wall-clock limit of one host run


class HostError(RuntimeError):
    """A host is missing, crashed, reported an error, timed out or wrote an unusable result."""

    def __init__(self, host: str, message: str, log: str = ""):
        text = f"{host}: {message}"
        if log.strip():
            tail = "\n    ".join(log.strip().splitlines()[-15:])
            text += f"\n  host output (last lines):\n    {tail}"
        super().__init__(text)
        self.host, self.message, self.log = host, message, log


@dataclass
class HostRun:
    """A converted host result: columns (``time`` first), rows, and what the run did."""

    host: str
    columns: list[str]
    data: np.ndarray
    command: list[str]
    wall_time_s: float
    notes: list[str]


def libpython_path() -> Path:
    """The shared libpython of the running interpreter (``sysconfig`` LDLIBRARY/INSTSONAME in LIBDIR)."""
    libdir = sysconfig.get_config_var("LIBDIR") or ""
    names = [sysconfig.get_config_var(k) for k in ("INSTSONAME", "LDLIBRARY")]
    for name in names:
        if name and (name.endswith((".so", ".dylib")) or ".so." in name):
            candidate = Path(libdir) / name
            if candidate.exists():
                return candidate
    raise HostError("environment", f"no shared libpython found (LIBDIR={libdir!r}, names={names}); "
                    "pythonfmu FMUs in a native host need a Python built with --enable-shared")


def _site_packages() -> list[str]:
    paths = list(site.getsitepackages()) if hasattr(site, "getsitepackages") else []
    purelib = sysconfig.get_paths()["purelib"]
    if purelib not in paths:
        paths.insert(0, purelib)
    return [p for p in paths if Path(p).is_dir()]


def native_environment(base: Mapping[str, str] | None = None, extra_path: Sequence[str | Path] = ()
                       ) -> dict[str, str]:
    """Environment of a native host process that loads pythonfmu FMUs.

    - ``LD_PRELOAD``: libpython (prepended to any existing value);
    - ``PYTHONHOME``: the base installation (stdlib) of this interpreter;
    - ``PYTHONPATH``: this environment's site-packages (numpy, scipy, ...), so the FMUs'
      imports resolve as in our own master;
    - ``PYTHONEXECUTABLE``: this interpreter (read by some embedders; harmless elsewhere);
    - ``PYTHONNOUSERSITE=1``: no user site-packages in the middle;
    - ``PATH``: ``extra_path`` first (e.g. the folder of ``proxyfmu``).
    """
    env = dict(os.environ if base is None else base)
    lib = str(libpython_path())
    preload = [p for p in env.get("LD_PRELOAD", "").split(":") if p and p != lib]
    env["LD_PRELOAD"] = ":".join([lib, *preload])
    env["PYTHONHOME"] = sys.base_prefix
    python_path = [*_site_packages(), *[p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]]
    env["PYTHONPATH"] = os.pathsep.join(dict.fromkeys(python_path))
    env["PYTHONEXECUTABLE"] = sys.executable
    env["PYTHONNOUSERSITE"] = "1"
    if extra_path:
        env["PATH"] = os.pathsep.join([*(str(p) for p in extra_path), env.get("PATH", "")])
    return env


def clean_environment(extra_path: Sequence[str | Path] = ()) -> dict[str, str]:
    """Environment of a host process that loads native FMUs only, as ``env -i PATH=<extra_path>``
    gives it: nothing inherited (no ``LD_PRELOAD``, ``PYTHONHOME``, ``PYTHONPATH``), and ``PATH``
    holds ``extra_path`` alone (the host's own folder: no Python on it)."""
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
    """
    from ..ssp import SspError, read_ssp

    try:
        system = read_ssp(ssp)
    except SspError as err:
        raise HostError(host, str(err)) from None
    h = system.step_size
    stop = system.stop_time if stop_time is None else float(stop_time)
    if not (math.isfinite(h) and h > 0):
        raise HostError(host, f"{ssp}: no step size in the SSD (osp:FixedStepAlgorithm baseStepSize)")
    steps = round((stop - system.start_time) / h)
    if steps < 1 or abs(system.start_time + steps * h - stop) > 1e-9 * max(1.0, stop):
        raise HostError(host, f"stop time {stop!r} s is not a positive multiple of the step size {h} s")
    return system, h, stop, steps
