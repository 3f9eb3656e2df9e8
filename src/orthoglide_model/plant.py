"""The Orthoglide as a simulated plant: true dynamics, load step and noisy sensors (no FMI).

The plant FMU is a thin wrapper around :class:`PlantSimulator`; tests and benchmarks drive the same
object directly.
"""

from __future__ import annotations

import math
from typing import Sequence

from .dynamics import ForwardDynamics
from .errors import ParameterError, WorkspaceError
from .geometry import check_joints, check_pose, igm, leg_radii
from .integrator import rk4_step, substep_count
from .kinematics import inverse_jacobian_from_radii, matvec3
from .parameters import RobotParameters
from .sensors import GaussianNoise

__all__ = ["PlantSimulator", "MAX_SUBSTEPS"]

# Most RK4 sub-steps in one communication step: a longer step (1e9 s) is refused at once instead
# of computing for hours (100000 sub-steps take a few seconds here, 125 s at the default 1.25 ms).
MAX_SUBSTEPS = 100_000

Vec3 = tuple[float, float, float]


class PlantSimulator:
    """True Orthoglide dynamics integrated by RK4, with a step load and Gaussian sensor noise.

    Parameters
    ----------
    params : RobotParameters
        The "true" robot.
    initial_position : sequence of 3 float
        Initial platform position p(0) [m] (at rest); default the isotropic point.
    position_noise_variance : float
        Variance of the joint-position sensor noise [m²] (paper §5.1: 1e-9).
    velocity_noise_variance : float
        Variance of the joint-velocity sensor noise [m²/s²].
    seed : int
        Seed of the noise generator.
    load_mass : float
        Mass [kg] added to the platform from ``load_time`` on (paper §6: 1 kg).
    load_time : float
        Time [s] of the load step; the load acts on every communication step that starts at or
        after it. ``inf`` means no load.
    max_substep : float
        Largest RK4 sub-step [s].

    Examples
    --------
    Held by the static forces, the noise-free plant stays at the isotropic point:

    >>> from orthoglide_model import RobotParameters, gravity_compensation
    >>> params = RobotParameters.nominal()
    >>> plant = PlantSimulator(params, position_noise_variance=0.0)
    >>> for k in range(40):
    ...     plant.step(k * 2.5e-3, 2.5e-3, gravity_compensation((0.0, 0.0, 0.0), params))
    >>> max(abs(v) for v in plant.p) < 1e-12
    True
    """

    def __init__(
        self,
        params: RobotParameters,
        initial_position: Sequence[float] = (0.0, 0.0, 0.0),
        position_noise_variance: float = 1e-9,
        velocity_noise_variance: float = 0.0,
        seed: int = 0,
        load_mass: float = 0.0,
        load_time: float = math.inf,
        max_substep: float = 1.25e-3,
    ):
        _check_non_negative("position_noise_variance", position_noise_variance)
        _check_non_negative("velocity_noise_variance", velocity_noise_variance)
        _check_non_negative("load_mass", load_mass)
        if not (isinstance(seed, int) and seed >= 0):
            raise ParameterError(f"seed = {seed!r} must be an integer >= 0")
        if math.isnan(load_time):
            raise ParameterError("load_time = nan must be a time in s (inf for no load)")
        if not (math.isfinite(max_substep) and max_substep > 0.0):
            raise ParameterError(f"max_substep = {max_substep!r} s must be > 0")
        p0 = tuple(float(v) for v in initial_position)
        check_pose(p0, params, name="initial_position")
        check_joints(igm(p0, params), params, name="initial q")
        self.params = params
        self.position_noise_variance = position_noise_variance
        self.velocity_noise_variance = velocity_noise_variance
        self.load_mass = load_mass
        self.load_time = load_time
        self.max_substep = max_substep
        self._noise = GaussianNoise(seed)
        self._free = ForwardDynamics(params)  # eq. 20 without and with the extra load
        self._loaded = ForwardDynamics(params, load_mass)
        self.q_meas: Vec3 = (0.0, 0.0, 0.0)
        self.qd_meas: Vec3 = (0.0, 0.0, 0.0)
        self._set_state(p0, (0.0, 0.0, 0.0), leg_radii(p0, params))
        self.measure()

    # -- state ---------------------------------------------------------------------------------
    def _set_state(self, p: Vec3, pd: Vec3, rho: Vec3) -> None:
        """Platform state p [m], ṗ [m/s] and the joint values derived from it once (ρ_i = q_i - p_i)."""
        self.p, self.pd = p, pd
        self.q: Vec3 = (p[0] + rho[0], p[1] + rho[1], p[2] + rho[2])  # true actuator positions [m]
        self.qd: Vec3 = matvec3(inverse_jacobian_from_radii(p, rho), pd)  # true velocities [m/s]

    def get_state(self) -> dict:
        """What changes while it runs: p [m], ṗ [m/s], q [m], q̇ [m/s], q_meas [m], q̇_meas [m/s]
        and the noise generator's state (the load needs none: it acts from ``load_time`` on)."""
        return {"p": self.p, "pd": self.pd, "q": self.q, "qd": self.qd, "q_meas": self.q_meas,
                "qd_meas": self.qd_meas, "noise": self._noise.get_state()}

    def set_state(self, state: dict) -> None:
        """Continue from a state of :meth:`get_state` (of a simulator built with the same parameters).

        Parameters
        ----------
        state : dict
            p, pd, q, qd, q_meas, qd_meas (3 floats each, in m and m/s) and noise.
        """
        vectors = {name: tuple(float(v) for v in state[name]) for name in ("p", "pd", "q", "qd", "q_meas", "qd_meas")}
        if any(len(v) != 3 for v in vectors.values()):
            raise ValueError(f"a plant state needs 3 values per vector, got {vectors!r}")
        self._noise.set_state(state["noise"])
        self.p, self.pd, self.q, self.qd = vectors["p"], vectors["pd"], vectors["q"], vectors["qd"]
        self.q_meas, self.qd_meas = vectors["q_meas"], vectors["qd_meas"]

    def load_active(self, time: float) -> bool:
        """Whether the extra load rides on the platform during the step starting at ``time`` [s].

        Parameters
        ----------
        time : float
            Start of the step [s].
        """
        return time >= self.load_time

    # -- simulation ----------------------------------------------------------------------------
    def step(self, time: float, step_size: float, force: Sequence[float]) -> None:
        """Advance from ``time`` to ``time + step_size`` [s] with the forces Γ [N] held constant.

        Parameters
        ----------
        time : float
            Start of the step [s].
        step_size : float
            Communication step [s].
        force : sequence of 3 float
            Actuator forces Γ [N], held over the step.

        Raises
        ------
        WorkspaceError
            If the platform leaves the workspace cube or the joint range (state left unchanged).
        """
        if not (math.isfinite(step_size) and step_size > 0.0):
            raise ParameterError(f"step_size = {step_size!r} s must be > 0")
        force = (float(force[0]), float(force[1]), float(force[2]))
        if not all(math.isfinite(f) for f in force):
            raise ParameterError(f"force = {force!r} N must be finite")
        if step_size / self.max_substep * (1.0 - 1e-12) > MAX_SUBSTEPS:  # the ratio of substep_count
            raise ParameterError(f"communication step {step_size!r} s would need more than {MAX_SUBSTEPS} RK4 "
                                 f"sub-steps of max_substep = {self.max_substep!r} s")
        params = self.params
        dynamics = self._loaded if self.load_active(time) else self._free

        def accel(p: Vec3, v: Vec3) -> Vec3:
            return dynamics(p, v, force)

        n = substep_count(step_size, self.max_substep)
        h = step_size / n
        p, v = self.p, self.pd
        try:
            for _ in range(n):
                p, v = rk4_step(p, v, h, accel)
            check_pose(p, params)
            rho = leg_radii(p, params)
            check_joints((p[0] + rho[0], p[1] + rho[1], p[2] + rho[2]), params)
        except (WorkspaceError, ValueError, ZeroDivisionError, OverflowError) as err:
            raise WorkspaceError(f"the platform left the workspace: {err}") from err
        self._set_state(p, v, rho)
        self.measure()

    def measure(self) -> None:
        """Draw the sensor noise for the current communication point."""
        q, qd = self.q, self.qd
        vq, vv = self.position_noise_variance, self.velocity_noise_variance
        s = self._noise.sample
        self.q_meas = (q[0] + s(vq), q[1] + s(vq), q[2] + s(vq))
        self.qd_meas = (qd[0] + s(vv), qd[1] + s(vv), qd[2] + s(vv))


def _check_non_negative(name: str, value: float) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0.0):
        raise ParameterError(f"{name} = {value!r} must be a finite number >= 0")
