"""Inverse and direct geometric models, workspace and joint-range checks."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from orthoglide_model import RobotParameters, WorkspaceError, check_joints, check_pose, dgm, igm
from orthoglide_model.kinematics import inverse_jacobian

P = RobotParameters.nominal()
WS = P.workspace
coordinate = st.floats(WS.cube_min, WS.cube_max, allow_nan=False)


def test_isotropic_point():
    assert igm((0.0, 0.0, 0.0), P) == pytest.approx((P.leg_length_1,) * 3, abs=0.0)
    assert dgm((P.leg_length_1,) * 3, P) == pytest.approx((0.0, 0.0, 0.0), abs=1e-15)


def test_igm_hand_computed():
    p = (0.05, -0.02, 0.01)
    L = P.leg_length_1
    expected = (0.05 + math.sqrt(L**2 - 0.02**2 - 0.01**2), -0.02 + math.sqrt(L**2 - 0.05**2 - 0.01**2),
                0.01 + math.sqrt(L**2 - 0.05**2 - 0.02**2))
    assert igm(p, P) == pytest.approx(expected, rel=1e-15)


def test_dgm_inverts_igm_on_a_grid():
    grid = np.linspace(WS.cube_min, WS.cube_max, 9)
    worst = 0.0
    for p in itertools.product(grid, grid, grid):
        worst = max(worst, max(abs(a - b) for a, b in zip(dgm(igm(p, P), P), p)))
    assert worst < 1e-13


@settings(max_examples=300, deadline=None)
@given(coordinate, coordinate, coordinate,
       st.tuples(*(st.floats(-5e-4, 5e-4) for _ in range(3))))
def test_dgm_inverts_igm_with_unequal_legs(x, y, z, leg_errors):
    true = P.perturbed(absolute={f"leg_length_{i + 1}": e for i, e in enumerate(leg_errors)})
    p = dgm(igm((x, y, z), true), true)
    assert p == pytest.approx((x, y, z), abs=1e-12)


def test_cube_corners_map_onto_the_joint_range():
    corners = list(itertools.product((WS.cube_min, WS.cube_max), repeat=3))
    qs = np.array([igm(c, P) for c in corners] + [igm((WS.cube_max, 0.0, 0.0), P)])
    assert qs.min() == pytest.approx(WS.joint_min, abs=5e-5)
    assert qs.max() == pytest.approx(WS.joint_max, abs=5e-5)


def test_velocity_transmission_over_the_cube():
    """Chablat & Wenger: the velocity transmission factors stay within [0.5, 2] over the cube."""
    grid = np.linspace(WS.cube_min, WS.cube_max, 7)
    sv = [np.linalg.svd(np.array(inverse_jacobian(p, P)), compute_uv=False)
          for p in itertools.product(grid, grid, grid)]
    sv = np.concatenate(sv)
    assert sv.min() >= 0.5 - 1e-3 and sv.max() <= 2.0 + 1e-3


@pytest.mark.parametrize("p, axis", [((0.08, 0.0, 0.0), "x"), ((0.0, -0.13, 0.0), "y"),
                                     ((0.0, 0.0, float("nan")), "z")])
def test_pose_outside_the_cube_is_named(p, axis):
    with pytest.raises(WorkspaceError, match=f"p_{axis} = .* outside the workspace cube"):
        check_pose(p, P)


def test_joints_outside_the_range_are_named():
    with pytest.raises(WorkspaceError, match=r"q_2 = 0.5 m is outside the joint range \[0.1268, 0.3838\]"):
        check_joints((0.3, 0.5, 0.3), P)


def test_unreachable_pose_and_joints_raise():
    with pytest.raises(WorkspaceError, match="cannot be reached"):
        igm((0.0, 0.3, 0.3), P)
    with pytest.raises(WorkspaceError, match="no real assembly|working branch|positive"):
        dgm((0.6, 0.6, 0.6), P)
