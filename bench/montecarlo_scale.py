"""How the Monte Carlo campaign scales with the number of plants (a script that prints figures, not a test).

For each N of ``--samples`` (default 200, 1000, 10000): ``orthoglide campaign montecarlo --samples N
--workers 2`` (``--controllers``, default all 3; native FMUs, a 2-worker LocalCluster) in a child process, into a fresh
folder, and records: the wall time from start to SUMMARY.md and the compute time [s], the
simulations per second of the compute phase, the files left in ``--out`` and their size on disk
(allocated blocks [MB]), the client process' peak resident memory [MB] (its own ``ru_maxrss``, not
its workers'), and the 1-minute load average before and after (this machine's 2 cores are shared).

Writes bench/montecarlo_scale.json (adding to what it holds, one entry per N and controllers, the newest kept).
Usage: ``.venv/bin/python bench/montecarlo_scale.py [--samples 200 1000 10000 100000]``.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
RESULTS = HERE / "montecarlo_scale.json"

# the client: the command line, then its own peak memory (RUSAGE_SELF: not its worker processes)
CLIENT = ("import resource, sys\n"
          "from orthoglide.cli import main\n"
          "code = main(sys.argv[1:])\n"
          "print('peak_rss_kb', resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)\n"
          "sys.exit(code)\n")
_DONE = re.compile(r"(\d+) runs on (\d+) worker\(s\) in ([0-9.]+) s \(([0-9.]+) runs/s\)")


def _disk(folder: Path) -> tuple[int, int]:
    """(number of files, allocated bytes) under ``folder``."""
    files = blocks = 0
    for path in folder.rglob("*"):
        if path.is_file():
            files += 1
            blocks += path.stat().st_blocks * 512
    return files, blocks


def measure(samples: int, workers: int = 2, controllers: tuple[str, ...] = ("ctc", "gpc", "rgpc")) -> dict:
    """One campaign of ``samples`` plants and ``controllers`` on a fresh LocalCluster of ``workers``."""
    with tempfile.TemporaryDirectory(prefix="orthoglide-mc-scale-") as tmp:
        out = Path(tmp) / "mc"
        command = [sys.executable, "-c", CLIENT, "campaign", "montecarlo", "--samples", str(samples),
                   "--workers", str(workers), "--controllers", *controllers, "--fmus", str(ROOT / "fmus"), "--out", str(out)]
        load_before, start = os.getloadavg(), time.perf_counter()
        done = subprocess.run(command, capture_output=True, text=True, cwd=tmp)
        wall, load_after = time.perf_counter() - start, os.getloadavg()
        files, allocated = _disk(out)
    found, peak = _DONE.search(done.stdout), re.search(r"peak_rss_kb (\d+)", done.stderr)
    if done.returncode != 0 or not found or not peak:
        return {"samples": samples, "error": (done.stdout + done.stderr)[-600:]}
    runs, compute = int(found.group(1)), float(found.group(3))
    return {"samples": samples, "controllers": list(controllers), "tasks": len(controllers) * samples, "runs": runs, "workers": int(found.group(2)),
            "wall_s": round(wall, 1), "compute_s": compute, "runs_per_second": float(found.group(4)),
            "files": files, "disk_MB": round(allocated / 1e6, 2), "client_peak_rss_MB": round(int(peak.group(1)) / 1024, 1),
            "load_average_1min_before": load_before[0], "load_average_1min_after": load_after[0],
            "measured_at": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())}


def main() -> None:  # the __main__ guard matters: Dask's workers re-import this script
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, nargs="+", default=[200, 1000, 10000])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--controllers", nargs="+", default=["ctc", "gpc", "rgpc"])
    args = parser.parse_args()
    results = json.loads(RESULTS.read_text()) if RESULTS.exists() else {}
    for n in args.samples:
        entry = measure(n, args.workers, tuple(args.controllers))
        results[f"{n} {'+'.join(args.controllers)}"] = entry
        print(json.dumps(entry), flush=True)
        RESULTS.write_text(json.dumps(dict(sorted(results.items(), key=lambda kv: int(kv[0].split()[0]))), indent=2) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
