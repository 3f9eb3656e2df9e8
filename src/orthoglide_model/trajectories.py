"""Platform (Cartesian) reference trajectories of the paper's experiments (§5.2).

Three shapes, each in one coordinate plane through ``center`` (``plane`` "xy", the paper's, "yz"
or "zx"; the first letter is the in-plane axis u, the second v):

- ``"triangle"``: equilateral, edge ``size`` [m], centroid at ``center``; the first vertex lies on
  +v from the centroid and the edges run counter-clockwise in (u, v). Each edge is a fifth-degree
  rest-to-rest polynomial ``s(τ) = 10τ³ - 15τ⁴ + 6τ⁵`` (zero velocity and acceleration at every
  vertex); the path starts and ends at the first vertex.
- ``"circle"``: diameter ``size`` [m], centred at ``center``, starting at ``center + R e_u``
  (R = size/2); the angle ``θ(t) = 2π s(t/T)`` is the same quintic, so the motion starts and ends
  at rest (zero velocity and acceleration) at the same point.
- ``"hold"``: stay at ``center`` (duration 0; ``max_acceleration`` and ``size`` are ignored).

The duration makes the *peak* platform acceleration magnitude equal ``max_acceleration``.
Accelerations scale as 1/T², so the peak is computed once for a unit duration (dense sampling
refined by golden-section search, see :func:`.timing.unit_peak_acceleration`) and scaled:

- triangle: ``T_edge = sqrt(k_tri · size / a_max)`` with ``k_tri = max |s''| = 10/√3 ≈ 5.7735``;
  the motion lasts ``3 T_edge``;
- circle: ``T = sqrt(k_circ · R / a_max)`` with ``k_circ = max_τ sqrt((2π s'')² + (2π s')⁴)``,
  tangential plus centripetal part; the maximum is at τ = 1/2 (pure centripetal),
  ``k_circ = (2π · 15/8)² = (15π/4)² ≈ 138.79``.

Time ``t`` [s] is the trajectory's own clock: the platform holds the start point for
``t < start_delay`` (so that a controller's reference FIFO can be filled at rest), moves during
``duration``, and holds the end point after ``end_time = start_delay + duration``.

The per-sample evaluation (:meth:`PlatformTrajectory.position` etc.) is plain float math on
3-tuples; numpy is not used.

Examples
--------
>>> traj = make_trajectory("triangle", max_acceleration=1.0, size=0.05)
>>> round(traj.duration, 4), traj.position(0.0) == traj.position(traj.end_time)
(1.6119, True)
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

from .dynamics import inverse_dynamics
from .errors import ParameterError, WorkspaceError
from .geometry import check_joints, check_pose, igm, leg_radii
from .kinematics import inverse_jacobian_from_radii, matvec3, second_order_term
from .parameters import RobotParameters
from .timing import CIRCLE_PEAK, TRIANGLE_PEAK, TWO_PI, quintic

__all__ = [
    "SHAPES",
    "PLANES",
    "PlatformTrajectory",
    "make_trajectory",
    "check_feasible",
    "joint_reference",
]

Vec3 = tuple[float, float, float]

SHAPES = ("triangle", "circle", "hold")
PLANES = {"xy": (0, 1), "yz": (1, 2), "zx": (2, 0)}  # plane -> (index of u, index of v)


@dataclass(frozen=True)
class PlatformTrajectory:
    """A platform reference p(t) [m], its velocity [m/s] and acceleration [m/s²].

    The constructor validates the arguments (see :func:`make_trajectory`).

    Attributes
    ----------
    shape : str
        One of :data:`SHAPES`.
    max_acceleration : float
        Peak platform acceleration magnitude over the motion [m/s²] (ignored by "hold").
    size : float
        Triangle edge or circle diameter [m] (ignored by "hold").
    center : tuple of 3 float
        Triangle centroid, circle centre or held point [m].
    plane : str
        One of :data:`PLANES`.
    start_delay : float
        Time spent at rest at the start point before the motion [s].
    """

    shape: str = "triangle"
    max_acceleration: float = 1.0
    size: float = 0.05
    center: Vec3 = (0.0, 0.0, 0.0)
    plane: str = "xy"
    start_delay: float = 0.0
    _segment_time: float = field(init=False, repr=False, compare=False, default=0.0)
    _vertices: tuple = field(init=False, repr=False, compare=False, default=())

    def __post_init__(self):
        shape, plane, center = self.shape, self.plane, self.center
        if shape not in SHAPES:
            raise ParameterError(f"shape = {shape!r} is not allowed; allowed: {', '.join(SHAPES)}")
        if plane not in PLANES:
            raise ParameterError(f"plane = {plane!r} is not allowed; allowed: {', '.join(PLANES)}")
        if len(center) != 3:
            raise ParameterError(f"center = {center!r} must have 3 coordinates [m]")
        c = tuple(_finite(f"center_{axis}", v, "m") for axis, v in zip("xyz", center))
        delay = _finite("start_delay", self.start_delay, "s")
        if delay < 0.0:
            raise ParameterError(f"start_delay = {self.start_delay!r} s must be >= 0")
        if shape != "hold":
            accel = _finite("max_acceleration", self.max_acceleration, "m/s2")
            if accel <= 0.0:
                raise ParameterError(f"max_acceleration = {self.max_acceleration!r} m/s2 must be > 0 "
                                     "(and finite)")
            size = _finite("size", self.size, "m")
            if size <= 0.0:
                raise ParameterError(f"size = {self.size!r} m must be > 0 (and finite)")
            object.__setattr__(self, "max_acceleration", accel)
            object.__setattr__(self, "size", size)
        object.__setattr__(self, "center", c)
        object.__setattr__(self, "start_delay", delay)
        iu, iv = PLANES[plane]
        if self.shape == "triangle":
            segment = math.sqrt(TRIANGLE_PEAK * self.size / self.max_acceleration)
            radius = self.size / math.sqrt(3.0)
            vertices = []
            for k in range(3):
                angle = 0.5 * math.pi + k * TWO_PI / 3.0
                vertices.append(_embed(c, iu, iv, radius * math.cos(angle), radius * math.sin(angle)))
            vertices.append(vertices[0])
        elif self.shape == "circle":
            segment = math.sqrt(CIRCLE_PEAK * 0.5 * self.size / self.max_acceleration)
            vertices = [_embed(c, iu, iv, 0.5 * self.size, 0.0)]
        else:
            segment, vertices = 0.0, [c]
        object.__setattr__(self, "_segment_time", segment)
        object.__setattr__(self, "_vertices", tuple(vertices))

    # -- timing ----------------------------------------------------------------------------------
    @property
    def duration(self) -> float:
        """Motion time [s] (3 edges for the triangle, one turn for the circle, 0 for hold)."""
        return 3.0 * self._segment_time if self.shape == "triangle" else self._segment_time

    @property
    def segment_time(self) -> float:
        """Time of one triangle edge, or of the whole circle [s]."""
        return self._segment_time

    @property
    def end_time(self) -> float:
        """start_delay + duration [s]; the end point is held afterwards."""
        return self.start_delay + self.duration

    @property
    def vertices(self) -> tuple[Vec3, ...]:
        """Triangle vertices in traversal order, first repeated at the end [m]; start point otherwise."""
        return self._vertices

    @property
    def start_point(self) -> Vec3:
        """Position held before the motion [m] (the end point too: every path is closed)."""
        return self._vertices[0]

    # -- evaluation ------------------------------------------------------------------------------
    def state(self, t: float) -> tuple[Vec3, Vec3, Vec3]:
        """(position [m], velocity [m/s], acceleration [m/s²]) at time t [s].

        Parameters
        ----------
        t : float
            Time on the trajectory's clock [s].
        """
        zero = (0.0, 0.0, 0.0)
        tm = t - self.start_delay
        T = self._segment_time
        if self.shape == "hold" or tm <= 0.0 or tm >= self.duration:
            return self._vertices[0], zero, zero
        if self.shape == "triangle":
            edge = min(int(tm / T), 2)
            s, sd, sdd = quintic((tm - edge * T) / T)
            a, b = self._vertices[edge], self._vertices[edge + 1]
            d = (b[0] - a[0], b[1] - a[1], b[2] - a[2])
            k1, k2 = sd / T, sdd / (T * T)
            return ((a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]),
                    (k1 * d[0], k1 * d[1], k1 * d[2]),
                    (k2 * d[0], k2 * d[1], k2 * d[2]))
        # circle
        iu, iv = PLANES[self.plane]
        R = 0.5 * self.size
        s, sd, sdd = quintic(tm / T)
        theta, w, wd = TWO_PI * s, TWO_PI * sd / T, TWO_PI * sdd / (T * T)
        cos, sin = math.cos(theta), math.sin(theta)
        c = self.center
        return (_embed(c, iu, iv, R * cos, R * sin),
                _embed(zero, iu, iv, -R * w * sin, R * w * cos),
                _embed(zero, iu, iv, -R * (wd * sin + w * w * cos), R * (wd * cos - w * w * sin)))

    def position(self, t: float) -> Vec3:
        """Platform position p(t) [m].

        Parameters
        ----------
        t : float
            Time on the trajectory's clock [s].
        """
        return self.state(t)[0]

    def velocity(self, t: float) -> Vec3:
        """Platform velocity ṗ(t) [m/s].

        Parameters
        ----------
        t : float
            Time on the trajectory's clock [s].
        """
        return self.state(t)[1]

    def acceleration(self, t: float) -> Vec3:
        """Platform acceleration p̈(t) [m/s²].

        Parameters
        ----------
        t : float
            Time on the trajectory's clock [s].
        """
        return self.state(t)[2]


def _embed(c: Sequence[float], iu: int, iv: int, u: float, v: float) -> Vec3:
    """c + u e_iu + v e_iv."""
    p = [c[0], c[1], c[2]]
    p[iu] += u
    p[iv] += v
    return (p[0], p[1], p[2])


def _finite(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} {unit} must be a finite number")
    return float(value)


def make_trajectory(shape: str = "triangle", max_acceleration: float = 1.0, size: float = 0.05,
                    center: Sequence[float] = (0.0, 0.0, 0.0), plane: str = "xy",
                    start_delay: float = 0.0, params: RobotParameters | None = None,
                    force_limit: float = 0.0) -> PlatformTrajectory:
    """Validated :class:`PlatformTrajectory`; with ``params``, also :func:`check_feasible`.

    Parameters
    ----------
    shape : str
        "triangle", "circle" or "hold".
    max_acceleration : float
        Peak platform acceleration magnitude [m/s²], > 0 and finite (ignored by "hold").
    size : float
        Triangle edge / circle diameter [m], > 0 and finite (ignored by "hold").
    center : sequence of 3 float
        Centroid / centre / held point [m].
    plane : str
        "xy", "yz" or "zx".
    start_delay : float
        Rest at the start point before the motion [s], >= 0.
    params : RobotParameters, optional
        Model for the workspace and force check (none by default).
    force_limit : float
        Largest admissible inverse-dynamics actuator force [N]; 0 disables the force check.

    Raises
    ------
    ParameterError
        A bad argument (the message names it, its value and the allowed range), or, with
        ``params``, forces beyond ``force_limit``.
    WorkspaceError
        With ``params``, if the figure leaves the workspace cube or the joint range.

    Examples
    --------
    >>> make_trajectory("square")
    Traceback (most recent call last):
    ...
    orthoglide_model.errors.ParameterError: shape = 'square' is not allowed; allowed: triangle, circle, hold
    """
    traj = PlatformTrajectory(shape, max_acceleration, size, tuple(center), plane, start_delay)
    if params is not None:
        check_feasible(traj, params, force_limit)
    return traj


def _describe(traj: PlatformTrajectory) -> str:
    c = ", ".join(f"{v:.6g}" for v in traj.center)
    if traj.shape == "hold":
        return f"hold at ({c}) m"
    what = "edge" if traj.shape == "triangle" else "diameter"
    return f"{traj.shape} ({what} size = {traj.size:.6g} m, plane {traj.plane}) centred at ({c}) m"


def check_feasible(traj: PlatformTrajectory, params: RobotParameters, force_limit: float = 0.0,
                   sample_time: float = 1e-3) -> float:
    """Refuse a trajectory outside the workspace or beyond the actuator force limit.

    The motion is sampled every ``sample_time`` (and at its end); at each sample the pose is
    checked against the workspace cube (``check_pose``), the IGM against the joint range
    (``check_joints``), and the nominal inverse dynamics ``Γ = A(q) q̈ + h(q, q̇)`` with
    ``q̇ = K ṗ`` and ``q̈ = K p̈ + c`` (eq. 17-19) against ``force_limit``.

    Parameters
    ----------
    traj : PlatformTrajectory
    params : RobotParameters
        The nominal model (geometry, workspace and dynamics).
    force_limit : float
        Largest admissible |Γ_i| [N]; 0 disables the force check.
    sample_time : float
        Sampling period of the check [s].

    Returns
    -------
    float
        The largest |Γ_i| reached [N].

    Raises
    ------
    WorkspaceError
        If a sample leaves the cube or the joint range (names the coordinate, its value and the range).
    ParameterError
        If a force exceeds ``force_limit`` (names the acceleration, the force reached and the limit).
    """
    limit = _finite("force_limit", force_limit, "N")
    if limit < 0.0:
        raise ParameterError(f"force_limit = {force_limit!r} N must be >= 0 (0 disables the check)")
    n = max(1, math.ceil(traj.duration / sample_time))
    peak, worst = 0.0, (0.0, 1)
    for k in range(n + 1):
        t = traj.start_delay + traj.duration * k / n
        p, pd, pdd = traj.state(t)
        try:
            check_pose(p, params)
            q = igm(p, params)
            check_joints(q, params)
        except WorkspaceError as err:
            raise WorkspaceError(f"{_describe(traj)} leaves the workspace at t = {t:.6g} s: {err}") from None
        rho = leg_radii(p, params)
        K = inverse_jacobian_from_radii(p, rho)
        qd = matvec3(K, pd)
        c = second_order_term(rho, pd, qd)
        Kp = matvec3(K, pdd)
        qdd = (Kp[0] + c[0], Kp[1] + c[1], Kp[2] + c[2])
        forces = inverse_dynamics(q, qd, qdd, params)
        for i, f in enumerate(forces, start=1):
            if abs(f) > peak:
                peak, worst = abs(f), (t, i)
    if limit > 0.0 and peak > limit:
        raise ParameterError(
            f"max_acceleration = {traj.max_acceleration:.6g} m/s2 on the {_describe(traj)} needs an actuator "
            f"force of {peak:.4g} N (axis {worst[1]}, t = {worst[0]:.6g} s), beyond force_limit = "
            f"{limit:.6g} N; lower max_acceleration or raise force_limit")
    return peak


def joint_reference(traj: PlatformTrajectory, t: float, params: RobotParameters) -> Vec3:
    """Actuator reference q_ref(t) = IGM(p(t)) [m].

    Parameters
    ----------
    traj : PlatformTrajectory
        The reference trajectory.
    t : float
        Time on the trajectory's clock [s].
    params : RobotParameters
        The nominal robot of the IGM.
    """
    return igm(traj.position(t), params)
