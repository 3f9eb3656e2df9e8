from fractions import Fraction as F

import numpy as np
import pytest

from orthoglide_control.analysis import closed_loop_poles
from orthoglide_control.ctc import ctc_gains, ctc_rst


def test_paper_gains():
    assert ctc_gains(1.0, 50.0) == (7500.0, 150.0, 125000.0)
    k, kTD, kTI = ctc_gains(0.7, 30.0)
    assert (k, kTD, kTI) == pytest.approx((2.4 * 900, 2.4 * 30, 27000))


def test_eq5_hand_computed():
    # ξ = 1, ω_r = 50, N = 30, Te = 2.5 ms: T_D = 0.02 s, T_I = 0.06 s, N Te/2T_D = 15/8
    # T_Id = 0.12 s -> Te/T_Id = 1/48; T_Dd/Te = 30/(1 + 15/8) = 240/23; ν = -7/23
    te_tid, tdd_te, nu = F(1, 48), F(240, 23), F(-7, 23)
    r0 = 7500 * (1 + te_tid + tdd_te)
    r1 = 7500 * (-1 - nu - te_tid * (-1 + nu) - 2 * tdd_te)
    r2 = 7500 * (nu - te_tid * nu + tdd_te)
    c = ctc_rst()
    assert c.R == pytest.approx([float(r0), float(r1), float(r2)], rel=1e-14)
    assert c.S == pytest.approx((1.0, 7 / 23), rel=1e-14)
    assert c.T == c.R and c.T_lead == 0 and c.counts == (3, 2, 3)


def continuous_poles(xi, w, N):
    k, kTD, kTI = ctc_gains(xi, w)
    TD, TI = kTD / k, k / kTI
    # s² · TI s (1 + TD s/N) + k [TI s (1 + TD s/N) + (1 + TD s/N) + TI TD s²]
    den = np.polymul([1, 0, 0], np.polymul([TI, 0], [TD / N, 1]))
    num = k * np.polyadd(np.polyadd(np.polymul([TI, 0], [TD / N, 1]), [TD / N, 1]), [TI * TD, 0, 0])
    return np.roots(np.polyadd(den, num))


@pytest.mark.parametrize("w", [20.0, 35.0, 50.0])
def test_discrete_poles_match_continuous_design(w):
    Te = 2.5e-3
    zd = closed_loop_poles(ctc_rst(omega_r=w, Te=Te))
    assert np.all(np.abs(zd) < 1)
    zc = np.exp(continuous_poles(1.0, w, 30.0) * Te)
    # the slow (dominant) complex pair is reproduced closely, every pole roughly (Tustin vs ZOH)
    dom_d, dom_c = zd[np.argmax(np.abs(zd))], zc[np.argmax(np.abs(zc))]
    assert abs(abs(dom_d) - abs(dom_c)) < 0.01
    for p in zd:
        assert np.min(np.abs(zc - p)) < 0.15


def test_poles_tend_to_eq4_with_small_sampling_and_fast_filter():
    Te, w = 1e-4, 50.0
    zd = closed_loop_poles(ctc_rst(omega_r=w, N=2000.0, Te=Te))
    slow = zd[np.abs(zd) > 0.9]
    s = np.log(slow) / Te
    assert len(slow) == 3
    # triple pole -ω_r of eq. 4: a triple root splits as ε^(1/3), so each pole is only
    # roughly -ω_r, but their sum (the trace, first-order sensitive) is close to -3 ω_r
    assert np.all(np.abs(s + w) < 0.25 * w)
    assert abs(np.sum(s).real + 3 * w) < 0.02 * 3 * w


def test_faster_omega_gives_faster_poles():
    mods = [np.max(np.abs(closed_loop_poles(ctc_rst(omega_r=w)))) for w in (20, 35, 50, 70)]
    assert all(a > b for a, b in zip(mods, mods[1:]))


def test_nu_is_tustin_stable():
    c = ctc_rst()
    assert -1 < c.design["nu"] < 1


@pytest.mark.parametrize("kw", [{"xi": 0}, {"omega_r": -1}, {"N": float("nan")}, {"Te": 0}])
def test_bad_settings(kw):
    with pytest.raises(ValueError, match=list(kw)[0]):
        ctc_rst(**kw)
