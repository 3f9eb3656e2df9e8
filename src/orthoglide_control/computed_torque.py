"""Computed-torque control with an RST outer loop per axis (paper Fig. 1-2): the run-time law of
every controller FMU (CTC, GPC and RGPC differ only in their RST polynomials).

Inner loop (eq. 1-2): ``Γ = Â(q) w + ĥ(q, q̇)`` with the NOMINAL model (``orthoglide_model``),
identified friction estimate included, which leaves three decoupled double integrators ``q̈ = w``.
Outer loop, axis i: ``S Δw_i(t) = -R q_i(t) + T(z) r_i(t)`` (:class:`~orthoglide_control.rst.RstFilter`).

Which velocity: the inner loop evaluates ĥ and the friction estimate at the MEASURED joint velocity
``qd_meas``; the RST loop sees only the measured positions ``q_meas``.

Plain float math (no numpy) on the per-sample path.
"""

from __future__ import annotations

import math
from typing import Sequence

from orthoglide_model import RobotParameters
from orthoglide_model.dynamics import InverseDynamics

from .rst import RstController, RstFilter

__all__ = ["ComputedTorqueController"]

Vec3 = tuple[float, float, float]


def _vec(values: Sequence[float]) -> str:
    return "(" + ", ".join(repr(float(v)) for v in values) + ")"


class ComputedTorqueController:
    """Three-axis computed-torque + RST controller.

    Parameters
    ----------
    rst : RstController
        Outer-loop design (one per axis, identical on the three axes).
    model : RobotParameters
        Nominal model of the inner loop (masses, geometry, identified friction estimate).
    preview_steps : int
        P: the reference input is r(t+P) [m]; a FIFO keeps r(t..t+P). Must be >= ``rst.T_lead``.
    force_limit : float
        Saturation of each actuator force [N]; ``0`` disables it. The RST state is not modified by
        the saturation.

    Examples
    --------
    >>> from orthoglide_control.ctc import ctc_rst
    >>> ctrl = ComputedTorqueController(ctc_rst(), RobotParameters.nominal(), preview_steps=10)
    >>> L = 0.31058
    >>> [round(f, 3) for f in ctrl.forces((L, L, L), (0.0, 0.0, 0.0), (L, L, L))]  # gravity: g·7.4 kg
    [0.0, 72.594, 0.0]
    """

    def __init__(self, rst: RstController, model: RobotParameters, preview_steps: int,
                 force_limit: float = 0.0):
        if not (math.isfinite(force_limit) and force_limit >= 0.0):
            raise ValueError(f"force_limit = {force_limit!r} N must be >= 0 (0: no limit)")
        self.rst = rst
        self.model = model
        self.preview_steps = preview_steps
        self.force_limit = force_limit
        self._inverse_dynamics = InverseDynamics(model)  # Â(q) w + ĥ(q, q̇), eq. 1
        self._axes = [RstFilter(rst, preview_steps) for _ in range(3)]
        self._started = False

    @property
    def started(self) -> bool:
        """Whether :meth:`start` has filled the reference FIFO."""
        return self._started

    def get_state(self) -> tuple[bool, tuple]:
        """Whether the first sample was committed, and each axis's :meth:`RstFilter.get_state`."""
        return self._started, tuple(axis.get_state() for axis in self._axes)

    def set_state(self, started: bool, axes) -> None:
        """Continue from a state of :meth:`get_state` (ValueError if a history length differs).

        Parameters
        ----------
        started : bool
            Whether the histories were filled by a first commit.
        axes : sequence of 3 tuples
            Each axis's (y_hist [m], du_hist [m/s²], r_hist [m], u [m/s²]).
        """
        for axis, state in zip(self._axes, axes):
            axis.set_state(*state)
        self._started = bool(started)

    def start(self, q_meas: Sequence[float], r_newest: Sequence[float]) -> None:
        """Fill the histories at rest: y = q_meas(t0) [m], every reference slot = r(t0+P) [m].

        Trajectories start at rest after a delay of at least P samples, so r(t0..t0+P) are equal.

        Parameters
        ----------
        q_meas : sequence of 3 float
            Measured actuator positions [m].
        r_newest : sequence of 3 float
            Newest joint reference r(t + P) [m].
        """
        for axis, y, r in zip(self._axes, q_meas, r_newest):
            axis.reset(y, r)
        self._started = True

    def acceleration_command(self, q_meas: Sequence[float], r_newest: Sequence[float]) -> Vec3:
        """Outer-loop output w [m/s²] (pure).

        Before the first :meth:`commit` the law is evaluated on histories at rest at the current
        inputs, without keeping them: the histories start at the first committed sample, whenever
        (and however often) a host reads the output before it.

        Parameters
        ----------
        q_meas : sequence of 3 float
            Measured actuator positions [m].
        r_newest : sequence of 3 float
            Newest joint reference r(t + P) [m].
        """
        if not self._started:
            a = [RstFilter(self.rst, self.preview_steps) for _ in range(3)]
            for axis, y, r in zip(a, q_meas, r_newest):
                axis.reset(y, r)
        else:
            a = self._axes
        return (a[0].output(q_meas[0], r_newest[0]), a[1].output(q_meas[1], r_newest[1]),
                a[2].output(q_meas[2], r_newest[2]))

    def forces(self, q_meas: Sequence[float], qd_meas: Sequence[float], r_newest: Sequence[float]) -> Vec3:
        """Actuator forces Γ [N] for the inputs of the current sample (pure: no state change).

        Parameters
        ----------
        q_meas : sequence of 3 float
            Measured actuator positions [m].
        qd_meas : sequence of 3 float
            Measured actuator velocities [m/s].
        r_newest : sequence of 3 float
            Newest joint reference r(t + P) [m].

        Raises
        ------
        ValueError
            The inner loop has no solution (q_meas is no pose of the robot) or the forces are not
            finite; a force is saturated at ``force_limit`` only when finite.
        """
        w = self.acceleration_command(q_meas, r_newest)
        try:
            gamma = self._inverse_dynamics(q_meas, qd_meas, w)
        except ArithmeticError:  # where C gives an infinity or a NaN (a division by zero)
            gamma = (math.nan, math.nan, math.nan)
        if not (math.isfinite(gamma[0]) and math.isfinite(gamma[1]) and math.isfinite(gamma[2])):
            # an overflow (an extreme design or model) is refused, never saturated into a force
            raise ValueError(f"the forces {_vec(gamma)} N are not finite for the inputs q_ref_preview = "
                             f"{_vec(r_newest)} m, q_meas = {_vec(q_meas)} m, qd_meas = {_vec(qd_meas)} m/s")
        limit = self.force_limit
        if limit > 0.0:  # finite here: the comparisons cannot send a NaN to either bound
            gamma = tuple(limit if g > limit else -limit if g < -limit else g for g in gamma)
        return gamma

    def commit(self, q_meas: Sequence[float], r_newest: Sequence[float]) -> None:
        """Advance every axis by one sample with the inputs of that sample.

        Parameters
        ----------
        q_meas : sequence of 3 float
            Measured actuator positions [m].
        r_newest : sequence of 3 float
            Newest joint reference r(t + P) [m].
        """
        if not self._started:
            self.start(q_meas, r_newest)
        for axis, y, r in zip(self._axes, q_meas, r_newest):
            axis.commit(y, r)
