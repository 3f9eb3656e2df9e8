"""Helpers that drive FMUs through FMPy (via orchestration.FmuComponent) in the tests."""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Mapping, Sequence

import numpy as np

from orchestration import FmuComponent

TRAJECTORY_OUTPUTS = ("q_ref_preview_1", "q_ref_preview_2", "q_ref_preview_3", "q_ref_1", "q_ref_2", "q_ref_3",
                      "x_ref", "y_ref", "z_ref")
PLANT_OUTPUTS = ("q_1", "q_2", "q_3", "qd_1", "qd_2", "qd_3", "q_meas_1", "q_meas_2", "q_meas_3",
                 "qd_meas_1", "qd_meas_2", "qd_meas_3", "x", "y", "z")


def run_plant(fmu: Path, steps: int, force: Callable[[float, dict], Sequence[float]],
              parameters: Mapping[str, object] | None = None, step_size: float = 2.5e-3,
              name: str = "plant") -> dict[str, np.ndarray]:
    """Simulate the plant FMU for ``steps`` communication steps; ``force(t, outputs)`` gives Γ [N]."""
    with FmuComponent(name, fmu) as plant:
        plant.instantiate()
        plant.set_parameters(parameters or {})
        plant.initialize(0.0)
        out_vr = plant.value_references(PLANT_OUTPUTS)
        in_vr = plant.value_references(("force_1", "force_2", "force_3"))
        rows, times = [], []
        for k in range(steps + 1):
            t = k * step_size
            values = dict(zip(PLANT_OUTPUTS, plant.get_real(out_vr)))
            rows.append([values[n] for n in PLANT_OUTPUTS])
            times.append(t)
            if k == steps:
                break
            plant.set_real(in_vr, list(force(t, values)))
            plant.do_step(t, step_size)
    data = np.array(rows)
    result = {n: data[:, i] for i, n in enumerate(PLANT_OUTPUTS)}
    result["time"] = np.array(times)
    return result


def run_trajectory(fmu: Path, steps: int, parameters: Mapping[str, object] | None = None,
                   start_time: float = 0.0) -> np.ndarray:
    """Outputs :data:`TRAJECTORY_OUTPUTS` of the trajectory FMU after initialisation and after each
    of ``steps`` do_steps of its ``sample_time`` (the parameter's, else 2.5e-3 s): (steps + 1, 9)."""
    h = (parameters or {}).get("sample_time", 2.5e-3)
    with FmuComponent("trajectory", fmu) as traj:
        traj.instantiate()
        traj.set_parameters(parameters or {})
        traj.initialize(start_time)
        vr = traj.value_references(TRAJECTORY_OUTPUTS)
        rows = [traj.get_real(vr)]
        for k in range(steps):
            traj.do_step(start_time + k * h, h)
            rows.append(traj.get_real(vr))
    return np.array(rows)
