"""``orthoglide export-fmu``: the closed loop of a scenario as one FMU (:mod:`orthoglide.interop.container`).

Takes the scenario options of ``export-ssp`` (those of ``run`` without ``--exchange``: the container
decides it). The FMU holds the native FMI 3.0 FMUs of ``<--fmus>/native-fmi3``; ``--flavour`` must
stay ``native``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .scenario_options import add_scenario_options, scenario_from_args

__all__ = ["add_export_fmu_parser"]


def _cmd_export_fmu(args: argparse.Namespace) -> int:
    from native_fmus.fmi3 import FMI3_FOLDER

    from ..api.tools import export_fmu
    from ..interop.container import CONTAINER_EXCHANGE, ContainerError

    if args.flavour != "native":
        print(f"orthoglide export-fmu: error: --flavour {args.flavour}: the closed-loop FMU holds the native "
              "FMUs only (--flavour native)", file=sys.stderr)
        return 2
    args.exchange = CONTAINER_EXCHANGE
    scenario = scenario_from_args(args).replace(fmu_dir=str(Path(args.fmus) / FMI3_FOLDER))
    try:
        path = export_fmu(args.out, scenario, fmus=args.fmus)
    except ContainerError as err:
        print(f"orthoglide export-fmu: error: {err}", file=sys.stderr)
        return 2
    print(f"wrote {path}: FMI 3.0 container of {scenario.fmu_dir} ({CONTAINER_EXCHANGE} exchange: controllers' "
          f"loop_delay_steps = 0 unless overridden); equals `orthoglide run --exchange {CONTAINER_EXCHANGE} "
          f"--flavour native` of the same scenario")
    return 0


def add_export_fmu_parser(subparsers) -> argparse.ArgumentParser:
    """``orthoglide export-fmu``: write the closed loop of a scenario as one FMU."""
    p = subparsers.add_parser(
        "export-fmu", help="write the scenario's closed loop (trajectory, controller, plant; native FMI 3.0) as "
                           "ONE FMI 3.0 co-simulation FMU (FMPy container), for tools without SSP import")
    add_scenario_options(p, exchange=False)
    p.set_defaults(flavour="native")
    p.add_argument("--out", required=True, help="the .fmu file to write")
    p.set_defaults(func=_cmd_export_fmu)
    return p
