"""My own controller against the paper's: a retuned design in the same controller FMU.

A design is a JSON file that a controller FMU reads through its ``rst_file`` parameter, so a new
tuning needs no rebuild. Here CTC is retuned faster (ω_r = 80 rad/s instead of the paper's 50) and
run against the paper's CTC and RGPC on the same scenario; the table and the overlaid figure say
which tracks better and at what cost in force noise.

    .venv/bin/python examples/my_controller_against_the_papers.py --out results/examples
"""

import argparse
from pathlib import Path

import pandas as pd

import orthoglide

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
parser.add_argument("--out", default="results/examples", help="folder of the figure and the design")
parser.add_argument("--stop-time", type=float, default=None, help="end of the runs [s] (default: the whole figure)")
args = parser.parse_args()
out = Path(args.out)
out.mkdir(parents=True, exist_ok=True)

# my design: the paper's CTC with a faster outer loop; design() checks its stability
mine = out / "ctc_fast.json"
orthoglide.design("ctc", omega_r=80.0, out=mine)

scenario = dict(trajectory="circle", max_acceleration=3.0, stop_time=args.stop_time, fmu_dir=args.fmus)
runs = {
    "paper's CTC": orthoglide.run(controller="ctc", **scenario),
    "paper's RGPC": orthoglide.run(controller="rgpc", **scenario),
    # the CTC FMU with my design file
    "my CTC (ω_r = 80 rad/s)": orthoglide.run(controller="ctc", params={"controller.rst_file": str(mine.resolve())},
                                            **scenario),
}

# one row per controller: the totals of each run's metrics
table = pd.DataFrame({name: r.metrics().loc["total"] for name, r in runs.items()}).T
table["rmse_mm"] = table["rmse_m"] * 1e3
print(table[["rmse_mm", "force_noise_rms_N", "force_peak_N"]].round(4).to_string())
best = table["rmse_m"].idxmin()
print(f"best tracking: {best}")

# the three runs overlaid, with our names in the legend
first, *others = runs.values()
first.plot(out / "my_controller_against_the_papers.png", others=others, labels=list(runs))
print(f"figure: {out / 'my_controller_against_the_papers.png'}")
