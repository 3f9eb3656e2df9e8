import math

import numpy as np
import pytest

from loop_simulation import simulate_loop
from orthoglide_control.analysis import (characteristic_polynomial, closed_loop_poles, frequency_response,
                                         noise_to_control_nyquist)
from orthoglide_control.gpc import carima_double_integrator, gpc_rst
from orthoglide_control.youla import (DEFAULT_YD_LOWER, DEFAULT_YD_UPPER, YoulaDesignError,
                                      youla_robustify)

TE = 2.5e-3


@pytest.fixture(scope="module")
def pair():
    A, B = carima_double_integrator(TE)
    g = gpc_rst(A, B, 1, 10, 1, 1e-9, TE)
    return g, youla_robustify(g, A, B, noise_seed=0)


def envelope(spec, t):
    return np.array([next(v for te, v in spec if ti < te) for ti in t])


def test_counts_and_recorded_settings(pair):
    g, r = pair
    assert r.counts == (8, 7, 15) and r.T_lead == g.T_lead == 10
    d = r.design
    assert d["controller"] == "rgpc" and d["noise_bound"] == 4.5 and d["deg_N"] == 4
    assert d["yd_upper"][-1] == [None, 0.02] and 1.0 <= d["gamma"] < 3.0
    assert len(d["N"]) == 5 and len(d["D"]) == 6


def test_characteristic_polynomial_is_D_times_gpc(pair):
    g, r = pair
    D = np.poly([0.6] * 5)          # (1 - 0.6 z⁻¹)^5, ascending z⁻¹ = descending z
    expected = np.trim_zeros(np.convolve(D, characteristic_polynomial(g)), "b")
    got = characteristic_polynomial(r)
    n = max(len(got), len(expected))
    got, expected = np.pad(got, (0, n - len(got))), np.pad(expected, (0, n - len(expected)))
    assert np.allclose(got, expected, rtol=0, atol=1e-9)
    assert np.all(np.abs(closed_loop_poles(r)) < 1)


def test_reference_transfer_unchanged(pair):
    g, r = pair
    w = np.linspace(1.0, math.pi / TE * 0.999, 300)
    a, b = frequency_response(g, "y/r", w), frequency_response(r, "y/r", w)
    assert np.max(np.abs(a - b) / np.abs(a)) < 1e-7
    ref = lambda k: 0.0 if k < 15 else 0.005   # noqa: E731
    yg, _ = simulate_loop(g, 200, ref=ref)
    yr, _ = simulate_loop(r, 200, ref=ref)
    np.testing.assert_allclose(yr, yg, atol=1e-9 * 0.005)


def test_noise_to_control_reduced(pair):
    g, r = pair
    ng, nr = noise_to_control_nyquist(g), noise_to_control_nyquist(r)
    assert ng == pytest.approx(9e5, rel=0.05)
    assert nr < ng / 10


def test_templates_hold_in_independent_simulation(pair):
    _, r = pair
    steps = int(0.5 / TE)
    y, _ = simulate_loop(r, steps, out_dist=np.ones(steps))      # y/d step response
    t = np.arange(steps) * TE
    assert y[0] == pytest.approx(1.0)
    assert np.all(y <= envelope(DEFAULT_YD_UPPER, t) + 1e-6)
    assert np.all(y >= envelope(DEFAULT_YD_LOWER, t) - 1e-6)
    assert abs(y[-1]) < 1e-4                                      # settles (integral action)
    noise = math.sqrt(1e-9) * np.random.default_rng(0).standard_normal(400)
    _, u = simulate_loop(r, 400, noise=noise)
    assert np.max(np.abs(u)) <= 4.5 * (1 + 1e-6)
    assert np.max(np.abs(u)) > 4.0                                # the bound is active


def test_gpc_violates_the_noise_template(pair):
    g, _ = pair
    noise = math.sqrt(1e-9) * np.random.default_rng(0).standard_normal(400)
    _, u = simulate_loop(g, 400, noise=noise)
    assert np.max(np.abs(u)) > 10 * 4.5


def test_impossible_noise_bound_is_named():
    A, B = carima_double_integrator(TE)
    g = gpc_rst(A, B, 1, 10, 1, 1e-9, TE)
    with pytest.raises(YoulaDesignError) as exc:
        youla_robustify(g, A, B, noise_bound=0.01, noise_seed=0)
    assert "noise bound" in str(exc.value) and "0.01" in str(exc.value)
    assert "smallest bound" in str(exc.value)


def test_impossible_envelope_is_named():
    A, B = carima_double_integrator(TE)
    g = gpc_rst(A, B, 1, 10, 1, 1e-9, TE)
    with pytest.raises(YoulaDesignError, match="envelope"):
        youla_robustify(g, A, B, yd_upper=((0.006, 1.0), (math.inf, 1e-4)), yd_lower=((math.inf, -1e-4),))


def test_delayed_model_needs_a_larger_noise_bound():
    A, B = carima_double_integrator(TE, delay=1)
    g = gpc_rst(A, B, 2, 11, 1, 1e-9, TE)
    with pytest.raises(YoulaDesignError, match="smallest bound"):
        youla_robustify(g, A, B, noise_bound=4.5, noise_seed=0)
    r = youla_robustify(g, A, B, noise_bound=9.0, noise_seed=0)
    assert r.counts == (8, 8, 15)                  # B with a leading zero lengthens z⁻¹BN
    assert np.all(np.abs(closed_loop_poles(r, 1)) < 1)


@pytest.mark.parametrize("kw, name", [({"deg_N": -1}, "deg_N"), ({"D_pole": 1.0}, "D_pole"),
                                      ({"noise_bound": 0.0}, "noise_bound"),
                                      ({"yd_upper": ((0.1, 1.0),)}, "yd_upper")])
def test_bad_settings(kw, name):
    A, B = carima_double_integrator(TE)
    g = gpc_rst(A, B, 1, 10, 1, 1e-9, TE)
    with pytest.raises(ValueError, match=name):
        youla_robustify(g, A, B, **kw)
