"""The Monte Carlo campaign against its arithmetic floor, in one run (a script that prints figures, not a test).

- The floor: the campaign's plants (its tasks: N samples x the controllers, three runs each), their
  native closed loops back to back through the master's C loop, in one process per core (both at
  the same time), with no Dask, no metrics and no store: the runs per second of the C loop calls
  alone (each process' runs over its seconds inside ``CLoop.run``), summed over the processes.
  It is measured before and after the campaign (the machine is shared; the mean is the floor).
- The campaign: ``orthoglide campaign montecarlo --samples N --workers W`` (native FMUs, a
  LocalCluster, into a fresh folder) in a child process: the runs per second it prints (its compute
  phase) and its per-run breakdown (loop, metrics, set-up and instantiation, Dask/transport, store).

Prints the floor, the campaign, their ratio and the 1-minute load average before and after each
part, and writes them to bench/results.json (key ``montecarlo_floor``, one entry per run kept in a
list). Usage: ``.venv/bin/python bench/montecarlo_floor.py [--samples 1000] [--workers 2]``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "results.json"
_CLI = "import sys\nfrom orthoglide.cli import main\nsys.exit(main(sys.argv[1:]))\n"
_DONE = re.compile(r"(\d+) runs on (\d+) worker\(s\) in ([0-9.]+) s \(([0-9.]+) runs/s\)")
_PER_RUN = re.compile(r"per run: loop ([0-9.]+) ms, metrics ([0-9.]+) ms, set-up and instantiation ([0-9.]+) ms, "
                      r"Dask/transport ([0-9.]+) ms \(worker cores\), store ([0-9.]+) ms \(client\); CPU time: the loop "
                      r"([0-9.]+) ms, the whole task ([0-9.]+) ms, the client process ([0-9.]+) ms")


def _loops(args: tuple) -> tuple[int, float, float]:
    """One process' share of the floor: (runs, seconds in the C loop, wall seconds, CPU seconds in the C loop)."""
    samples, controllers, fmu_dir, part, parts = args
    from orchestration import ComponentPool
    from orthoglide.campaigns.montecarlo import MonteCarloConfig
    from orthoglide.campaigns.montecarlo.execution import _task
    from orthoglide.campaigns.montecarlo.fast_tasks import _Prepared

    config = MonteCarloConfig(samples=samples, controllers=tuple(controllers), fmu_dir=fmu_dir)
    pool = ComponentPool()
    prepared, runs = {}, 0
    started = time.perf_counter()
    for i in range(part, samples, parts):
        sample = config.sample(i)
        for controller in config.controllers:
            task = _task(config, sample, controller)
            system = prepared.get(controller)
            if system is None:
                system = prepared[controller] = _Prepared(task, fmu_dir, pool)
            for setup in system.setups(task):
                system.system.run_setup(setup)
            runs += 3
    wall = time.perf_counter() - started
    return runs, sum(p.system.loop_seconds for p in prepared.values()), wall, sum(
        p.system.loop_cpu_seconds for p in prepared.values())


def floor(samples: int, processes: int, controllers: list[str], fmu_dir: str) -> dict:
    """The C loop's runs per second over ``processes`` processes running at the same time."""
    load_before = os.getloadavg()[0]
    with multiprocessing.get_context("spawn").Pool(processes) as workers:
        parts = workers.map(_loops, [(samples, controllers, fmu_dir, p, processes) for p in range(processes)])
    runs = sum(part[0] for part in parts)
    return {"runs": runs, "runs_per_second": sum(r / s for r, s, _, _ in parts),
            "loop_ms_per_run": 1e3 * sum(part[1] for part in parts) / runs,
            "loop_cpu_ms_per_run": 1e3 * sum(part[3] for part in parts) / runs,
            "wall_ms_per_run_per_process": 1e3 * sum(part[2] for part in parts) / runs,
            "load_average_1min_before": load_before, "load_average_1min_after": os.getloadavg()[0]}


def campaign(samples: int, workers: int, controllers: list[str]) -> dict:
    """``orthoglide campaign montecarlo`` in a child process: its runs per second and its breakdown."""
    with tempfile.TemporaryDirectory(prefix="orthoglide-mc-floor-") as tmp:
        command = [sys.executable, "-c", _CLI, "campaign", "montecarlo", "--samples", str(samples),
                   "--workers", str(workers), "--controllers", *controllers, "--fmus", str(ROOT / "fmus"),
                   "--out", str(Path(tmp) / "mc")]
        load_before, started = os.getloadavg()[0], time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, cwd=tmp)
        wall = time.perf_counter() - started
    found, per_run = _DONE.search(done.stdout), _PER_RUN.search(done.stdout)
    if done.returncode != 0 or not found or not per_run:
        raise SystemExit(f"the campaign failed (exit {done.returncode}):\n{(done.stdout + done.stderr)[-1500:]}")
    names = ("loop", "metrics", "setup_and_instantiation", "dask_and_transport", "store", "loop_cpu", "task_cpu", "client_cpu")
    return {"runs": int(found.group(1)), "compute_s": float(found.group(3)), "runs_per_second": float(found.group(4)),
            "start_to_end_s": round(wall, 2), "per_run_ms": dict(zip(names, map(float, per_run.groups()))),
            "load_average_1min_before": load_before, "load_average_1min_after": os.getloadavg()[0]}


def main() -> None:  # the __main__ guard matters: the spawned processes re-import this script
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=1000)
    parser.add_argument("--workers", type=int, default=2, help="campaign workers and floor processes (one per core)")
    parser.add_argument("--controllers", nargs="+", default=["ctc", "gpc", "rgpc"])
    args = parser.parse_args()
    fmu_dir = str(ROOT / "fmus" / "native")
    uptime = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"uptime: {uptime}", flush=True)
    before = floor(args.samples, args.workers, args.controllers, fmu_dir)
    print(f"floor (before): {before['runs_per_second']:.0f} runs/s ({before['loop_ms_per_run']:.3f} ms of C loop per run, {before['loop_cpu_ms_per_run']:.3f} ms of its CPU time, "
          f"load {before['load_average_1min_before']:.2f} -> {before['load_average_1min_after']:.2f})", flush=True)
    mc = campaign(args.samples, args.workers, args.controllers)
    ms = mc["per_run_ms"]
    print(f"campaign: {mc['runs_per_second']:.0f} runs/s ({mc['runs']} runs in {mc['compute_s']} s of compute, "
          f"{mc['start_to_end_s']} s from start to end; load {mc['load_average_1min_before']:.2f} -> "
          f"{mc['load_average_1min_after']:.2f})", flush=True)
    print("campaign per run [ms of one core]: " + ", ".join(f"{k} {v:.3f}" for k, v in ms.items()), flush=True)
    after = floor(args.samples, args.workers, args.controllers, fmu_dir)
    print(f"floor (after): {after['runs_per_second']:.0f} runs/s ({after['loop_ms_per_run']:.3f} ms of C loop per run, {after['loop_cpu_ms_per_run']:.3f} ms of its CPU time, "
          f"load {after['load_average_1min_before']:.2f} -> {after['load_average_1min_after']:.2f})", flush=True)
    floor_rate = (before["runs_per_second"] + after["runs_per_second"]) / 2
    ratio = mc["runs_per_second"] / floor_rate
    uptime_after = subprocess.run(["uptime"], capture_output=True, text=True).stdout.strip()
    print(f"campaign / floor = {mc['runs_per_second']:.0f} / {floor_rate:.0f} = {ratio:.2f}", flush=True)
    print(f"uptime: {uptime_after}")
    entry = {"measured_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()), "samples": args.samples,
             "controllers": args.controllers, "workers": args.workers, "uptime_before": uptime,
             "uptime_after": uptime_after, "floor_before": before, "campaign": mc, "floor_after": after,
             "floor_runs_per_second": floor_rate, "ratio": ratio}
    results = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    results.setdefault("montecarlo_floor", []).append(entry)
    RESULTS.write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
