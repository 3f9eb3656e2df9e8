"""libcosim (PyPI ``libcosimpy``, the Open Simulation Platform's co-simulation library) as a host.

The child process loads the SSP with ``CosimExecution.from_ssp_file`` (which applies the
component's first bound parameter set, i.e. our ``default`` SSV), observes every Real output with
a time-series observer and runs the fixed-step algorithm. Quirks (docs/hosts/libcosim.md):

- step sizes and times are integers in nanoseconds (2.5 ms = 2 500 000 ns);
- fixed-step algorithm = Jacobi: every simulator sets its inputs, steps and reads its outputs,
  then the connections are transferred; a feed-through output seen at t_k is the one committed
  at t_{k-1}; its initialisation iterates the exchange in initialisation mode (N passes) and
  transfers once more after ``fmi2ExitInitializationMode``;
- the FMUs run in the Python process of libcosimpy (libpython is there already), on libcosim's
  worker threads (``hardware_concurrency() - 1`` of them, no C API to choose): the child keeps
  itself on one CPU before it creates the execution (:mod:`.affinity`), as the C host does;
- for native FMUs (``clean``) the C host :func:`c_host` reads the values after every step from
  a last-value observer and writes a binary table (:func:`read_table`); the Python child keeps
  the time-series observer, which gets only the observed variables from the FMUs (a last-value
  observer gets every variable of every FMU after each step: cheap in C, a Python call each in
  a pythonfmu FMU).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np


from ...errors import HostUnsupported
from .common import read_system, DEFAULT_TIMEOUT, HostError, HostRun, check_columns, host_scratch, run_process

__all__ = ["run", "available", "c_host", "read_table", "HOST", "NANOSECONDS"]

HOST = "libcosim"
NANOSECONDS = 1_000_000_000


def available() -> tuple[bool, str]:
    try:
        import libcosimpy.CosimExecution  # noqa: F401
    except (ImportError, OSError) as err:
        return False, f"libcosimpy is not importable ({err}); pip install 'orthoglide-fmi[hosts]'"
    return True, ""


def run(ssp: str | Path, stop_time: float | None = None, timeout: float = DEFAULT_TIMEOUT,
        proxy: bool = False, clean: bool = False, all_cpus: bool = False) -> HostRun:
    """Simulate ``ssp`` with libcosim's fixed-step algorithm; return our columns. ``clean``: through
    libcosim's C library in a C host (:func:`c_host`) with a clean environment, no Python in the
    process (for SSPs of native FMUs); ``all_cpus``: the host not kept on one CPU (:mod:`.affinity`)."""
    if proxy:
        raise HostUnsupported(HOST, "--proxy is only available with --host ecos (use libcosim's proxyfmu "
                        "URIs in an OSP configuration instead)")
    ssp = Path(ssp).resolve()
    system, h, stop, steps = read_system(HOST, ssp, stop_time)
    step_ns = round(h * NANOSECONDS)
    if abs(step_ns / NANOSECONDS - h) > 1e-15:
        raise HostError(HOST, f"step size {h!r} s is not a whole number of nanoseconds")
    if clean:
        return _run_c_host(ssp, system, h, steps, step_ns, timeout, all_cpus)
    with host_scratch("orthoglide-libcosim-") as tmp:
        (Path(tmp) / "tmp").mkdir()
        result = Path(tmp) / "result.npz"
        columns = ",".join(system.columns)
        command = [sys.executable, "-m", "orthoglide.interop.hosts.libcosim", *(["--all-cpus"] if all_cpus else []),
                   str(ssp), str(result), str(step_ns), str(steps), columns]
        output, wall = run_process(HOST, command, tmp, {**_env(), "TMPDIR": str(Path(tmp) / "tmp")}, timeout)
        if not result.exists():
            raise HostError(HOST, "libcosim wrote no result", output)
        with np.load(result, allow_pickle=False) as npz:
            names = [str(n) for n in npz["names"]]
            data = npz["data"]
            error = str(npz["error"]) if "error" in npz else ""
    if error:
        raise HostError(HOST, error, output)
    check_columns(HOST, system.columns, names, output)
    if len(data) != steps + 1:
        raise HostError(HOST, f"expected {steps + 1} samples, got {len(data)}", output)
    time = system.start_time + h * np.arange(steps + 1)
    rows = np.column_stack([time, data[:, [names.index(c) for c in system.columns]]])
    notes = ["Jacobi exchange (libcosim fixed_step_algorithm)", f"step size {step_ns} ns",
             "t0: libcosim iterates the exchange in initialisation mode, then transfers once more",
             "host on every CPU (--all-cpus)" if all_cpus else
             "host kept on the CPU it started on (os.sched_setaffinity in the child)"]
    return HostRun(HOST, ["time", *system.columns], rows, command, wall, notes)


_C_HOST_SOURCE = Path(__file__).parent / "c" / "libcosim_host.c"


def _libcosimc() -> Path:
    import libcosimpy

    library = Path(libcosimpy.__file__).parent / "libcosimc" / "libcosimc.so"
    if not library.is_file():
        raise HostError(HOST, f"{library} is missing from the libcosimpy package")
    return library


def c_host() -> Path:
    """The C host ``libcosim_host`` (c/libcosim_host.c) linked against libcosimpy's libcosimc.so,
    compiled once into the user cache (rebuilt when the source or the library changes)."""
    import hashlib
    import os

    from native_fmus.compiler import find_c_compiler

    from .ecos import _cache_dir

    library = _libcosimc()
    # -rdynamic: the host's get_nprocs() is the one libstdc++ finds (c/libcosim_host.c)
    flags = ["-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-rdynamic"]
    digest = hashlib.sha256(_C_HOST_SOURCE.read_bytes() + str(library).encode() + " ".join(flags).encode())
    target = _cache_dir() / f"libcosim_host-{digest.hexdigest()[:16]}"
    if target.is_file() and os.access(target, os.X_OK):
        return target
    cc = find_c_compiler()
    if cc is None:
        raise HostError(HOST, "no C compiler to build the C host of libcosim (scripts/install-system-deps.sh)")
    target.parent.mkdir(parents=True, exist_ok=True)
    partial = target.with_name(f".{target.name}.{os.getpid()}")
    run_process(HOST, [cc, *flags, "-o", str(partial), str(_C_HOST_SOURCE), f"-L{library.parent}", "-l:libcosimc.so",
                       f"-Wl,-rpath,{library.parent}"], tempfile.gettempdir(), dict(os.environ), timeout=120)
    os.replace(partial, target)
    return target


#: magic of the C host's result table (c/libcosim_host.c, write_table)
TABLE_MAGIC = b"OGTABLE1"


def read_table(path: str | Path) -> np.ndarray:
    """The C host's result: 8 bytes ``OGTABLE1``, rows and columns as little-endian uint64, then
    rows x columns little-endian float64, row-major."""
    path = Path(path)
    raw = path.read_bytes()
    if len(raw) < 24 or raw[:8] != TABLE_MAGIC:
        raise HostError(HOST, f"{path.name} is not a result table of the C host")
    rows, columns = (int(v) for v in np.frombuffer(raw, "<u8", count=2, offset=8))
    if len(raw) != 24 + 8 * rows * columns:
        raise HostError(HOST, f"{path.name}: {len(raw)} bytes for {rows} x {columns} values")
    return np.frombuffer(raw, "<f8", offset=24).reshape(rows, columns)


def _run_c_host(ssp: Path, system, h: float, steps: int, step_ns: int, timeout: float,
                all_cpus: bool = False) -> HostRun:
    from .common import clean_environment

    host = c_host()
    with host_scratch("orthoglide-libcosim-") as tmp:
        (Path(tmp) / "tmp").mkdir()
        env = {**clean_environment(), "TMPDIR": str(Path(tmp) / "tmp")}  # its unzipped copies (host_scratch)
        result = Path(tmp) / "result.bin"
        command = [str(host), *(["--all-cpus"] if all_cpus else []), str(ssp), str(step_ns), str(steps), str(result),
                   *system.columns]
        output, wall = run_process(HOST, command, tmp, env, timeout)
        if not result.exists():
            raise HostError(HOST, "the C host wrote no result", output)
        data = read_table(result)
    if data.shape != (steps + 1, len(system.columns)):
        raise HostError(HOST, f"expected {steps + 1} x {len(system.columns)} samples, got {data.shape}", output)
    time = system.start_time + h * np.arange(steps + 1)
    notes = ["Jacobi exchange (libcosim fixed_step_algorithm)", f"step size {step_ns} ns",
             "libcosim's C library (libcosimc) in a C host, clean environment (no variable inherited; "
             "TMPDIR set to the run's own temporary folder)",
             "host on every CPU (--all-cpus)" if all_cpus else "host kept on the CPU it started on (sched_setaffinity)"]
    return HostRun(HOST, ["time", *system.columns], np.column_stack([time, data]), command, wall, notes)


def _env() -> dict:
    import os

    return dict(os.environ)


# -- child process ------------------------------------------------------------------------------
def _child(ssp: str, out: str, step_ns: int, steps: int, columns: list[str], all_cpus: bool = False) -> int:
    from libcosimpy.CosimEnums import CosimExecutionState, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver

    def fail(message: str) -> int:
        np.savez(out, names=np.array(columns), data=np.zeros((0, len(columns))), error=np.array(message))
        return 0

    from orthoglide.interop.hosts.affinity import pin_this_process

    if not all_cpus:
        pin_this_process()  # before the execution creates its worker threads (affinity.py)
    try:
        execution = CosimExecution.from_ssp_file(ssp, step_size=step_ns)
    except AssertionError as err:
        from libcosimpy._internal import get_last_error_message

        return fail(f"cannot load the SSP: {get_last_error_message() or err}")
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    where = []
    for column in columns:
        component, variable = column.split(".", 1)
        index = execution.slave_index_from_instance_name(component)
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        if variable not in refs:
            return fail(f"libcosim does not see {column}")
        observer.start_time_series(index, refs[variable], CosimVariableType.REAL)
        where.append((index, refs[variable]))
    ok = execution.step(steps)
    if not ok or execution.status().state == CosimExecutionState.ERROR.value:
        from libcosimpy._internal import get_last_error_message

        return fail(f"the simulation failed at t = {execution.status().current_time / 1e9:g} s: "
                    f"{get_last_error_message()}")
    data = np.empty((steps + 1, len(columns)))
    for j, (index, ref) in enumerate(where):
        # libcosimpy 0.0.6 returns (times, step numbers, samples) trimmed by the count of zero step
        # numbers, which drops one sample whenever step 0 is included: read step 0..n-1, then n
        _, head_steps, head = observer.time_series_real_samples(index, ref, from_step=0, sample_count=steps + 1)
        _, tail_steps, tail = observer.time_series_real_samples(index, ref, from_step=steps, sample_count=1)
        values, step_numbers = [*head[:steps], *tail[:1]], [*head_steps[:steps], *tail_steps[:1]]
        if len(values) != steps + 1 or list(step_numbers) != list(range(steps + 1)):
            return fail(f"{columns[j]}: {len(values)} samples (steps {list(step_numbers)[:3]}...), "
                        f"expected {steps + 1}")
        data[:, j] = values
    np.savez(out, names=np.array(columns), data=data)
    return 0


if __name__ == "__main__":
    arguments = sys.argv[1:]
    spread = arguments[:1] == ["--all-cpus"]
    ssp_path, out_path, step_text, steps_text, column_text = arguments[1:6] if spread else arguments[:5]
    sys.exit(_child(ssp_path, out_path, int(step_text), int(steps_text), column_text.split(","), all_cpus=spread))
