"""Closed-loop figures of merit (paper §5.2) against hand-checkable cases and the default designs."""

import math

import control
import numpy as np
import pytest

from orthoglide_control.analysis import noise_to_control_nyquist
from orthoglide_control.frequency import (bandwidth, dominant_damping, loop_figures, noise_to_control,
                                          reference_transfer, resonance_peak_db, weighted_complementary,
                                          weighting)

TE = 2.5e-3


def test_bandwidth_of_a_tustin_first_order_lag_is_the_warped_continuous_one():
    # Tustin maps H(jΩ) onto H(e^{jωTe}) with Ω = (2/Te) tan(ωTe/2): magnitudes are kept, pulsations warped.
    wc = 80.0
    H = control.c2d(control.tf([1.0], [1.0 / wc, 1.0]), TE, "tustin")
    omega_3db = wc * math.sqrt(10 ** 0.3 - 1.0)  # |1/(jΩ/wc + 1)|² = 10^-0.3
    assert bandwidth(H) == pytest.approx(2.0 / TE * math.atan(omega_3db * TE / 2.0), rel=1e-9)


def test_bandwidth_drop_level_and_never_dropping_gain():
    H = control.tf([0.1], [1.0, -0.9], 0.01)
    assert bandwidth(H, dbdrop=-6.0) > bandwidth(H, dbdrop=-3.0)
    assert bandwidth(control.tf([1.0, 0.0], [1.0, 0.0], TE)) == math.inf
    with pytest.raises(ValueError, match="dbdrop must be a negative"):
        bandwidth(H, dbdrop=3.0)
    with pytest.raises(ValueError, match="discrete-time system"):
        bandwidth(control.tf([1.0], [1.0, 1.0]))


@pytest.mark.parametrize("zeta", [0.2, 0.4, 0.6])
def test_resonance_peak_of_a_tustin_second_order_system(zeta):
    wn = 60.0
    H = control.c2d(control.tf([wn ** 2], [1.0, 2 * zeta * wn, wn ** 2]), TE, "tustin")
    peak_db, w_peak = resonance_peak_db(H)
    assert peak_db == pytest.approx(20 * math.log10(1.0 / (2 * zeta * math.sqrt(1 - zeta ** 2))), abs=1e-6)
    w_r = wn * math.sqrt(1 - 2 * zeta ** 2)
    assert w_peak == pytest.approx(2.0 / TE * math.atan(w_r * TE / 2.0), rel=1e-4)


def test_no_resonance_is_zero_db():
    peak_db, _ = resonance_peak_db(control.tf([0.1], [1.0, -0.9], 0.01))
    assert (peak_db, _) == (0.0, 0.0)


def test_dominant_damping_is_the_slowest_pole_zoh_mapped():
    # zoh maps every pole s to exp(s Te): the slow pair (ζ = 0.3, 20 rad/s) dominates a fast real pole.
    s = control.tf("s")
    H = control.c2d(400.0 * 500.0 / ((s ** 2 + 2 * 0.3 * 20 * s + 400) * (s + 500)), TE, "zoh")
    zeta, wn, pole = dominant_damping(H)
    assert (zeta, wn) == pytest.approx((0.3, 20.0), rel=1e-9)
    assert abs(pole) == pytest.approx(math.exp(-0.3 * 20 * TE), rel=1e-12)
    zeta_real, wn_real, _ = dominant_damping(control.c2d(500.0 / (s + 500) * 50.0 / (s + 50), TE, "zoh"))
    assert (zeta_real, wn_real) == pytest.approx((1.0, 50.0), rel=1e-9)


def test_preview_changes_the_phase_only(default_designs):
    gpc = default_designs[("gpc", 0)]
    omega = np.array([5.0, 50.0, 500.0])
    with_preview = reference_transfer(gpc).frequency_response(omega)
    without = reference_transfer(gpc, preview=False).frequency_response(omega)
    np.testing.assert_allclose(with_preview.magnitude, without.magnitude, rtol=1e-12)
    advance = np.angle(with_preview.complex.ravel() / without.complex.ravel())
    np.testing.assert_allclose(advance, np.angle(np.exp(1j * omega * gpc.T_lead * TE)), atol=1e-9)


def test_youla_keeps_the_reference_response(default_designs):
    gpc, rgpc = (loop_figures(default_designs[(c, 0)]) for c in ("gpc", "rgpc"))
    assert rgpc.bandwidth_rad_s == pytest.approx(gpc.bandwidth_rad_s, rel=1e-8)
    assert rgpc.damping_ratio == pytest.approx(gpc.damping_ratio, rel=1e-8)
    assert rgpc.natural_pulsation_rad_s == pytest.approx(gpc.natural_pulsation_rad_s, rel=1e-8)


def test_every_loop_follows_a_constant_reference(default_designs):
    for c in ("ctc", "gpc", "rgpc"):
        assert float(np.real(reference_transfer(default_designs[(c, 0)]).dcgain())) == pytest.approx(1.0, abs=1e-9)


def test_noise_to_control_at_nyquist_matches_the_closed_form(default_designs):
    for c in ("ctc", "gpc", "rgpc"):
        rst = default_designs[(c, 0)]
        at_nyquist = noise_to_control(rst).frequency_response([math.pi / TE]).magnitude.ravel()[0]
        assert at_nyquist == pytest.approx(noise_to_control_nyquist(rst), rel=1e-9)


def test_weighting_of_eq_21():
    W = weighting(TE)
    assert float(np.real(W.dcgain())) == pytest.approx(1.0)  # (1 - 0.6)/0.4
    assert W.frequency_response([math.pi / TE]).magnitude.ravel()[0] == pytest.approx(4.0)  # (1 + 0.6)/0.4


def test_robustification_lowers_the_weighted_complementary_peak(default_designs):
    omega = np.linspace(1.0, math.pi / TE, 3000)
    peak = {c: np.max(weighted_complementary(default_designs[(c, 0)]).frequency_response(omega).magnitude)
            for c in ("gpc", "rgpc")}
    assert peak["rgpc"] < peak["gpc"]
    assert peak["rgpc"] == pytest.approx(default_designs[("rgpc", 0)].design["gamma"], rel=1e-3)


def test_with_t_equal_to_r_the_reference_sees_the_feedback_loop(default_designs):
    # CTC's RST form has T = R and no preview: y/r is the complementary sensitivity itself.
    ctc = loop_figures(default_designs[("ctc", 0)])
    assert ctc.complementary_bandwidth_rad_s == pytest.approx(ctc.bandwidth_rad_s, rel=1e-12)
    gpc = loop_figures(default_designs[("gpc", 0)])
    assert gpc.complementary_bandwidth_rad_s > 2 * gpc.bandwidth_rad_s  # GPC's T filters the reference
