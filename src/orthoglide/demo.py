"""Short demonstration: the plant FMU held at the isotropic point by gravity compensation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy import simulate_fmu
from fmpy.util import write_csv

from orthoglide_model import RobotParameters, gravity_compensation

__all__ = ["run_gravity_demo"]


def run_gravity_demo(fmu_dir: str | Path, out: str | Path, stop_time: float = 0.5) -> Path:
    """Simulate ``OrthoglidePlant.fmu`` for ``stop_time`` [s] with the static gravity forces [N].

    Returns the path of the CSV written (columns: time [s], forces [N], q [m], platform x, y, z [m]).
    """
    if not stop_time > 0.0:
        raise ValueError(f"stop_time = {stop_time!r} s must be > 0")
    fmu = Path(fmu_dir) / "OrthoglidePlant.fmu"
    if not fmu.exists():
        raise FileNotFoundError(f"{fmu} not found: run `orthoglide build` first")
    force = gravity_compensation((0.0, 0.0, 0.0), RobotParameters.nominal())
    dtype = [("time", float), ("force_1", float), ("force_2", float), ("force_3", float)]
    signals = np.array([(0.0, *force), (stop_time, *force)], dtype=dtype)
    result = simulate_fmu(str(fmu), stop_time=stop_time, output_interval=2.5e-3, step_size=2.5e-3,
                          input=signals, start_values={"position_noise_variance": 0.0},
                          output=["q_1", "q_2", "q_3", "x", "y", "z"])
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    write_csv(str(out), result)
    return out
