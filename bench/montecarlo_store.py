"""The Monte Carlo result store and the end-of-campaign tables at a given size, without the
simulations (a script that prints figures, not a test).

Writes N samples x 3 controllers of results into the campaign's database as its client does
(:meth:`Store.append <orthoglide.campaigns.montecarlo.store.Store.append>`, one transaction of
``--batch`` tasks at a time), the drawn parameters real and the metrics from a seeded generator
(synthetic: only their sizes matter here), then the tables (:func:`write_tables`: export,
statistics, box plots, SUMMARY.md). Prints the time of each phase
[s], the files and their size on disk [MB], and this process' peak resident memory [MB]
(``ru_maxrss``, imports included). It measures what grows with N in the client, apart from the
compute: ``bench/montecarlo_scale.py`` runs whole campaigns.

Usage: ``.venv/bin/python bench/montecarlo_store.py [--samples 100000] [--batch 12]``.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import tempfile
import time
from pathlib import Path

import numpy as np

from orthoglide.campaigns.montecarlo import MonteCarloConfig
from orthoglide.campaigns.montecarlo.store import prepare_out
from orthoglide.campaigns.montecarlo.summary import write_tables


def _outcome(rng: np.random.Generator) -> dict:
    rmse, noise, peak, settle = rng.uniform(2e-5, 2e-4), rng.uniform(10, 250), rng.uniform(1e-5, 1e-4), rng.uniform(0.04, 0.4)
    return {"ok": True, "runs": 3, "row": {"rmse_m": rmse, "max_error_m": 3 * rmse, "force_noise_rms_N": noise,
                                           "force_peak_N": 300 + noise, "load_peak_error_m": peak,
                                           "load_settling_time_s": settle}}


def measure(samples: int, batch_size: int) -> dict:
    config = MonteCarloConfig(samples=samples)
    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory(prefix="orthoglide-mc-store-") as tmp:
        out = Path(tmp)
        store, batch, start = prepare_out(config, out, resume=False), [], time.perf_counter()
        try:
            for i in range(samples):
                sample = config.sample(i)
                for controller in config.controllers:
                    task = {"sample": i, "controller": controller, "parameters": dict(sample.parameters),
                            "noise_seed": sample.noise_seed}
                    batch.append((task, _outcome(rng)))
                    if len(batch) == batch_size:
                        store.append(batch)
                        batch = []
            store.append(batch)
            recorded = time.perf_counter()
            write_tables(config, out, store)
        finally:
            store.close()
        tables = time.perf_counter()
        files = [p for p in out.rglob("*") if p.is_file()]
        allocated = sum(p.stat().st_blocks * 512 for p in files)
    return {"samples": samples, "tasks": 3 * samples, "batch": batch_size, "record_s": round(recorded - start, 1),
            "tables_s": round(tables - recorded, 1), "files": len(files), "disk_MB": round(allocated / 1e6, 1),
            "peak_rss_MB": round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1),
            "load_average_1min": os.getloadavg()[0]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=100_000)
    parser.add_argument("--batch", type=int, default=12, help="tasks per transaction")
    args = parser.parse_args()
    print(json.dumps(measure(args.samples, args.batch)))


if __name__ == "__main__":
    main()
