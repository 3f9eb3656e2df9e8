"""How good is this run? One scenario, its numbers and its figure.

RGPC tracks the paper's triangle at a peak acceleration of 5 m/s², on the plant with the paper-style
uncertainty and sensor noise. ``metrics()`` gives, per actuator axis and in total, the paper's RMSE
(eq. 22) and the peak joint error over the motion, the RMS noise on the forces (against the same run
without sensor noise, which it simulates too) and the peak force: the numbers of REPORT.md.

    .venv/bin/python examples/how_good_is_this_run.py --out results/examples
"""

import argparse
from pathlib import Path

import orthoglide

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
parser.add_argument("--out", default="results/examples", help="folder of the figure and the CSV")
parser.add_argument("--stop-time", type=float, default=None, help="end of the run [s] (default: the whole figure)")
args = parser.parse_args()

# one run: the scenario's fields are keyword arguments (units: m/s², m, m², kg, s)
run = orthoglide.run(controller="rgpc", trajectory="triangle", max_acceleration=5.0,
                     stop_time=args.stop_time, fmu_dir=args.fmus)
print(run)

# the numbers: a pandas DataFrame in SI units that prints in mm, N and s
metrics = run.metrics()
print(metrics)
total = metrics.loc["total"]
print(f"total RMSE eq. 22: {total['rmse_m'] * 1e3:.4f} mm, force noise: {total['force_noise_rms_N']:.2f} N")

# the figure: joint tracking errors, forces and the platform path against the reference
out = Path(args.out)
run.plot(out / "how_good_is_this_run.png")
run.to_csv(out / "rgpc_triangle_a5.csv")  # the CSV of `orthoglide run`, with its side-car
print(f"figure: {out / 'how_good_is_this_run.png'}")
