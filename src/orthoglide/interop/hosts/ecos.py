"""ecos (PyPI ``ecospy``) as a host: its native C++ CLI ``ecos simulate`` on the SSP, optionally
with every FMU in its own ``proxyfmu`` process (``--proxy``).

Quirks of ecos 0.7.2 handled here (docs/hosts/ecos.md):

- the wheel ships ``binaries/ecos`` and ``binaries/proxyfmu`` without the executable bit: the
  driver uses executable copies in a cache folder (``$XDG_CACHE_HOME/orthoglide-fmi/``);
  they need Debian's ``libtbb12`` (``scripts/install-system-deps.sh``);
- native host: it runs in our environment (:func:`~orthoglide.interop.hosts.common.host_environment`);
  the pythonfmu FMUs load their Python themselves (their shim, ``fmu_support.loader``);
- parameters of the SSD's bindings are applied only with ``--parameterSet default``;
- a run of fewer than 10 steps crashes (integer division by zero in its progress report): the
  driver runs at least 10 steps and keeps the ones asked for;
- it unzips an SSP with the ``unzip`` program into its temporary folder and leaves that copy
  there; given a folder with a SystemStructure.ssd it takes it as it is: the driver unzips the
  SSP itself (Python's zipfile; the FMUs in it are stored) and passes the folder, the time of
  unzipping and removing it included in the run's wall time;
- the time is accumulated (``t += h``) and the loop runs while ``t + h <= stop``: the driver asks
  for half a step more and labels row k with ``t0 + k·h`` from the iteration counter;
- the CSV has 6 decimals (``std::to_string``): about 5e-7 of each column's unit;
- by default it logs every variable of every FMU (a get and a formatted number each per step):
  the driver passes a CSV configuration (``--csvConfig``, :func:`csv_config`) naming only the
  columns it reads (:func:`logged_columns`);
- it steps the FMUs on a oneTBB thread pool, and after every step it applies the exchanged
  values on that pool whatever ``--noParallel`` says: the driver passes ``--noParallel`` and
  keeps the process on one CPU (:mod:`.affinity`), where oneTBB runs its loops inline;
- after each step it sets the inputs of the next point and reads every output again before
  logging, so the logged value of a feed-through output is the one evaluated on the *next*
  inputs, not the one it exchanged. For an output that feeds a connection the driver reports the
  value the host delivered (the logged value of the connected input); others as logged.
"""

from __future__ import annotations

import contextlib
import os
import shutil
import stat
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np


from .common import (read_system, DEFAULT_TIMEOUT, HostError, HostRun, check_columns, clean_environment,
                     host_scratch, host_environment, run_process)
from .affinity import one_cpu

__all__ = ["run", "available", "binaries", "proxy_source", "csv_config", "logged_columns", "HOST", "MIN_STEPS"]

HOST = "ecos"
MIN_STEPS = 10
PARAMETER_SET = "default"
_TBB_HINT = ("ecos needs Debian's libtbb12 (oneTBB runtime): run scripts/install-system-deps.sh as root, "
             "or `apt-get install libtbb12`")


def _cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "orthoglide-fmi"


def binaries() -> tuple[Path, Path]:
    """Executable ``ecos`` and ``proxyfmu`` of the installed ecospy (copied once if needed)."""
    try:
        import ecospy  # noqa: F401  (importing loads libecosc.so, which also needs libtbb)
    except ImportError as err:
        raise HostError(HOST, f"ecospy is not installed ({err}); pip install 'orthoglide-fmi[hosts]'") from None
    except OSError as err:
        raise HostError(HOST, f"ecospy cannot load its library: {err}; {_TBB_HINT}") from None
    from importlib import metadata

    source = Path(ecospy.__file__).parent / "binaries"
    exe = ".exe" if os.name == "nt" else ""
    wanted = [source / f"ecos{exe}", source / f"proxyfmu{exe}"]
    for path in wanted:
        if not path.is_file():
            raise HostError(HOST, f"{path} is missing from the ecospy package")
    if all(os.access(p, os.X_OK) for p in wanted):
        return wanted[0], wanted[1]
    target = _cache_dir() / f"ecos-{metadata.version('ecospy')}"
    copies = [target / p.name for p in wanted]
    if not all(c.is_file() and c.stat().st_size == p.stat().st_size and os.access(c, os.X_OK)
               for c, p in zip(copies, wanted)):
        target.mkdir(parents=True, exist_ok=True)
        for p, c in zip(wanted, copies):
            tmp = c.with_name(f".{c.name}.{os.getpid()}")
            shutil.copyfile(p, tmp)
            tmp.chmod(tmp.stat().st_mode | stat.S_IXUSR | stat.S_IXGRP | stat.S_IXOTH)
            os.replace(tmp, c)
    return copies[0], copies[1]


#: the programs ecos runs itself (it unzips the SSP and the FMUs with ``unzip``, then ``sh -c chmod``)
TOOLS = ("unzip", "sh", "chmod")


def _tools_dir() -> Path:
    """A folder of links to :data:`TOOLS` only: the PATH of a clean environment (no Python on it)."""
    target = _cache_dir() / "ecos-tools"
    target.mkdir(parents=True, exist_ok=True)
    for name in TOOLS:
        found = shutil.which(name)
        if found is None:
            raise HostError(HOST, f"ecos needs `{name}` on PATH (Debian package {'unzip' if name == 'unzip' else 'coreutils'})")
        link = target / name
        if not link.exists():
            tmp = target / f".{name}.{os.getpid()}"
            tmp.symlink_to(found)
            os.replace(tmp, link)
    return target


def available() -> tuple[bool, str]:
    try:
        ecos, _ = binaries()
        run_process(HOST, [str(ecos), "--version"], tempfile.gettempdir(), host_environment(), timeout=30)
    except HostError as err:
        text = str(err)
        if "libtbb" in text:
            return False, f"libtbb12 is not installed ({_TBB_HINT})"
        return False, text
    return True, ""


def proxy_source(fmu: str, remote: str | None = None) -> str:
    """The SSD ``source`` that makes ecos run ``fmu`` (path in the SSP) in a proxyfmu process.

    ``remote`` is ``host:port`` of a ``proxyfmu boot --port P`` service on another machine;
    without it ecos starts a local proxyfmu process per instance.
    """
    return f"proxyfmu://{remote or 'localhost'}?file={fmu}"


def _unpacked(ssp: Path, folder: Path) -> Path:
    """Unzip ``ssp`` into ``folder``: ecos then takes the folder (``--path`` of a folder with a
    SystemStructure.ssd) instead of unzipping the SSP itself with the ``unzip`` program (a process
    of its own, and 0.7.2 leaves that copy behind)."""
    try:
        with zipfile.ZipFile(ssp) as zf:
            zf.extractall(folder)
    except zipfile.BadZipFile as err:
        raise HostError(HOST, f"{ssp} is not a zip archive ({err})") from None
    return folder


def _proxied_copy(ssp: Path, folder: Path, remote: str | None) -> Path:
    """Unzip ``ssp`` into ``folder`` with every component source rewritten to proxyfmu."""
    from lxml import etree

    from ..ssp import NS

    _unpacked(ssp, folder)
    ssd = folder / "SystemStructure.ssd"
    tree = etree.parse(str(ssd))
    for component in tree.getroot().iter(f"{{{NS['ssd']}}}Component"):
        component.set("source", proxy_source(component.get("source"), remote))
    tree.write(str(ssd), xml_declaration=True, encoding="UTF-8")
    return folder


def logged_columns(system) -> list[str]:
    """The CSV column (``component.variable``) :func:`run` reads for each of ``system.columns``, in
    that order: for an output that feeds a connection, the input it feeds (the value ecos
    delivered; the first connection if it feeds several), else the output itself."""
    delivered = {}
    for src, svar, dst, dvar in system.connections:
        delivered.setdefault(f"{src}.{svar}", f"{dst}.{dvar}")
    return [delivered.get(column, column) for column in system.columns]


def csv_config(columns: list[str]) -> str:
    """ecos's CSV configuration (schema ``CsvConfig.xsd`` of ecos: ``ecos:CsvConfig`` /
    ``ecos:components`` / ``ecos:component name`` / ``ecos:variable name``) that logs ``columns``
    (``component.variable``) only; ecos writes ``iterations`` and ``time`` in any case. ecos
    matches the root element by its prefixed name, so the prefix must be ``ecos``."""
    from xml.sax.saxutils import quoteattr

    by_component: dict[str, list[str]] = {}
    for column in columns:
        component, variable = column.split(".", 1)
        by_component.setdefault(component, []).append(variable)
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             '<ecos:CsvConfig xmlns:ecos="http://github.com/Ecos-platform/libecos/resources/schema/CsvConfig">',
             "  <ecos:components>"]
    for component, variables in by_component.items():
        lines.append(f"    <ecos:component name={quoteattr(component)}>")
        lines += [f"      <ecos:variable name={quoteattr(v)}/>" for v in variables]
        lines.append("    </ecos:component>")
    lines += ["  </ecos:components>", "</ecos:CsvConfig>", ""]
    return "\n".join(lines)


def _read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with open(path) as handle:
        header = [h.strip() for h in handle.readline().split(",")]
    names = []
    for h in header:
        names.append(h.split("[", 1)[0].replace("::", ".") if "::" in h else h)
    data = np.genfromtxt(path, delimiter=",", skip_header=1, dtype=float, ndmin=2)
    return names, data


def run(ssp: str | Path, stop_time: float | None = None, timeout: float = DEFAULT_TIMEOUT,
        proxy: bool = False, remote: str | None = None, clean: bool = False, all_cpus: bool = False) -> HostRun:
    """Simulate ``ssp`` with ``ecos simulate``; ``proxy``: every FMU in its own proxyfmu process;
    ``clean``: in a clean environment (:func:`~.common.clean_environment`) instead of ours;
    ``all_cpus``: ecos not kept on one CPU (:mod:`.affinity`)."""
    ssp = Path(ssp).resolve()
    system, h, stop, steps = read_system(HOST, ssp, stop_time)
    ecos, proxyfmu = binaries()
    run_steps = max(steps, MIN_STEPS)
    notes = ["Jacobi exchange (ecos fixed_step_algorithm)",
             "t0: ecos exchanges during initialisation mode, then once more after it",
             "CSV printed with 6 decimals",
             "connected feed-through outputs: the value delivered to the connected input",
             "CSV of the columns read only (--csvConfig); FMUs stepped in turn (--noParallel)"]
    if run_steps != steps:
        notes.append(f"ran {run_steps} steps (ecos crashes below {MIN_STEPS}), kept {steps}")
    with host_scratch("orthoglide-ecos-") as tmp:
        tmp = Path(tmp)
        (tmp / "tmp").mkdir()
        started = time.perf_counter()  # the driver's unpacking counts in the wall time
        if proxy or remote:
            target = _proxied_copy(ssp, tmp / "system", remote)
            notes.append(f"every FMU in its own proxyfmu process ({remote or 'local'})")
        else:
            target = _unpacked(ssp, tmp / "system")
            notes.append("SSP unpacked by the driver, ecos given the folder (time included)")
        unpacking = time.perf_counter() - started
        csv = tmp / "system.csv"
        config = tmp / "CsvConfig.xml"
        config.write_text(csv_config(logged_columns(system)), encoding="utf-8")
        command = [str(ecos), "simulate", "--path", str(target), "--stepSize", repr(h),
                   "--startTime", repr(system.start_time),
                   "--stopTime", repr(system.start_time + (run_steps + 0.5) * h),
                   "--parameterSet", PARAMETER_SET, "--logLevel", "warn",
                   "--csvConfig", str(config), "--noParallel"]
        env = (clean_environment([proxyfmu.parent, _tools_dir()]) if clean
               else host_environment(extra_path=[proxyfmu.parent]))
        env["TMPDIR"] = str(tmp / "tmp")  # its unzipped copies, removed with ours (host_scratch)
        if clean:
            notes.append("clean environment: " + " ".join(f"{k}={v}" for k, v in env.items()))
        with (contextlib.nullcontext() if all_cpus else one_cpu()) as cpu:  # ecos's pools cost more than they spread
            output, wall = run_process(HOST, command, tmp, env, timeout)
        started = time.perf_counter()
        shutil.rmtree(target)
        wall += unpacking + time.perf_counter() - started
        if all_cpus:
            notes.append("ecos on every CPU (--all-cpus)")
        elif cpu is not None:
            notes.append(f"ecos kept on CPU {cpu} (sched_setaffinity, as taskset -c {cpu})")
        _raise_on_logged_errors(output)
        if not csv.exists():
            raise HostError(HOST, f"ecos wrote no CSV ({csv.name})", output)
        names, data = _read_csv(csv)
    check_columns(HOST, ["iterations", *logged_columns(system)], names, output)
    if len(data) < steps + 1:
        raise HostError(HOST, f"the CSV has {len(data)} rows, expected {steps + 1} (the run stopped early)",
                        output)
    data = data[: steps + 1]
    iterations = data[:, names.index("iterations")]
    if not np.array_equal(iterations, np.arange(steps + 1)):
        raise HostError(HOST, "the CSV's iteration counter is not 0, 1, 2, ...", output)
    logged = logged_columns(system)
    times = system.start_time + h * iterations
    rows = np.column_stack([times, *(data[:, names.index(c)] for c in logged)])
    if not np.all(np.isfinite(rows)):
        bad = [system.columns[j - 1] for j in range(1, rows.shape[1]) if not np.all(np.isfinite(rows[:, j]))]
        raise HostError(HOST, f"non-finite values in {bad[:4]} (an FMU failed; ecos continues after a "
                        "discarded step)", output)
    return HostRun(HOST, ["time", *system.columns], rows, command, wall, notes)


def _raise_on_logged_errors(output: str) -> None:
    """ecos logs a failed FMI call (fmi2Error/fmi2Discard) and goes on: treat it as a failure."""
    errors = [line for line in output.splitlines() if "[error]" in line.lower() or "[err]" in line.lower()
              or "fmi2error" in line.lower() or "discard" in line.lower()]
    if errors:
        raise HostError(HOST, "an FMU reported an error during the run", "\n".join(errors[-15:]))
