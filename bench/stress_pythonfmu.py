"""Stress harness of the pythonfmu FMUs (the exit abort of pythonfmu's stock loader): many short
processes, each loading the five pythonfmu FMUs (trajectory, CTC, GPC, RGPC, plant) in one of the
patterns that hosts use, with glibc's heap checks on; prints the crashes per pattern.

Patterns (:data:`PATTERNS`): one set, or two sets of the five FMUs extracted separately; instances
freed (``fmi2Terminate`` + ``fmi2FreeInstance``) or the process exiting with them alive; after an FMU
error (a parameter out of range, a step refused at the workspace boundary); after ``fmi2Reset`` and
re-instantiation; the plant started at the trajectory's first point or 29 mm away from it (large
first forces, several hundred N); with a native (C) controller FMU beside them; under FMPy (our
:class:`orchestration.FmuComponent`) and under the third-party hosts ecos (native and with
``proxyfmu``), libcosim and FMPy's ``simulate_ssp``, driven through ``orthoglide.interop.hosts`` on an
exported SSP.

Every process runs with ``MALLOC_CHECK_=3`` (glibc's malloc checks, which abort on the first
inconsistency; glibc >= 2.34 needs ``libc_malloc_debug.so.0`` preloaded for it, done here when the
library exists) and ``MALLOC_PERTURB_`` (freed and new memory filled with a byte that changes from
process to process). ``--valgrind`` runs the FMPy processes under valgrind's memcheck with
``PYTHONMALLOC=malloc`` instead and counts the invalid reads, writes and frees it reports (the
first bad access, not the later abort); valgrind's false positive in the dynamic loader's
``strncmp`` of an RPATH is left out.

A process counts as:

- *abort*: killed by SIGABRT (exit code 134 in a shell), in the process itself or in a host it runs;
- *crash*: any other signal, or an exit code other than 0, or no final report (died silently);
- *glibc*: a glibc heap message (``corrupted double-linked list``, ``double free``, ``free():`` ...)
  on its stderr or in the host's output.

Usage::

    .venv/bin/python bench/stress_pythonfmu.py                       # long form: 520 processes
    .venv/bin/python bench/stress_pythonfmu.py --processes 40 --steps 200   # the short form of make test
    .venv/bin/python bench/stress_pythonfmu.py --valgrind --processes 6 --steps 50
    .venv/bin/python bench/stress_pythonfmu.py --fmus other/fmus --patterns fmpy-2sets-exit-mismatch

Exit status 0 when no process aborted, crashed or printed a glibc message, 1 otherwise, 2 for a
usage error. ``--json FILE`` writes the per-pattern counts and every bad process.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

SAMPLE_TIME = 2.5e-3  # communication step h [s] of every FMU
MISMATCH = 0.029  # distance of the plant's start from the trajectory's first point [m] (along x)
BOUNDARY_FORCE = 3000.0  # constant force on actuator 1 that drives the plant out of its workspace [N]
CONTROLLERS = ("CtcController", "GpcController", "RgpcController")
FIVE = ("TrajectoryGenerator", *CONTROLLERS, "OrthoglidePlant")
GLIBC_MESSAGE = re.compile(
    r"corrupted (double-linked list|size vs\. prev_size|top size)|double free|free\(\): |malloc\(\): |"
    r"malloc_consolidate\(\)|munmap_chunk\(\)|realloc\(\): |\*\*\* glibc detected|MALLOC_CHECK_")
VALGRIND_ERROR = re.compile(r"^==\d+== (Invalid (read|write|free)|Mismatched free|Source and destination overlap)")


@dataclass(frozen=True)
class Pattern:
    """How one process uses the FMUs.

    Attributes
    ----------
    host : str
        ``fmpy`` (our FmuComponent in the process itself), or a host of ``orthoglide.interop.hosts``.
    sets : int
        Sets of the five FMUs, each extracted into its own folder (1 or 2).
    teardown : str
        ``free``: fmi2Terminate + fmi2FreeInstance of every instance; ``exit``: the process exits
        with every instance alive.
    start : str
        ``matched``: the plant starts at the trajectory's first point; ``mismatch``: 29 mm away.
    event : str
        ``none``, ``bad-parameter`` (a plant parameter out of its range: fmi2Error at
        initialisation), ``boundary`` (a constant force pushes the plant until it refuses a step at
        its workspace boundary), ``reset`` (fmi2Reset and a second run, then one instance freed and
        instantiated again from the same extraction).
    proxy : bool
        ecos only: every FMU in its own ``proxyfmu`` process.
    native : bool
        FMPy only: a native (C) CtcController from ``<fmus>/native/`` beside the pythonfmu FMUs,
        instantiated, initialised and stepped with the closing controller's inputs.
    """

    host: str = "fmpy"
    sets: int = 1
    teardown: str = "free"
    start: str = "mismatch"
    event: str = "none"
    proxy: bool = False
    native: bool = False


PATTERNS: dict[str, Pattern] = {
    "fmpy-1set-free-matched": Pattern(sets=1, teardown="free", start="matched"),
    "fmpy-1set-exit-mismatch": Pattern(sets=1, teardown="exit"),
    "fmpy-2sets-free-mismatch": Pattern(sets=2, teardown="free"),
    "fmpy-2sets-exit-mismatch": Pattern(sets=2, teardown="exit"),  # the exit abort's first reproducer
    "fmpy-2sets-exit-mismatch-native": Pattern(sets=2, teardown="exit", native=True),
    "fmpy-2sets-exit-matched": Pattern(sets=2, teardown="exit", start="matched"),
    "fmpy-bad-parameter-exit": Pattern(sets=1, teardown="exit", event="bad-parameter"),
    "fmpy-bad-parameter-free": Pattern(sets=1, teardown="free", event="bad-parameter"),
    "fmpy-boundary-exit": Pattern(sets=1, teardown="exit", event="boundary"),
    "fmpy-reset-exit": Pattern(sets=1, teardown="exit", event="reset"),
    "fmpy-reset-free": Pattern(sets=2, teardown="free", event="reset"),
    "ecos": Pattern(host="ecos"),
    "ecos-proxy": Pattern(host="ecos", proxy=True),
    "libcosim": Pattern(host="libcosim"),
    "fmpy-ssp": Pattern(host="fmpy-ssp"),
}


# -- the child: one process, one pattern ---------------------------------------------------------
class _Set:
    """The five FMUs of one extraction, instantiated (FMPy through orchestration.FmuComponent)."""

    def __init__(self, fmus: Path, tag: str, reuse: bool):
        from orchestration import FmuComponent

        self.fmus, self.tag, self.reuse = fmus, tag, reuse
        self.parts = {name: FmuComponent(f"{name}{tag}", fmus / f"{name}.fmu", reuse_extraction=reuse)
                      for name in FIVE}
        for part in self.parts.values():
            part.instantiate()

    def initialize(self, start: str, event: str) -> list[str]:
        """Initialise every FMU; the plant at (or 29 mm from) the trajectory's first point."""
        from orchestration import FmuError

        trajectory, plant = self.parts["TrajectoryGenerator"], self.parts["OrthoglidePlant"]
        trajectory.initialize(0.0)
        first = trajectory.get_real(trajectory.value_references(("x_ref", "y_ref", "z_ref")))
        offset = MISMATCH if start == "mismatch" else 0.0
        plant.set_parameters({"initial_x": first[0] + offset, "initial_y": first[1],
                              "initial_z": first[2]})
        events = []
        if event == "bad-parameter":
            plant.set_parameters({"max_substep": 5.0})  # allowed: [1e-6, 0.1] s
        for name in CONTROLLERS:
            self.parts[name].initialize(0.0)
        try:
            plant.initialize(0.0)
        except FmuError as err:
            events.append(f"plant refused its parameters: {err.detail}")
        return events

    def run(self, steps: int, event: str, controller: str, t0: float = 0.0, beside=None) -> list[str]:
        """Close the loop trajectory -> ``controller`` -> plant for ``steps`` steps (the other two
        controllers, and the controller FMU ``beside`` if given, get the same inputs); return what
        went wrong (refused steps)."""
        from orchestration import FmuError

        p = dict(self.parts)
        if beside is not None:
            p[beside.name] = beside
        controllers = [n for n in p if n in CONTROLLERS or n == getattr(beside, "name", None)]
        preview = [f"q_ref_preview_{i}" for i in (1, 2, 3)]
        measured = [f"q_meas_{i}" for i in (1, 2, 3)] + [f"qd_meas_{i}" for i in (1, 2, 3)]
        forces = [f"force_{i}" for i in (1, 2, 3)]
        read_reference = p["TrajectoryGenerator"].real_reader(p["TrajectoryGenerator"].value_references(preview))
        read_plant = p["OrthoglidePlant"].real_reader(p["OrthoglidePlant"].value_references(measured))
        write_plant = p["OrthoglidePlant"].real_writer(p["OrthoglidePlant"].value_references(forces))
        writers = {n: p[n].real_writer(p[n].value_references(preview + measured)) for n in controllers}
        readers = {n: p[n].real_reader(p[n].value_references(forces)) for n in controllers}
        steppers = [part.stepper() for part in p.values()]
        self.largest_force = 0.0  # largest |Γ_i| the closing controller asked for [N]
        for k in range(steps):
            t = t0 + k * SAMPLE_TIME
            inputs = read_reference() + read_plant()
            for name in controllers:
                writers[name](inputs)
            try:  # a controller refuses to hand out a non-finite force (the uninitialised plant's q = 0)
                force = readers[controller]()
                for name in controllers:
                    if name != controller:
                        readers[name]()
            except FmuError as err:
                return [f"read refused at t = {t:.4f} s: {err.detail}"]
            self.largest_force = max(self.largest_force, *(abs(f) for f in force))
            write_plant([BOUNDARY_FORCE, 0.0, 0.0] if event == "boundary" else force)
            try:
                for step in steppers:
                    step(t, SAMPLE_TIME)
            except FmuError as err:
                return [f"step refused at t = {t:.4f} s: {err.detail}"]
        return []

    def reset(self, start: str) -> None:
        for part in self.parts.values():
            part.reset()
        self.initialize(start, "none")

    def reinstantiate(self, name: str, start: str) -> None:
        """Free ``name`` and instantiate it again from the same extracted folder."""
        from orchestration import FmuComponent

        self.parts[name].close()
        part = FmuComponent(f"{name}{self.tag}b", self.fmus / f"{name}.fmu", reuse_extraction=self.reuse)
        part.instantiate()
        self.parts[name] = part
        if name == "OrthoglidePlant":
            self.initialize(start, "none")  # the plant's start needs the trajectory's first point
        else:
            part.initialize(0.0)

    def free(self) -> None:
        for part in self.parts.values():
            part.close()


_ALIVE: list = []  # instances of an ``exit`` pattern stay referenced until the interpreter exits


def _native_controller(fmus: Path):
    """The native (C) CtcController of ``<fmus>/native/``, instantiated and initialised."""
    from orchestration import FmuComponent

    part = FmuComponent("CtcController_native", fmus / "native" / "CtcController.fmu")
    part.instantiate()
    part.initialize(0.0)
    return part


def run_fmpy(pattern: Pattern, fmus: Path, steps: int, seed: int) -> dict:
    controller = CONTROLLERS[seed % len(CONTROLLERS)]
    reuse = pattern.event == "reset"  # re-instantiation from the same folder (same library copy)
    if pattern.native and not (fmus / "native" / "CtcController.fmu").is_file():
        return {"unavailable": f"no native FMUs in {fmus / 'native'} (orthoglide build --flavour both)"}
    sets = [_Set(fmus, f"_{k}", reuse) for k in range(pattern.sets)]
    native = _native_controller(fmus) if pattern.native else None
    events = []
    for fmu_set in sets:
        events += fmu_set.initialize(pattern.start, pattern.event)
    for k, fmu_set in enumerate(sets):
        if pattern.event != "bad-parameter":  # the native FMU's time runs on with the first set only
            events += fmu_set.run(steps, pattern.event, controller, beside=native if k == 0 else None)
        else:
            events += fmu_set.run(2, pattern.event, controller)  # refused: the plant is not initialised
    if pattern.event == "reset":
        for fmu_set in sets:
            fmu_set.reset(pattern.start)
            events += fmu_set.run(steps // 2, "none", controller)
            fmu_set.reinstantiate("OrthoglidePlant", pattern.start)
            fmu_set.reinstantiate(controller, pattern.start)
            events += fmu_set.run(steps // 4, "none", controller)
    if pattern.teardown == "free":
        for fmu_set in sets:
            fmu_set.free()
    else:
        _ALIVE.extend([*sets, native])
    return {"controller": controller, "events": events,
            "largest_force_N": max(getattr(s, "largest_force", 0.0) for s in sets)}


def run_host_pattern(pattern: Pattern, fmus: Path, steps: int, seed: int) -> dict:
    """Export a short closed-loop SSP (plant 29 mm off for ``mismatch``) and run it in the host;
    a host that crashed is reported with its exit and output (the host runs in its own process)."""
    from orthoglide.interop.hosts import HostError, host_available, run_host
    from orthoglide.simulation.scenarios import Scenario, reference_trajectory
    from orthoglide.interop.ssp import export_ssp

    ok, reason = host_available(pattern.host)
    if not ok:
        return {"unavailable": reason}
    controller = ("ctc", "gpc", "rgpc")[seed % 3]
    scenario = Scenario(controller=controller, trajectory="triangle", max_acceleration=2.0, seed=seed,
                        stop_time=max(steps, 10) * SAMPLE_TIME, fmu_dir=str(fmus))
    if pattern.start == "mismatch":
        first = reference_trajectory(scenario).start_point
        scenario = scenario.replace(params={"plant.initial_x": float(first[0]) + MISMATCH})
    with tempfile.TemporaryDirectory(prefix="stress_ssp_") as tmp:
        ssp = export_ssp(scenario, Path(tmp) / "system.ssp", host=pattern.host)
        try:
            run = run_host(pattern.host, ssp, proxy=pattern.proxy, timeout=120)
        except HostError as err:
            return {"controller": controller, "host_error": err.message, "host_log": err.log[-4000:]}
    return {"controller": controller, "rows": int(len(run.data))}


def _child(args) -> int:
    pattern = PATTERNS[args.child]
    runner = run_fmpy if pattern.host == "fmpy" else run_host_pattern
    report = runner(pattern, Path(args.fmus), args.steps, args.seed)
    print("STRESS-REPORT " + json.dumps(report), flush=True)
    return 0


# -- the parent: many children, counted per pattern ----------------------------------------------
@dataclass
class Outcome:
    """What one child process did."""

    pattern: str
    index: int
    returncode: int
    kind: str  # ok | abort | crash | unavailable
    detail: str = ""
    glibc: list[str] = field(default_factory=list)
    valgrind_errors: list[str] = field(default_factory=list)
    seconds: float = 0.0


def malloc_debug_library() -> str | None:
    """glibc's libc_malloc_debug.so.0 (MALLOC_CHECK_ needs it preloaded since glibc 2.34), or None."""
    for folder in ("/lib/x86_64-linux-gnu", "/usr/lib/x86_64-linux-gnu", "/lib64", "/usr/lib64",
                   "/lib/aarch64-linux-gnu", "/usr/lib"):
        path = Path(folder) / "libc_malloc_debug.so.0"
        if path.is_file():
            return str(path)
    return None


def child_environment(index: int, tmp: Path, valgrind: bool) -> dict[str, str]:
    env = dict(os.environ)
    env["TMPDIR"] = str(tmp)  # FMPy extracts into it; removed with it (an exiting child leaves them)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    if valgrind:
        env["PYTHONMALLOC"] = "malloc"  # every Python object through malloc, so memcheck sees it
        return env
    env["MALLOC_CHECK_"] = "3"
    env["MALLOC_PERTURB_"] = str(1 + (index * 37) % 255)
    library = malloc_debug_library()
    if library:
        env["LD_PRELOAD"] = ":".join(p for p in (library, env.get("LD_PRELOAD", "")) if p)
    return env


def _signal_name(number: int) -> str:
    try:
        return signal.Signals(number).name
    except ValueError:
        return f"signal {number}"


def valgrind_errors(log: str) -> list[str]:
    """The invalid accesses of a memcheck log, each as its first lines; the dynamic loader's
    ``strncmp`` over an RPATH (``is_dst`` in dl-load.c, a known false positive) left out."""
    blocks, current = [], None
    for line in log.splitlines():
        if VALGRIND_ERROR.match(line):
            current = [line]
            blocks.append(current)
        elif current is not None:
            if re.match(r"^==\d+== $", line) or not line.startswith("=="):
                current = None
            else:
                current.append(line)
    kept = [b for b in blocks if not any("is_dst (dl-load.c" in line for line in b[:4])]
    return ["\n".join(line.split("== ", 1)[-1] for line in b[:8]) for b in kept]


def classify(pattern: str, index: int, code: int, stdout: str, stderr: str) -> Outcome:
    report = None
    for line in stdout.splitlines():
        if line.startswith("STRESS-REPORT "):
            report = json.loads(line[len("STRESS-REPORT "):])
    glibc = [line.strip() for line in stderr.splitlines() if GLIBC_MESSAGE.search(line)]
    outcome = Outcome(pattern, index, code, "ok", glibc=glibc)
    if code < 0:
        outcome.kind = "abort" if -code == signal.SIGABRT else "crash"
        outcome.detail = _signal_name(-code)
    elif code != 0:
        outcome.kind = "abort" if code == 134 else "crash"
        outcome.detail = f"exit code {code}: {stderr.strip()[-300:]}"
    elif report is None:
        outcome.kind, outcome.detail = "crash", "no final report"
    elif "unavailable" in report:
        outcome.kind, outcome.detail = "unavailable", report["unavailable"]
    elif "host_error" in report:
        message = report["host_error"]
        outcome.glibc += [line.strip() for line in report.get("host_log", "").splitlines()
                          if GLIBC_MESSAGE.search(line)]
        outcome.kind = "abort" if "SIGABRT" in message else "crash"
        outcome.detail = f"host: {message}"
    return outcome


def run_child(pattern: str, index: int, fmus: Path, steps: int, valgrind: bool, timeout: float) -> Outcome:
    with tempfile.TemporaryDirectory(prefix="stress_pythonfmu_") as tmp:
        tmp = Path(tmp)
        command = [sys.executable, str(Path(__file__).resolve()), "--child", pattern, "--fmus", str(fmus),
                   "--steps", str(steps), "--seed", str(index)]
        log = tmp / "valgrind.log"
        if valgrind:
            command = ["valgrind", "--tool=memcheck", f"--log-file={log}", "--num-callers=30", *command]
        t0 = time.perf_counter()
        try:
            done = subprocess.run(command, env=child_environment(index, tmp, valgrind), capture_output=True,
                                  text=True, errors="replace", timeout=timeout)
        except subprocess.TimeoutExpired:
            return Outcome(pattern, index, 0, "crash", f"no exit after {timeout:g} s",
                           seconds=time.perf_counter() - t0)
        outcome = classify(pattern, index, done.returncode, done.stdout, done.stderr)
        outcome.seconds = time.perf_counter() - t0
        if valgrind and log.is_file():
            outcome.valgrind_errors = valgrind_errors(log.read_text(errors="replace"))
        return outcome


def summarize(outcomes: list[Outcome], patterns: list[str]) -> dict:
    table = {}
    for name in patterns:
        mine = [o for o in outcomes if o.pattern == name]
        table[name] = {
            "processes": len(mine),
            "aborts": sum(o.kind == "abort" for o in mine),
            "crashes": sum(o.kind == "crash" for o in mine),
            "glibc_messages": sum(len(o.glibc) for o in mine),
            "valgrind_errors": sum(len(o.valgrind_errors) for o in mine),
            "unavailable": sum(o.kind == "unavailable" for o in mine),
        }
    return table


def print_table(table: dict, out=sys.stdout) -> None:
    columns = ("processes", "aborts", "crashes", "glibc_messages", "valgrind_errors", "unavailable")
    width = max(len(n) for n in table) + 2
    print("pattern".ljust(width) + "  ".join(c.replace("_", " ") for c in columns), file=out)
    for name, row in table.items():
        print(name.ljust(width) + "  ".join(str(row[c]).rjust(len(c)) for c in columns), file=out)
    total = {c: sum(r[c] for r in table.values()) for c in columns}
    print("total".ljust(width) + "  ".join(str(total[c]).rjust(len(c)) for c in columns), file=out)


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not an integer") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"{value} must be >= 1")
    return value


def parse_args(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--processes", type=_positive_int, default=520,
                        help="processes in all, spread evenly over the patterns (default 520)")
    parser.add_argument("--steps", type=_positive_int, default=2400,
                        help="communication steps of 2.5 ms per FMU set (default 2400 = 6 s)")
    parser.add_argument("--jobs", type=_positive_int, default=2, help="processes at a time (default 2)")
    parser.add_argument("--fmus", default=str(ROOT / "fmus"), help="folder of the built FMUs (default fmus/)")
    parser.add_argument("--patterns", nargs="+", choices=sorted(PATTERNS), metavar="PATTERN",
                        help=f"patterns to run (default all: {', '.join(PATTERNS)})")
    parser.add_argument("--valgrind", action="store_true",
                        help="run the FMPy patterns under valgrind memcheck (slow: about 15 s a process)")
    parser.add_argument("--timeout", type=float, default=300.0, help="time limit of one process [s]")
    parser.add_argument("--json", help="write the per-pattern counts and the bad processes to this file")
    parser.add_argument("--child", choices=sorted(PATTERNS), help=argparse.SUPPRESS)
    parser.add_argument("--seed", type=int, default=0, help=argparse.SUPPRESS)
    return parser.parse_args(argv)


def main(argv=None) -> int:
    args = parse_args(argv)
    if args.child:
        return _child(args)
    fmus = Path(args.fmus)
    missing = [name for name in FIVE if not (fmus / f"{name}.fmu").is_file()]
    if missing:
        print(f"stress_pythonfmu: --fmus {fmus}: {', '.join(missing)} missing; run `make fmus` first",
              file=sys.stderr)
        return 2
    patterns = args.patterns or list(PATTERNS)
    if args.valgrind:
        if shutil.which("valgrind") is None:
            print("stress_pythonfmu: --valgrind: valgrind is not installed", file=sys.stderr)
            return 2
        patterns = [p for p in patterns if PATTERNS[p].host == "fmpy"]
    jobs = [(patterns[i % len(patterns)], i) for i in range(args.processes)]
    t0 = time.perf_counter()
    with ThreadPoolExecutor(args.jobs) as pool:
        outcomes = list(pool.map(lambda job: run_child(job[0], job[1], fmus.resolve(), args.steps,
                                                       args.valgrind, args.timeout), jobs))
    table = summarize(outcomes, patterns)
    checks = "under valgrind memcheck" if args.valgrind else "MALLOC_CHECK_=3 and MALLOC_PERTURB_"
    print(f"{len(outcomes)} processes, {args.steps} steps per set, {checks}, FMUs {fmus}, "
          f"{time.perf_counter() - t0:.0f} s")
    print_table(table)
    bad = [o for o in outcomes if o.kind in ("abort", "crash") or o.glibc or o.valgrind_errors]
    for o in bad:
        print(f"\n{o.pattern} #{o.index}: {o.kind} {o.detail}")
        for line in o.glibc + o.valgrind_errors:
            print("  " + line.replace("\n", "\n  "))
    if args.json:
        Path(args.json).write_text(json.dumps({"steps": args.steps, "valgrind": args.valgrind,
                                               "patterns": table, "bad": [asdict(o) for o in bad]},
                                              indent=2) + "\n")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
