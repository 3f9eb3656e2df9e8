"""The SSP in ecos: the same closed loop in a third-party co-simulation host.

``export_ssp`` writes the scenario as an SSP 1.0 package (the three FMUs, their parameters, the
connections with units) for ecos, a Jacobi host: the controllers then take their one-sample-delay
designs. ecos runs it; our master with ``exchange="jacobi"`` runs the same scenario; ``compare`` says
whether the two agree and draws both and their difference.

    .venv/bin/python examples/ssp_in_ecos.py --out results/examples
"""

import argparse
from pathlib import Path

import orthoglide
from orthoglide.interop.hosts import run_host

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--fmus", default="fmus", help="folder of the built FMUs (default: fmus)")
parser.add_argument("--out", default="results/examples", help="folder of the SSP, the CSVs and the figure")
parser.add_argument("--stop-time", type=float, default=0.5, help="end of the run [s] (default: 0.5)")
args = parser.parse_args()
out = Path(args.out)

scenario = dict(controller="gpc", trajectory="circle", max_acceleration=2.0, stop_time=args.stop_time,
                flavour="native", fmu_dir=args.fmus)  # native FMUs: ecos loads them without Python

ssp = orthoglide.export_ssp(out / "gpc_circle.ssp", host="ecos", **scenario)
print(f"wrote {ssp}")

# ecos runs the SSP (the command line: orthoglide host-run --host ecos gpc_circle.ssp --out ...)
in_ecos = run_host("ecos", ssp, out=out / "gpc_circle_ecos.csv", stop_time=args.stop_time)
print(f"ecos: {len(in_ecos.data)} rows in {in_ecos.wall_time_s:.2f} s")

# our master with the same exchange as ecos
ours = orthoglide.run(exchange="jacobi", out=out / "gpc_circle_ours.csv", **scenario)

# ecos writes its CSV with 6 decimals: ±5e-7 in each column's unit (m, m/s, N), hence atol 1e-6
table = orthoglide.compare(out / "gpc_circle_ecos.csv", ours, rtol=1e-9, atol=1e-6,
                           plot=out / "ssp_in_ecos.png")
print(table[["column", "max_abs_deviation", "ok"]].tail(6).to_string(index=False))
print(f"ecos and our master agree on all {len(table)} columns: {table.attrs['ok']}")
print(f"figure: {out / 'ssp_in_ecos.png'}")
