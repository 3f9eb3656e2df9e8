"""Benchmark of orthoglide-fmi on this machine (a script that prints figures, not a test).

Measures, with the FMUs in fmus/ (run `make fmus` first):

- the real-time factor (simulated time / wall time) of one closed-loop run per controller through
  our master (triangle, 1 m/s², paper uncertainty and noise), FMU loading included and excluded;
- the same closed loop on the Python objects without FMI, and the ratio (cost of the FMI layer);
- the wall time of the paper campaign at --jobs 1 and --jobs 2 (``--campaign``);
- the RGPC design time;
- the Monte Carlo throughput on a 2-worker LocalCluster and our master against ecos on the same SSP,
  when those parts of the project are present;
- native against pythonfmu (``native`` in results.json, every ratio from one run of both sides):
  the closed loop through our master (whole run, FMU loading included), the master's loop over the
  native FMUs against its loop over trivial pass-through C FMUs with the same I/O (its floor,
  native/passthrough; for its Python loop and for its C loop), ecos and libcosim on the native SSP (clean environment) against the pythonfmu
  SSP, and the Monte Carlo throughput of both flavours on the same 2-worker cluster.

Writes bench/results.json. Usage: ``.venv/bin/python bench/run.py [--campaign] [--repeat N]``.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path

from orthoglide_control.sampling import SAMPLE_TIME  # Te [s]: every loop's communication step

LOOP_STOP_TIME = 20.0  # [s] simulated by the loop-only comparison of native and pass-through FMUs
MONTECARLO_SAMPLES = 60  # samples (x 3 controllers x 3 runs) of the Monte Carlo throughput, both flavours
HERE = Path(__file__).resolve().parent
ROOT = HERE.parent


def _best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return min(times)


def closed_loop(repeat: int, fmu_dir: Path | None = None, controllers=("ctc", "gpc", "rgpc"),
                with_direct: bool = True, reuse_extraction: bool = False, stop_time: float | None = None,
                loop: str = "auto") -> dict:
    """Real-time factors of one closed loop per controller through our master with the FMUs of
    ``fmu_dir`` (default fmus/); ``with_direct``: also the plain-Python loop without FMI;
    ``reuse_extraction``: the FMUs unzipped once (the fixed cost is then instantiation only, and the
    loop-only figures do not carry the disk's noise); ``stop_time``: a longer run [s] (the triangle,
    then rest), so that the loop outweighs the fixed cost; ``loop``: the master's loop (auto, c, python)."""
    from orchestration import Master
    from orthoglide.simulation.direct import direct_loop
    from orthoglide.simulation.scenarios import Scenario, build_system
    from orthoglide_control.designs import design

    out = {}
    for controller in controllers:
        sc = Scenario(controller=controller, trajectory="triangle", max_acceleration=1.0,
                      fmu_dir=str(fmu_dir or ROOT / "fmus"), stop_time=stop_time)
        spec, stop = build_system(sc)
        master = Master(spec, SAMPLE_TIME, reuse_extraction=reuse_extraction, loop=loop)
        wall = _best(lambda: master.run(stop), repeat)
        # loop-only time: the master's run minus a run of zero length is not possible (stop > 0), so
        # measure a 1-sample run for the fixed cost (load, instantiate, initialise, free)
        fixed = _best(lambda: master.run(SAMPLE_TIME), repeat)
        out[controller] = {"simulated_s": stop, "master_wall_s": wall, "master_fixed_cost_s": fixed,
                           "rtf_master": stop / wall, "rtf_master_loop_only": stop / max(wall - fixed, 1e-9),
                           "us_per_step_master": (wall - fixed) / round(stop / SAMPLE_TIME) * 1e6}
        if not with_direct:
            continue
        rst = design(controller)  # the offline design is not part of the loop
        direct_loop(sc, 0.01, rst=rst)
        direct = _best(lambda: direct_loop(sc, stop, rst=rst), repeat)
        out[controller].update({"direct_wall_s": direct, "rtf_direct": stop / direct,
                                "fmi_layer_ratio": (wall - fixed) / direct,
                                "us_per_step_direct": direct / round(stop / SAMPLE_TIME) * 1e6})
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
    """Monte Carlo throughput (its default, native flavour, in a child process: see
    :func:`montecarlo`) and the hosts against our master on the pythonfmu SSP."""
    return {"montecarlo_2_workers": montecarlo("native", MONTECARLO_SAMPLES), "hosts": hosts_against_master()}


def passthrough_fmus(folder: Path) -> Path:
    """Trivial pass-through C FMUs with the I/O of the trajectory, the CTC controller and the plant
    (native/passthrough, built with the same FMI layer from the pythonfmu twins) in ``folder``."""
    from native_fmus.build import build_native_fmu, native_source_hash
    from native_fmus.models import NativeModel

    digest = native_source_hash()
    for name in ("TrajectoryGenerator", "CtcController", "OrthoglidePlant"):
        build_native_fmu(NativeModel(name, "passthrough"), ROOT / "fmus" / f"{name}.fmu", folder, digest, win64=False)
    return folder


def native_against_python(repeat: int) -> dict:
    """Every native-vs-pythonfmu figure; each ratio from both sides measured here, in this run."""
    import tempfile

    from orthoglide.simulation.flavours import flavour_dir

    native_dir = Path(flavour_dir(ROOT / "fmus", "native"))
    python = closed_loop(repeat, with_direct=False)
    native = closed_loop(repeat, native_dir, with_direct=False)
    out = {"load_average_1min_before": __import__("os").getloadavg()[0], "closed_loop": {}}
    for c in python:
        out["closed_loop"][c] = {
            "python_wall_s": python[c]["master_wall_s"], "native_wall_s": native[c]["master_wall_s"],
            "speedup_whole_run": python[c]["master_wall_s"] / native[c]["master_wall_s"],
            "python_rtf": python[c]["rtf_master"], "native_rtf": native[c]["rtf_master"],
            # loop only = run minus a 1-sample run: meaningful for pythonfmu (the loop dominates); for the
            # native FMUs the loop is below the noise of the fixed cost here, see master_floor instead
            "python_us_per_step": python[c]["us_per_step_master"]}
    # the master's own floor: the same loop over pass-through FMUs, both unzipped once, 20 s simulated
    # (8000 steps: the loop, not the instantiation, is measured); for the Python loop (the figure
    # compared with the pass-through floor) and for the C loop (loop="auto" runs it), where the FMUs' own arithmetic dominates
    with tempfile.TemporaryDirectory() as tmp:
        passthrough = passthrough_fmus(Path(tmp))
        for key, kind in (("master_floor", "python"), ("master_floor_c_loop", "c")):
            loop = closed_loop(repeat, native_dir, with_direct=False, reuse_extraction=True,
                               stop_time=LOOP_STOP_TIME, loop=kind)
            floor = closed_loop(repeat, passthrough, controllers=("ctc",), with_direct=False, reuse_extraction=True,
                                stop_time=LOOP_STOP_TIME, loop=kind)["ctc"]
            out[key] = {"loop": kind, "passthrough_us_per_step": floor["us_per_step_master"],
                        "native_us_per_step": {c: r["us_per_step_master"] for c, r in loop.items()},
                        "native_rtf_loop_only": {c: r["rtf_master_loop_only"] for c, r in loop.items()},
                        "native_over_passthrough": {c: r["us_per_step_master"] / floor["us_per_step_master"]
                                                    for c, r in loop.items()}}
    out["hosts"] = {flavour: hosts_against_master(flavour) for flavour in ("python", "native")}
    out["hosts"].update(host_ratios(out["hosts"]["python"], out["hosts"]["native"]))
    out["montecarlo"] = {flavour: montecarlo(flavour, MONTECARLO_SAMPLES) for flavour in ("python", "native")}
    if all("runs_per_second" in out["montecarlo"][f] for f in ("python", "native")):
        out["montecarlo"]["throughput_ratio"] = (out["montecarlo"]["native"]["runs_per_second"]
                                                 / out["montecarlo"]["python"]["runs_per_second"])
    return out


def montecarlo(flavour: str, samples: int) -> dict:
    """Monte Carlo throughput of one flavour on a fresh 2-worker LocalCluster (all controllers).

    Run as `orthoglide campaign montecarlo` in a child process: this process has loaded pythonfmu
    FMUs, whose bundled packages would shadow the installed ones in the workers' preflight check.
    """
    import re
    import subprocess
    import sys
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        command = [sys.executable, "-m", "orthoglide.cli", "campaign", "montecarlo", "--samples", str(samples),
                   "--workers", "2", "--flavour", flavour, "--fmus", str(ROOT / "fmus"), "--out", str(Path(tmp) / "mc")]
        done = subprocess.run(command, capture_output=True, text=True)
    found = re.search(r"(\d+) runs on (\d+) worker\(s\) in ([0-9.]+) s \(([0-9.]+) runs/s\)", done.stdout)
    if done.returncode != 0 or not found:
        return {"error": (done.stdout + done.stderr)[-400:]}
    return {"samples": samples, "runs": int(found.group(1)), "workers": int(found.group(2)),
            "wall_s": float(found.group(3)), "runs_per_second": float(found.group(4))}


HOST_SHORT_STOP_S = 0.025  # [s] 10 steps: the fewest ecos runs (it crashes below), the fixed cost
HOST_LONG_STOP_S = 20.0  # [s] 8000 steps: the per-step cost outweighs the fixed one


def host_start_up(host: str, flavour: str) -> float:
    """Best-of-3 wall time [s] of the bare start of ``host``'s process, nothing simulated: ecos
    ``--version``; the C host of libcosim printing its usage (libcosimc.so loaded); for the pythonfmu
    flavour of libcosim, the Python child importing libcosimpy and numpy."""
    import subprocess
    import sys

    from orthoglide.interop.hosts import ecos, libcosim
    from orthoglide.interop.hosts.common import clean_environment, host_environment

    if host == "ecos":
        command, env = [str(ecos.binaries()[0]), "--version"], (clean_environment() if flavour == "native"
                                                                 else host_environment())
    elif flavour == "native":
        command, env = [str(libcosim.c_host())], clean_environment()
    else:
        command, env = [sys.executable, "-c", "import libcosimpy.CosimExecution, numpy"], None
    return _best(lambda: subprocess.run(command, env=env, capture_output=True), 3)


def hosts_against_master(flavour: str = "python", repeat: int = 3) -> dict:
    """Wall time of the same SSP (GPC, triangle 1 m/s², Jacobi) in ecos and libcosim vs our Jacobi
    master, best of ``repeat``; every host run is a subprocess, its start-up included, our master runs
    in this process (FMU loading included).

    Per host: ``{host}_s`` the whole default run (1.76 s simulated, 704 steps); ``{host}_short_s`` and
    ``{host}_long_s`` the same SSP stopped at HOST_SHORT_STOP_S and HOST_LONG_STOP_S; from those the cost
    of one step ``{host}_us_per_step`` = (long - short) / (steps difference) and the fixed cost
    ``{host}_fixed_s`` = short - its steps x that (start-up, unpacking, loading, initialisation, result);
    ``{host}_start_up_s`` the bare process start (:func:`host_start_up`). ``flavour`` native: the native
    SSP, the hosts in a clean environment (libcosim through its C library).
    """
    import os
    import tempfile

    from orchestration import Master
    from orthoglide.interop.hosts import host_available, run_host
    from orthoglide.simulation.scenarios import Scenario, build_system
    from orthoglide.interop.ssp import export_ssp

    from orthoglide.simulation.flavours import flavour_dir

    sc = Scenario(controller="gpc", trajectory="triangle", max_acceleration=1.0, exchange="jacobi",
                  fmu_dir=flavour_dir(ROOT / "fmus", flavour))
    spec, stop = build_system(sc)
    master = Master(spec, SAMPLE_TIME, exchange="jacobi")
    h = SAMPLE_TIME
    out = {"simulated_s": stop, "load_average_1min_before": os.getloadavg()[0], "repeat": repeat,
           "our_master_s": _best(lambda: master.run(stop), repeat),
           "short_stop_s": HOST_SHORT_STOP_S, "long_stop_s": HOST_LONG_STOP_S}
    clean = flavour == "native"
    with tempfile.TemporaryDirectory() as tmp:
        ssp = export_ssp(sc, Path(tmp) / "gpc.ssp", host="ecos")
        for host in ("ecos", "libcosim"):
            ok, reason = host_available(host)
            if not ok:
                out[f"{host}_s"] = f"not measured: {reason}"
                continue

            def best(stop_time):
                return min(run_host(host, ssp, stop_time=stop_time, clean=clean).wall_time_s for _ in range(repeat))

            out[f"{host}_s"] = best(None)
            short, long = best(HOST_SHORT_STOP_S), best(HOST_LONG_STOP_S)
            per_step = (long - short) / round((HOST_LONG_STOP_S - HOST_SHORT_STOP_S) / h)
            out.update({f"{host}_short_s": short, f"{host}_long_s": long, f"{host}_us_per_step": per_step * 1e6,
                        f"{host}_fixed_s": short - round(HOST_SHORT_STOP_S / h) * per_step,
                        f"{host}_start_up_s": host_start_up(host, flavour)})
    return out


def host_ratios(python: dict, native: dict) -> dict:
    """pythonfmu over native for each host figure both sides have: ``{host}_speedup`` (whole default
    run), ``{host}_speedup_long`` (20 s), ``{host}_speedup_per_step``, ``{host}_fixed_ratio``."""
    out = {}
    for host in ("ecos", "libcosim"):
        for key, name in (("s", "speedup"), ("long_s", "speedup_long"), ("us_per_step", "speedup_per_step"),
                          ("fixed_s", "fixed_ratio")):
            a, b = python.get(f"{host}_{key}"), native.get(f"{host}_{key}")
            if isinstance(a, float) and isinstance(b, float) and b > 0:
                out[f"{host}_{name}"] = a / b
    return out


def main() -> None:  # the __main__ guard below matters: Dask's workers re-import this script
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--campaign", action="store_true", help="also time the paper campaign (~1 min)")
    parser.add_argument("--repeat", type=int, default=3, help="repetitions; the best is kept (3)")
    parser.add_argument("--native-only", action="store_true", help="only the native-vs-pythonfmu figures")
    args = parser.parse_args()
    results = {"machine": {"python": platform.python_version(), "processor": platform.processor(),
                           "cpus": __import__("os").cpu_count()}}
    if not args.native_only:
        results["closed_loop"] = closed_loop(args.repeat)
        results.update(rgpc_design(args.repeat))
        if args.campaign:
            results.update(campaign())
        results.update(optional_parts())
    results["native"] = native_against_python(args.repeat)
    for controller, r in results.get("closed_loop", {}).items():
        print(f"{controller:5s} master RTF {r['rtf_master']:6.1f} (loop only {r['rtf_master_loop_only']:6.1f}, "
              f"{r['us_per_step_master']:6.0f} us/step)  direct RTF {r['rtf_direct']:6.1f} "
              f"({r['us_per_step_direct']:5.0f} us/step)  FMI layer x{r['fmi_layer_ratio']:.2f}")
    for key, value in results.items():
        if key not in ("closed_loop", "machine", "native"):
            print(f"{key}: {value}")
    print("native:", json.dumps(results["native"], indent=1))
    (HERE / "results.json").write_text(json.dumps(results, indent=2) + "\n")
    print(f"wrote {HERE / 'results.json'}")


if __name__ == "__main__":
    main()
