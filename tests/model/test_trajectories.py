"""Platform reference trajectories: peak acceleration, rest to rest, geometry, derivatives, refusals."""

import math

import numpy as np
import pytest

from orthoglide_model import ParameterError, RobotParameters, WorkspaceError, igm
from orthoglide_model.timing import CIRCLE_PEAK, TRIANGLE_PEAK, quintic
from orthoglide_model.trajectories import PlatformTrajectory, check_feasible, joint_reference, make_trajectory

NOMINAL = RobotParameters.nominal()
SIZE = 0.05


def sample(traj, n=20001, margin=0.0):
    """Times over the motion (and ``margin`` on each side) with positions, velocities, accelerations."""
    t = np.linspace(traj.start_delay - margin, traj.end_time + margin, n)
    states = [traj.state(float(ti)) for ti in t]
    p = np.array([s[0] for s in states])
    v = np.array([s[1] for s in states])
    a = np.array([s[2] for s in states])
    return t, p, v, a


def test_scaling_constants_match_their_closed_forms():
    assert TRIANGLE_PEAK == pytest.approx(10.0 / math.sqrt(3.0), rel=1e-12)
    assert CIRCLE_PEAK == pytest.approx((15.0 * math.pi / 4.0) ** 2, rel=1e-12)


@pytest.mark.parametrize("shape", ["triangle", "circle"])
@pytest.mark.parametrize("a_max", [1.0, 5.0])
def test_peak_acceleration_equals_max_acceleration(shape, a_max):
    traj = make_trajectory(shape, a_max, SIZE, start_delay=0.1)
    _, _, _, a = sample(traj, margin=0.05)
    assert np.linalg.norm(a, axis=1).max() == pytest.approx(a_max, rel=1e-3)


@pytest.mark.parametrize("shape, k", [("triangle", 3 * math.sqrt(TRIANGLE_PEAK * SIZE)),
                                      ("circle", math.sqrt(CIRCLE_PEAK * SIZE / 2))])
def test_duration_scales_as_one_over_sqrt_acceleration(shape, k):
    for a_max in (1.0, 2.0, 3.0, 4.0, 5.0):
        traj = make_trajectory(shape, a_max, SIZE, start_delay=0.2)
        assert traj.duration == pytest.approx(k / math.sqrt(a_max), rel=1e-12)
        assert traj.end_time == pytest.approx(0.2 + traj.duration, rel=1e-12)


def test_triangle_is_rest_to_rest_at_every_vertex_and_closed():
    traj = make_trajectory("triangle", 3.0, SIZE, center=(0.01, -0.02, 0.005), start_delay=0.05)
    Te = traj.segment_time
    for k in range(4):
        t = traj.start_delay + k * Te
        for tv in (t - 1e-12, t, t + 1e-12):
            p, v, a = traj.state(tv)
            assert np.allclose(p, traj.vertices[k], atol=1e-12)
            assert np.allclose(v, 0.0, atol=1e-9) and np.allclose(a, 0.0, atol=1e-6)
    assert traj.position(0.0) == traj.position(traj.end_time) == traj.position(traj.end_time + 1.0)
    assert traj.position(0.0) == traj.vertices[0]


def test_triangle_geometry():
    center = (0.01, -0.02, 0.005)
    traj = make_trajectory("triangle", 2.0, SIZE, center=center)
    v = np.array(traj.vertices[:3])
    edges = [np.linalg.norm(v[(i + 1) % 3] - v[i]) for i in range(3)]
    assert edges == pytest.approx([SIZE] * 3, rel=1e-12)
    assert v.mean(axis=0) == pytest.approx(center, abs=1e-15)
    assert np.allclose(v[:, 2], center[2])  # in the x-y plane
    # each edge is straight: the mid-time point is the midpoint of the edge
    mid = traj.position(traj.start_delay + 0.5 * traj.segment_time)
    assert mid == pytest.approx(0.5 * (v[0] + v[1]), abs=1e-15)


@pytest.mark.parametrize("plane, fixed", [("xy", 2), ("yz", 0), ("zx", 1)])
def test_planes(plane, fixed):
    center = (0.01, -0.02, 0.005)
    for shape in ("triangle", "circle"):
        _, p, _, _ = sample(make_trajectory(shape, 1.0, SIZE, center=center, plane=plane), n=501)
        assert np.allclose(p[:, fixed], center[fixed], atol=1e-15)
        assert np.ptp(p, axis=0)[[i for i in range(3) if i != fixed]].min() > 0.04


def test_circle_diameter_rest_to_rest_and_closed():
    center = (-0.01, 0.02, 0.0)
    traj = make_trajectory("circle", 4.0, SIZE, center=center, start_delay=0.03)
    _, p, _, _ = sample(traj)
    radius = np.linalg.norm(p - np.array(center), axis=1)
    assert radius == pytest.approx(SIZE / 2, rel=1e-12)
    assert np.ptp(p[:, 0]) == pytest.approx(SIZE, rel=1e-6) and np.ptp(p[:, 1]) == pytest.approx(SIZE, rel=1e-6)
    for t in (traj.start_delay, traj.end_time):
        for tv in (t - 1e-12, t + 1e-12):
            pos, vel, acc = traj.state(tv)
            assert pos == pytest.approx(traj.start_point, abs=1e-12)
            assert np.allclose(vel, 0.0, atol=1e-9) and np.allclose(acc, 0.0, atol=1e-6)
    assert traj.position(0.0) == traj.position(traj.end_time + 0.5)


@pytest.mark.parametrize("shape", ["triangle", "circle"])
def test_velocity_and_acceleration_match_finite_differences(shape):
    traj = make_trajectory(shape, 5.0, SIZE, plane="zx", start_delay=0.01)
    h = 1e-5
    for t in np.linspace(traj.start_delay - 0.005, traj.end_time + 0.005, 97):
        t = float(t)
        p0, p2 = traj.position(t - h), traj.position(t + h)
        v0, v2 = traj.velocity(t - h), traj.velocity(t + h)
        v_fd = (np.subtract(p2, p0)) / (2 * h)
        a_fd = (np.subtract(v2, v0)) / (2 * h)
        assert np.allclose(traj.velocity(t), v_fd, atol=1e-6)
        assert np.allclose(traj.acceleration(t), a_fd, atol=1e-4)


def test_quintic_profile():
    assert quintic(0.5) == pytest.approx((0.5, 15.0 / 8.0, 0.0))
    s, sd, sdd = quintic(0.25)
    assert s == pytest.approx(10 / 64 - 15 / 256 + 6 / 1024)


def test_hold_stays_at_center():
    traj = make_trajectory("hold", max_acceleration=-1.0, size=0.0, center=(0.01, 0.02, -0.03))
    assert traj.duration == 0.0
    for t in (0.0, 0.5, 10.0):
        assert traj.state(t) == ((0.01, 0.02, -0.03), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def test_joint_reference_is_the_igm():
    traj = make_trajectory("circle", 2.0, SIZE)
    t = traj.start_delay + 0.3 * traj.duration
    assert joint_reference(traj, t, NOMINAL) == igm(traj.position(t), NOMINAL)


def test_paper_cases_are_feasible_within_400_N():
    for shape in ("triangle", "circle"):
        for a_max in (1.0, 5.0):
            peak = check_feasible(make_trajectory(shape, a_max, SIZE), NOMINAL, force_limit=400.0)
            # rising along y, the y actuator carries the weight (g·7.4 kg = 72.6 N) plus Coulomb friction
            assert 72.6 + NOMINAL.coulomb_friction < peak < 400.0


@pytest.mark.parametrize("kwargs, error, pattern", [
    ({"size": 0.2}, WorkspaceError, r"triangle \(edge size = 0\.2 m.*leaves the workspace.*p_y = .* m is "
                                    r"outside the workspace cube \[-0\.12678, 0\.07322\] m"),
    ({"shape": "circle", "center": (0.06, 0.0, 0.0)}, WorkspaceError,
     r"circle \(diameter .*centred at \(0\.06, 0, 0\) m leaves the workspace.*p_x = 0\.08(5|49+\d*) m is outside"),
    ({"max_acceleration": 5.0, "force_limit": 150.0}, ParameterError,
     r"max_acceleration = 5 m/s2 on the triangle .* needs an actuator force of 157\.\d N \(axis 2, "
     r"t = .* s\), beyond force_limit = 150 N"),
])
def test_infeasible_figures_are_refused(kwargs, error, pattern):
    kwargs = {"shape": "triangle", "max_acceleration": 1.0, "size": SIZE, **kwargs}
    with pytest.raises(error, match=pattern):
        make_trajectory(**kwargs, params=NOMINAL)


@pytest.mark.parametrize("kwargs, pattern", [
    ({"shape": "square"}, r"shape = 'square' is not allowed; allowed: triangle, circle, hold"),
    ({"plane": "xz"}, r"plane = 'xz' is not allowed; allowed: xy, yz, zx"),
    ({"max_acceleration": 0.0}, r"max_acceleration = 0.0 m/s2 must be > 0"),
    ({"max_acceleration": -2.0}, r"max_acceleration = -2.0 m/s2 must be > 0"),
    ({"max_acceleration": math.inf}, r"max_acceleration = inf m/s2 must be a finite number"),
    ({"size": 0.0}, r"size = 0.0 m must be > 0"),
    ({"size": math.nan}, r"size = nan m must be a finite number"),
    ({"start_delay": -0.1}, r"start_delay = -0.1 s must be >= 0"),
    ({"center": (0.0, math.nan, 0.0)}, r"center_y = nan m must be a finite number"),
])
def test_bad_arguments_are_refused(kwargs, pattern):
    with pytest.raises(ParameterError, match=pattern):
        make_trajectory(**kwargs)
    with pytest.raises(ValueError, match=pattern):  # the constructor validates too
        PlatformTrajectory(**{"center": (0.0, 0.0, 0.0), **kwargs})


def test_negative_force_limit_is_refused():
    with pytest.raises(ParameterError, match=r"force_limit = -1.0 N must be >= 0"):
        check_feasible(make_trajectory(), NOMINAL, force_limit=-1.0)
