"""First- and second-order kinematics against finite differences."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from orthoglide_model import RobotParameters, igm, inverse_jacobian, second_order_term
from orthoglide_model.geometry import leg_radii

P = RobotParameters.nominal()
WS = P.workspace
inner = st.floats(WS.cube_min + 0.01, WS.cube_max - 0.01)
speed = st.floats(-1.2, 1.2)


def test_identity_at_the_isotropic_point():
    assert np.array(inverse_jacobian((0.0, 0.0, 0.0), P)) == pytest.approx(np.eye(3), abs=0.0)


@settings(max_examples=100, deadline=None)
@given(st.tuples(inner, inner, inner))
def test_inverse_jacobian_against_finite_differences(p):
    h = 1e-7
    K = np.array(inverse_jacobian(p, P))
    numeric = np.empty((3, 3))
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        numeric[:, j] = (np.array(igm(np.add(p, e), P)) - np.array(igm(np.subtract(p, e), P))) / (2 * h)
    assert K == pytest.approx(numeric, abs=1e-7)


@settings(max_examples=100, deadline=None)
@given(st.tuples(inner, inner, inner), st.tuples(speed, speed, speed), st.tuples(speed, speed, speed))
def test_second_order_term_against_finite_differences(p, pd, pdd):
    """q̈ = K p̈ + c (eq. 19) equals d²/dt² IGM(p(t)) along p(t) = p + pd t + pdd t²/2."""
    p, pd, pdd = map(np.array, (p, pd, pdd))
    h = 1e-4

    def q(t):
        return np.array(igm(p + pd * t + 0.5 * pdd * t * t, P))

    numeric = (q(h) - 2.0 * q(0.0) + q(-h)) / h**2
    K = np.array(inverse_jacobian(p, P))
    qd = K @ pd
    c = np.array(second_order_term(leg_radii(p, P), pd, qd))
    assert K @ pdd + c == pytest.approx(numeric, abs=2e-5 * (1 + np.abs(numeric).max()))
