import json

import numpy as np
import pytest

from orthoglide_control.analysis import (UnstableDesignError, analyse, characteristic_polynomial, check_stable,
                                         closed_loop, closed_loop_poles, complementary_peak, is_stable,
                                         load_step_settling_time, margins, noise_to_control_nyquist,
                                         sensitivity_peak, bode_data)
from orthoglide_control.ctc import ctc_rst
from orthoglide_control.rst import RstController

TE = 0.1


def test_characteristic_polynomial_hand_case():
    # R = (r0,), S = (1,): Δ A S + z⁻¹ B R = (1 - 3z⁻¹ + 3z⁻² - z⁻³) + r0 Te²/2 (z⁻¹ + z⁻²)
    rst = RstController(R=(2.0,), S=(1.0,), T=(2.0,), Te=TE)
    b = TE ** 2 / 2
    np.testing.assert_allclose(characteristic_polynomial(rst), [1, -3 + 2 * b, 3 + 2 * b, -1], atol=1e-15)
    np.testing.assert_allclose(characteristic_polynomial(rst, delay=1), [1, -3, 3 + 2 * b, -1 + 2 * b], atol=1e-15)
    poles = closed_loop_poles(rst)
    assert np.all(np.diff(np.abs(poles)) <= 1e-12)            # sorted by decreasing modulus
    assert not is_stable(rst)                                  # pure integral action on 1/s²


def test_stability_and_check(default_designs):
    gpc0 = default_designs[("gpc", 0)]
    assert is_stable(gpc0, 0) and not is_stable(gpc0, 1)
    with pytest.raises(UnstableDesignError) as exc:
        check_stable(gpc0, 1)
    msg = str(exc.value)
    assert "|z| = 1.009" in msg and "1 extra sample" in msg
    assert issubclass(UnstableDesignError, ValueError)
    assert check_stable(gpc0, 0) is gpc0


def test_noise_to_control_nyquist_closed_form():
    c = ctc_rst()
    A = np.array([1.0, -2.0, 1.0])
    B = 2.5e-3 ** 2 / 2 * np.array([1.0, 1.0])
    ev = lambda p, z: np.polyval(np.asarray(p)[::-1], 1 / z)   # noqa: E731
    z = -1.0
    pc = ev(np.convolve(np.convolve(A, [1, -1]), c.S), z) + ev(np.concatenate([[0], np.convolve(B, c.R)]), z)
    expected = abs(ev(A, z) * ev(c.R, z) / pc)
    assert noise_to_control_nyquist(c) == pytest.approx(expected, rel=1e-10)
    # B(-1) = 0: the plant does not pass Nyquist, so |u/b| there is A(-1) R(-1) / (Δ(-1) A(-1) S(-1))
    assert expected == pytest.approx(abs(ev(c.R, z) / (2 * ev(c.S, z))), rel=1e-12)


def test_sensitivity_relations(default_designs):
    c = default_designs[("ctc", 0)]
    w = np.linspace(1, np.pi / c.Te * 0.99, 200)
    s = closed_loop(c, "y/d")(np.exp(1j * w * c.Te))
    t = closed_loop(c, "y/b")(np.exp(1j * w * c.Te))
    np.testing.assert_allclose(s + (-t), 1.0, atol=1e-9)       # S + T = 1 with y/b = -T
    assert sensitivity_peak(c) >= 1.0 and complementary_peak(c) >= 1.0
    with pytest.raises(ValueError, match="which"):
        closed_loop(c, "x/y")


def test_margins_ctc_plausible(default_designs):
    m0 = margins(default_designs[("ctc", 0)], 0)
    m1 = margins(default_designs[("ctc", 0)], 1)
    assert 30 < m0["phase_margin_deg"] < 90 and m0["gain_margin"] > 2
    # one more sample of delay costs ω_c Te [rad] of phase at the same crossover
    lost = m0["phase_margin_deg"] - m1["phase_margin_deg"]
    assert lost == pytest.approx(np.degrees(m0["gain_crossover_rad_s"] * 2.5e-3), rel=1e-3)
    assert m1["gain_margin"] < m0["gain_margin"]


def test_bode_data_shapes(default_designs):
    w, mag, ph = bode_data(default_designs[("gpc", 0)])
    assert w.shape == mag.shape == ph.shape and np.all(mag > 0)
    assert mag[0] > 1e3 > mag[-1]                  # triple integrator at low frequency


def test_analyse_summary_is_json(default_designs):
    a = analyse(default_designs[("rgpc", 0)])
    d = a.to_dict()
    json.dumps(d, allow_nan=False)
    assert a.stable and a.max_pole_modulus == pytest.approx(0.8811, abs=1e-3)
    assert all(len(p) == 2 for p in d["closed_loop_poles"])
    assert a.noise_to_control_peak >= a.noise_to_control_nyquist


def test_load_step_settling(default_designs):
    t_gpc = load_step_settling_time(default_designs[("gpc", 0)])
    t_ctc = load_step_settling_time(default_designs[("ctc", 0)])
    assert 0 < t_gpc < t_ctc < 0.5
