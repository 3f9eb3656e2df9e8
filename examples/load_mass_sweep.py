"""A sweep over the load mass: how the disturbance rejection of each controller scales.

The platform holds still; at t = 0.1 s a load of m kg is put on it. For each mass and controller,
``metrics()`` gives the peak joint error after the step and the settling time (to within 5 % of the
peak, at least 2 µm). The runs have no sensor noise, as the paper's load-step runs, so each is one
simulation.

    .venv/bin/python examples/load_mass_sweep.py --masses 0.5 1 2 4 --out results/examples
"""

import argparse
from pathlib import Path

import pandas as pd
from matplotlib.figure import Figure

import orthoglide

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
parser.add_argument("--out", default="results/examples", help="folder of the figure")
parser.add_argument("--masses", type=float, nargs="+", default=[0.5, 1.0, 2.0, 4.0], help="load masses [kg]")
parser.add_argument("--controllers", nargs="+", default=["ctc", "gpc", "rgpc"], help="controllers to sweep")
parser.add_argument("--stop-time", type=float, default=0.5, help="end of each run [s] (default: 0.5)")
args = parser.parse_args()

rows = []
for controller in args.controllers:
    for mass in args.masses:
        run = orthoglide.run(controller=controller, trajectory="hold", noise_variance=0.0, load_mass=mass,
                             load_time=0.1, stop_time=args.stop_time, fmu_dir=args.fmus)
        total = run.metrics().loc["total"]
        rows.append({"controller": controller, "load_mass_kg": mass, "peak_error_mm": total["load_peak_error_m"] * 1e3,
                     "settling_time_s": total["settling_time_s"]})
table = pd.DataFrame(rows)
print(table.to_string(index=False))

# how the peak error scales with the load (nearly in proportion: friction and the loaded dynamics bend it)
for controller, group in table.groupby("controller"):
    ratio = group["peak_error_mm"].iloc[-1] / group["peak_error_mm"].iloc[0]
    print(f"{controller}: peak error x{ratio:.2f} for mass x{group['load_mass_kg'].iloc[-1] / group['load_mass_kg'].iloc[0]:g}")

fig = Figure(figsize=(9, 3.5), layout="constrained")
left, right = fig.subplots(1, 2)
for controller, group in table.groupby("controller"):
    left.plot(group["load_mass_kg"], group["peak_error_mm"], "o-", label=controller)
    right.plot(group["load_mass_kg"], group["settling_time_s"], "o-", label=controller)
left.set(xlabel="load mass [kg]", ylabel="peak joint error after the step [mm]")
right.set(xlabel="load mass [kg]", ylabel="settling time [s]")
for ax in (left, right):
    ax.grid(True, alpha=0.3)
    ax.legend()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)
fig.savefig(out / "load_mass_sweep.png", dpi=110)
print(f"figure: {out / 'load_mass_sweep.png'}")
