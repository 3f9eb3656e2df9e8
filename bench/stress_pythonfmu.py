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

from stress_patterns import FIVE, PATTERNS, run_pattern  # bench/ is on sys.path: run as a script

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

GLIBC_MESSAGE = re.compile(
    r"corrupted (double-linked list|size vs\. prev_size|top size)|double free|free\(\): |malloc\(\): |"
    r"malloc_consolidate\(\)|munmap_chunk\(\)|realloc\(\): |\*\*\* glibc detected|MALLOC_CHECK_")
VALGRIND_ERROR = re.compile(r"^==\d+== (Invalid (read|write|free)|Mismatched free|Source and destination overlap)")


def _child(args) -> int:
    report = run_pattern(args.child, Path(args.fmus), args.steps, args.seed)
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
