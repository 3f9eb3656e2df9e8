"""Dynamic model: energy conservation, inverse∘direct = identity, static forces."""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.integrate import solve_ivp

from orthoglide_model import (RobotParameters, gravity_compensation, igm, inverse_dynamics, inverse_jacobian,
                              joint_acceleration, joint_velocity, mass_matrix, mechanical_energy,
                              platform_acceleration)

P = RobotParameters.nominal()
FRICTIONLESS = P.replace(viscous_friction=0.0, coulomb_friction=0.0)
WS = P.workspace
inner = st.floats(WS.cube_min + 0.01, WS.cube_max - 0.01)
speed = st.floats(-1.2, 1.2)
force = st.floats(-400.0, 400.0)


def test_energy_is_conserved_without_friction_and_input():
    def rhs(t, s):
        return [*s[3:], *platform_acceleration(s[:3], s[3:], (0.0, 0.0, 0.0), FRICTIONLESS)]

    s0 = [0.01, 0.02, -0.03, 0.4, 0.3, -0.5]
    sol = solve_ivp(rhs, (0.0, 0.08), s0, rtol=1e-11, atol=1e-13, dense_output=True)
    energies = [mechanical_energy(s[:3], s[3:], FRICTIONLESS) for s in sol.sol(np.linspace(0, 0.08, 50)).T]
    kinetic0 = energies[0] - mechanical_energy(s0[:3], (0, 0, 0), FRICTIONLESS)
    assert kinetic0 > 0.5  # the test moves the robot for real
    assert np.ptp(energies) < 1e-8 * kinetic0


def test_friction_dissipates_energy():
    def rhs(t, s):
        return [*s[3:], *platform_acceleration(s[:3], s[3:], (0.0, 0.0, 0.0), P.replace(gravity=0.0))]

    s0 = [0.0, 0.0, 0.0, 0.3, 0.2, -0.1]
    sol = solve_ivp(rhs, (0.0, 0.02), s0, rtol=1e-10, atol=1e-12, t_eval=np.linspace(0, 0.02, 20))
    energies = [mechanical_energy(s[:3], s[3:], P.replace(gravity=0.0)) for s in sol.y.T]
    assert np.all(np.diff(energies) < 0)


@settings(max_examples=100, deadline=None)
@given(st.tuples(inner, inner, inner), st.tuples(speed, speed, speed), st.tuples(force, force, force),
       st.floats(0.0, 2.0))
def test_inverse_dynamics_inverts_direct_dynamics(p, pd, gamma, load):
    qdd = joint_acceleration(p, pd, gamma, P, load)
    qd = joint_velocity(inverse_jacobian(p, P), pd)
    assert inverse_dynamics(igm(p, P), qd, qdd, P, load) == pytest.approx(gamma, abs=1e-9)


@settings(max_examples=50, deadline=None)
@given(st.tuples(inner, inner, inner))
def test_mass_matrix_is_symmetric_positive_definite_and_consistent(p):
    q = igm(p, P)
    A = np.array(mass_matrix(q, P))
    assert A == pytest.approx(A.T, abs=1e-12)
    assert np.linalg.eigvalsh(A).min() > 0
    zero = (0.0, 0.0, 0.0)
    h = np.array(inverse_dynamics(q, zero, zero, P))
    unit = np.array(inverse_dynamics(q, zero, (0.0, 1.0, 0.0), P))
    assert unit - h == pytest.approx(A[:, 1], rel=1e-12)


def test_static_force_at_the_isotropic_point_is_the_gravity_load_on_y():
    # J = I at the isotropic point, so the whole weight rests on actuator y: g times its carriage 2 kg,
    # its own leg 1.2 kg, half of each other leg 0.6 + 0.6 kg and the platform 3 kg = 7.4 kg. The
    # reflected rotor/screw mass (6 kg) is inertia only and weighs nothing.
    assert gravity_compensation((0.0, 0.0, 0.0), P) == pytest.approx((0.0, 72.6, 0.0), abs=0.1)
    mc, ml, mp, g = P.carriage_mass, P.leg_mass, P.platform_mass, P.gravity
    weight = g * (mc + ml + 2 * 0.5 * ml + mp)
    assert gravity_compensation((0.0, 0.0, 0.0), P) == pytest.approx((0.0, weight, 0.0), abs=1e-12)
    assert gravity_compensation((0.0, 0.0, 0.0), P, load_mass=1.0)[1] == pytest.approx(weight + g)


def test_reflected_rotor_mass_adds_inertia_but_no_weight():
    heavy = P.replace(rotor_mass=2.0 * P.rotor_mass)
    q = igm((0.0, 0.0, 0.0), P)
    assert gravity_compensation((0.0, 0.0, 0.0), heavy) == pytest.approx(gravity_compensation((0.0, 0.0, 0.0), P),
                                                                         abs=1e-12)
    A, A_heavy = np.array(mass_matrix(q, P)), np.array(mass_matrix(q, heavy))
    assert A_heavy - A == pytest.approx(P.rotor_mass * np.eye(3), abs=1e-12)


def test_energy_is_conserved_with_gravity_and_a_heavy_rotor():
    """Potential energy and weight agree: a wrong weight of the rotor would break this balance."""
    model = FRICTIONLESS.replace(rotor_mass=20.0)

    def rhs(t, s):
        return [*s[3:], *platform_acceleration(s[:3], s[3:], (0.0, 0.0, 0.0), model)]

    s0 = [0.0, 0.02, 0.0, 0.0, 0.5, 0.0]
    sol = solve_ivp(rhs, (0.0, 0.08), s0, rtol=1e-11, atol=1e-13, dense_output=True)
    energies = [mechanical_energy(s[:3], s[3:], model) for s in sol.sol(np.linspace(0, 0.08, 50)).T]
    heights = sol.sol(np.linspace(0, 0.08, 50))[1]
    assert np.ptp(heights) > 0.01  # the platform rises and falls under gravity
    assert np.ptp(energies) < 1e-8 * energies[0] + 1e-9


def test_gravity_compensation_holds_the_platform():
    p = (0.03, -0.05, 0.02)
    gamma = gravity_compensation(p, P)
    assert platform_acceleration(p, (0.0, 0.0, 0.0), gamma, P) == pytest.approx((0.0, 0.0, 0.0), abs=1e-12)
