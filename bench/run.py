"""Benchmark of orthoglide-fmi on this machine (a script that prints figures, not a test).

Measures, with the FMUs in fmus/ (run `make fmus` first):

- the real-time factor (simulated time / wall time) of one closed-loop run per controller through
  our master (triangle, 1 m/s², paper uncertainty and noise), FMU loading included and excluded;
- the same closed loop on the Python objects without FMI, and the ratio (cost of the FMI layer);
- the wall time of the paper campaign at --jobs 1 and --jobs 2 (``--campaign``);
- the RGPC design time;
- the Monte Carlo throughput on a 2-worker LocalCluster and our master against ecos on the same SSP,
  when those parts of the project are present.

Writes bench/results.json. Usage: ``.venv/bin/python bench/run.py [--campaign] [--repeat N]``.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def closed_loop(repeat: int) -> dict:
    from orchestration import Master
    from orthoglide.simulation.direct import direct_loop
    from orthoglide.simulation.scenarios import Scenario, build_system
    from orthoglide_control.designs import design

    out = {}
    for controller in ("ctc", "gpc", "rgpc"):
        sc = Scenario(controller=controller, trajectory="triangle", max_acceleration=1.0,
                      fmu_dir=str(ROOT / "fmus"))
        spec, stop = build_system(sc)
        master = Master(spec, 2.5e-3)
        rst = design(controller)  # the offline design is not part of the loop
        direct_loop(sc, 0.01, rst=rst)
        wall = _best(lambda: master.run(stop), repeat)
        # loop-only time: the master's run minus a run of zero length is not possible (stop > 0), so
        # measure a 1-sample run for the fixed cost (load, instantiate, initialise, free)
        fixed = _best(lambda: master.run(2.5e-3), repeat)
        direct = _best(lambda: direct_loop(sc, stop, rst=rst), repeat)
        out[controller] = {
            "simulated_s": stop,
            "master_wall_s": wall,
            "master_fixed_cost_s": fixed,
            "rtf_master": stop / wall,
            "rtf_master_loop_only": stop / max(wall - fixed, 1e-9),
            "direct_wall_s": direct,
            "rtf_direct": stop / direct,
            "fmi_layer_ratio": (wall - fixed) / direct,
            "us_per_step_master": (wall - fixed) / round(stop / 2.5e-3) * 1e6,
            "us_per_step_direct": direct / round(stop / 2.5e-3) * 1e6,
        }
    return out


def rgpc_design(repeat: int) -> dict:
    from orthoglide_control.designs import design

    design("rgpc")
    return {"rgpc_design_s": _best(lambda: design("rgpc"), repeat),
            "rgpc_delay1_design_s": _best(lambda: design("rgpc", loop_delay_steps=1), repeat)}


def campaign() -> dict:
    import tempfile

    from orthoglide.campaigns.paper import run_paper_campaign

    out = {}
    for jobs in (1, 2):
        with tempfile.TemporaryDirectory() as tmp:
            t = time.perf_counter()
            run_paper_campaign(Path(tmp) / "paper", jobs=jobs, fmu_dir=str(ROOT / "fmus"))
            out[f"paper_campaign_jobs{jobs}_s"] = time.perf_counter() - t
    return out


def optional_parts() -> dict:
    """Monte Carlo throughput and ecos timing, measured by their modules' own bench hooks."""
    import tempfile

    from orthoglide.campaigns.montecarlo import MonteCarloConfig, run_montecarlo

    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        outcome = run_montecarlo(MonteCarloConfig(samples=10, fmu_dir=str(ROOT / "fmus")), Path(tmp) / "mc",
                                 workers=2, progress=False)
    out["montecarlo_2_workers"] = {"runs": outcome.runs, "wall_s": outcome.wall_time_s,
                                   "runs_per_second": outcome.runs_per_second}
    out["hosts"] = hosts_against_master()
    return out


def hosts_against_master() -> dict:
    """Wall time of the same SSP (GPC, triangle 1 m/s²) in ecos and libcosim vs our Jacobi master.

    Each host runs as a subprocess (its start-up included), our master in this process (FMU loading
    included); all on one process, so this compares whole runs, not loops.
    """
    import tempfile

    from orchestration import Master
    from orthoglide.interop.hosts import host_available, run_host
    from orthoglide.simulation.scenarios import Scenario, build_system
    from orthoglide.interop.ssp import export_ssp

    sc = Scenario(controller="gpc", trajectory="triangle", max_acceleration=1.0, exchange="jacobi",
                  fmu_dir=str(ROOT / "fmus"))
    spec, stop = build_system(sc)
    master = Master(spec, 2.5e-3, exchange="jacobi")
    out = {"simulated_s": stop, "our_master_s": _best(lambda: master.run(stop), 3)}
    with tempfile.TemporaryDirectory() as tmp:
        ssp = export_ssp(sc, Path(tmp) / "gpc.ssp", host="ecos")
        for host in ("ecos", "libcosim"):
            ok, reason = host_available(host)
            out[f"{host}_s"] = (min(run_host(host, ssp).wall_time_s for _ in range(3)) if ok
                                else f"not measured: {reason}")
    return out


def main() -> None:  # the __main__ guard below matters: Dask's workers re-import this script
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaign", action="store_true", help="also time the paper campaign (~1 min)")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions; the best is kept (3)")
    args = parser.parse_args()
    results = {"machine": {"python": platform.python_version(), "processor": platform.processor(),
                           "cpus": __import__("os").cpu_count()}}
    results["closed_loop"] = closed_loop(args.repeat)
    results.update(rgpc_design(args.repeat))
    if args.campaign:
        results.update(campaign())
    results.update(optional_parts())
    for controller, r in results["closed_loop"].items():
        print(f"{controller:5s} master RTF {r['rtf_master']:6.1f} (loop only {r['rtf_master_loop_only']:6.1f}, "
              f"{r['us_per_step_master']:6.0f} us/step)  direct RTF {r['rtf_direct']:6.1f} "
              f"({r['us_per_step_direct']:5.0f} us/step)  FMI layer x{r['fmi_layer_ratio']:.2f}")
    for key, value in results.items():
        if key not in ("closed_loop", "machine"):
            print(f"{key}: {value}")
    (HERE / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {HERE / 'results.json'}")


if __name__ == "__main__":
    main()
