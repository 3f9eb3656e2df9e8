"""What each reference records: the experiments of every model alone, and the closed-loop scenarios.

Per model (:data:`MODEL_REFERENCES`), run alone in FMPy over its DefaultExperiment (0 to 1 s, step
2.5 ms):

- ``<model>_out.csv``: every input at its start value (the trajectory has no input);
- for the plant and the controllers, ``<model>_in.csv`` and ``<model>_driven_out.csv``: inputs
  that move, so that the reference exercises the dynamics and the control law, not a rest state.
  The inputs are written at every communication point (FMPy interpolates linearly between rows, and
  at a row's own time it applies the row's value exactly).

Driven inputs (SI units, t [s]; ``start`` is the input's start value in the modelDescription):

- plant: ``force_i = start_i + A_i cos(2π f_i t)`` [N] with A = 40, 30, 40 N and f = 2, 3, 2.5 Hz.
  A cosine, not a sine: its velocity response has zero mean, so the platform oscillates about a
  point of its workspace instead of drifting out of it;
- controllers: a 1 mm reference oscillation ``q_ref_preview_i = start_i + a sin(2π f_i t)`` and a
  measurement that lags it and falls short, ``q_meas_i = start_i + 0.8 a sin(2π f_i (t - 20 ms))``,
  with its exact derivative as ``qd_meas_i`` [m/s] (a = 1 mm, f = 2, 3, 2.5 Hz): the RST law and the
  computed-torque inner loop both see an error that changes.

The columns are at most ten outputs (the FMI Cross-Check's rule of small files): for the plant its
true positions and velocities, one noisy measurement (the seeded sensor noise) and the platform
position.

The closed-loop reference (:data:`CLOSED_LOOP`) is the paper's default scenario: RGPC, the triangle
at 5 m/s², the 1 kg load step at 0.5 s during the figure, sensor noise (1e-9 m²) with seed 0 and the
plant of :data:`orthoglide.simulation.scenarios.PAPER_UNCERTAINTY`, recorded once per exchange: the
ordered one (our master, the controllers' delay-0 design; also what the ``export-fmu`` container
does) and the Jacobi one (the delay-1 design and 11 samples of preview, as ecos, libcosim and FMPy's
SSP runner need).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping

import numpy as np

from ..simulation.scenarios import Scenario

__all__ = ["ModelReference", "MODEL_REFERENCES", "model_reference", "ClosedLoopReference", "CLOSED_LOOP",
           "CLOSED_LOOP_COLUMNS", "OUT", "IN", "DRIVEN_OUT"]

OUT, IN, DRIVEN_OUT = "_out.csv", "_in.csv", "_driven_out.csv"  # file name suffixes (native_fmus.ls_ref)

_PLANT_FORCE = (40.0, 30.0, 40.0)  # [N] amplitudes about the start values
_FREQUENCIES = (2.0, 3.0, 2.5)  # [Hz] one per axis, so that the axes do not move alike
_REFERENCE_AMPLITUDE = 1e-3  # [m]
_MEASURED_FRACTION = 0.8  # [1] the measurement falls short of the reference ...
_MEASURED_LAG = 0.02  # [s] ... and lags it


def _plant_inputs(t: np.ndarray, start: Mapping[str, float]) -> dict[str, np.ndarray]:
    return {f"force_{i}": start[f"force_{i}"] + a * np.cos(2 * math.pi * f * t)
            for i, a, f in zip((1, 2, 3), _PLANT_FORCE, _FREQUENCIES)}


def _controller_inputs(t: np.ndarray, start: Mapping[str, float]) -> dict[str, np.ndarray]:
    inputs = {}
    for i, f in zip((1, 2, 3), _FREQUENCIES):
        w, a = 2 * math.pi * f, _REFERENCE_AMPLITUDE
        inputs[f"q_ref_preview_{i}"] = start[f"q_ref_preview_{i}"] + a * np.sin(w * t)
        inputs[f"q_meas_{i}"] = start[f"q_meas_{i}"] + _MEASURED_FRACTION * a * np.sin(w * (t - _MEASURED_LAG))
        inputs[f"qd_meas_{i}"] = start[f"qd_meas_{i}"] + _MEASURED_FRACTION * a * w * np.cos(w * (t - _MEASURED_LAG))
    return inputs


@dataclass(frozen=True)
class ModelReference:
    """The references of one model: the output ``columns`` recorded (after ``time``) and, for a
    model with inputs, ``driven(t, start)`` giving each input's values on the time grid ``t`` [s]
    from the inputs' start values."""

    model_identifier: str
    columns: tuple[str, ...]
    driven: Callable[[np.ndarray, Mapping[str, float]], dict[str, np.ndarray]] | None = None

    def files(self) -> tuple[str, ...]:
        """The file names of its references (in ``references/<model>/``)."""
        suffixes = (OUT, IN, DRIVEN_OUT) if self.driven is not None else (OUT,)
        return tuple(self.model_identifier + s for s in suffixes)


_FORCES = ("force_1", "force_2", "force_3")
MODEL_REFERENCES: tuple[ModelReference, ...] = (
    ModelReference("OrthoglidePlant", ("q_1", "q_2", "q_3", "qd_1", "qd_2", "qd_3", "q_meas_1", "x", "y", "z"),
                   _plant_inputs),
    ModelReference("TrajectoryGenerator", ("q_ref_preview_1", "q_ref_preview_2", "q_ref_preview_3", "q_ref_1",
                                           "q_ref_2", "q_ref_3", "x_ref", "y_ref", "z_ref")),
    ModelReference("CtcController", _FORCES, _controller_inputs),
    ModelReference("GpcController", _FORCES, _controller_inputs),
    ModelReference("RgpcController", _FORCES, _controller_inputs),
)


def model_reference(model_identifier: str) -> ModelReference:
    """The entry of ``model_identifier``; KeyError lists the known ones."""
    for entry in MODEL_REFERENCES:
        if entry.model_identifier == model_identifier:
            return entry
    raise KeyError(f"no reference for {model_identifier!r}; known: {[m.model_identifier for m in MODEL_REFERENCES]}")


@dataclass(frozen=True)
class ClosedLoopReference:
    """One closed-loop reference: ``references/closed_loop/<name>.csv`` (and ``.json``)."""

    name: str
    scenario: Scenario


_PAPER_DEFAULT = Scenario(controller="rgpc", trajectory="triangle", max_acceleration=5.0, load_mass=1.0,
                          load_time=0.5, seed=0, noise_variance=1e-9, uncertainty=True)
CLOSED_LOOP: tuple[ClosedLoopReference, ...] = (
    ClosedLoopReference("rgpc_triangle_a5_load_ordered", _PAPER_DEFAULT.replace(exchange="ordered")),
    ClosedLoopReference("rgpc_triangle_a5_load_jacobi", _PAPER_DEFAULT.replace(exchange="jacobi")),
)
# ten columns, all of them outputs of the export-fmu container too (orthoglide.interop.container.OUTPUTS)
CLOSED_LOOP_COLUMNS = ("time", *(f"trajectory.q_ref_{i}" for i in (1, 2, 3)), *(f"plant.q_{i}" for i in (1, 2, 3)),
                       *(f"controller.force_{i}" for i in (1, 2, 3)))
