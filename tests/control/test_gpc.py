import numpy as np
import pytest

from orthoglide_control.analysis import closed_loop_poles, is_stable
from orthoglide_control.gpc import carima_double_integrator, diophantine_ef, diophantine_gh, gpc_rst
from orthoglide_control.rst import RstFilter

TE = 2.5e-3


def test_carima_zoh_model():
    A, B = carima_double_integrator(TE)
    assert A.tolist() == [1.0, -2.0, 1.0]
    assert B.tolist() == pytest.approx([TE ** 2 / 2] * 2, rel=1e-15)
    # exact sampling: A y(t) = B u(t-1) with u = 1 from t = 0 gives y(t) = Te² t²/2
    y = np.zeros(8)
    for t in range(1, 8):
        y[t] = 2 * y[t - 1] - (y[t - 2] if t >= 2 else 0.0) + B[0] + (B[1] if t >= 2 else 0.0)
    np.testing.assert_allclose(y, TE ** 2 * np.arange(8) ** 2 / 2, rtol=1e-12)
    _, Bd = carima_double_integrator(TE, delay=2)
    assert Bd[:2].tolist() == [0.0, 0.0] and len(Bd) == 4
    with pytest.raises(ValueError, match="delay"):
        carima_double_integrator(TE, delay=-1)


@pytest.mark.parametrize("j", [1, 2, 5, 11])
def test_diophantine_identities(j):
    A, B = carima_double_integrator(TE, delay=1)
    At = np.convolve(A, [1, -1])
    E, Fj = diophantine_ef(At, j)
    lhs = np.convolve(E, At)
    lhs[j:j + len(Fj)] += Fj
    assert np.allclose(lhs, np.eye(1, len(lhs))[0], atol=1e-12)
    G, H = diophantine_gh(B, E, j)
    be = np.convolve(B, E)
    rebuilt = np.zeros(max(len(be), j + len(H)))
    rebuilt[:j] = G
    rebuilt[j:j + len(H)] += H
    assert np.allclose(rebuilt[:len(be)], be, atol=1e-18)


def run_both(delay, N1, N2, Nu, lam):
    A, B = carima_double_integrator(TE, delay=delay)
    rst = gpc_rst(A, B, N1, N2, Nu, lam, TE)
    steps = 120
    ref = lambda k: 0.0 if k < 20 else 0.01 * (1 - np.exp(-(k - 20) / 15))   # noqa: E731
    d = np.where(np.arange(steps) >= 70, 2e-4, 0.0)
    # the loop is driven by the RstFilter; the brute force sees the same measurements and
    # must produce the same control at every step
    u_rst, u_bf = [], []
    f = RstFilter(rst, N2)
    f.reset(0.0, 0.0)
    q = v = 0.0
    pending = [0.0] * delay
    bf = BruteForce(A, B, N1, N2, Nu, lam)
    for t in range(steps):
        y = q + d[t]
        u_bf.append(bf.step(y, [ref(t + j) for j in range(1, N2 + 1)]))
        u_rst.append(f.commit(y, ref(t + N2)))
        pending.append(u_rst[-1])
        w = pending.pop(0)
        q, v = q + TE * v + TE ** 2 / 2 * w, v + TE * w
    return np.array(u_rst), np.array(u_bf), rst


class BruteForce:
    """Receding-horizon GPC: predictions by simulating ΔA ŷ = B Δu, least squares with numpy."""

    def __init__(self, A, B, N1, N2, Nu, lam):
        self.At, self.B = np.convolve(A, [1, -1]), np.asarray(B)
        self.N1, self.N2, self.Nu, self.lam = N1, N2, Nu, lam
        self.y_hist = [0.0] * (len(self.At) - 1)
        self.du_hist = [0.0] * len(self.B)
        self.u = 0.0

    def predict(self, x):
        At, B = self.At, self.B
        ys, dus, out = list(self.y_hist), list(self.du_hist), []
        for j in range(1, self.N2 + 1):
            dus = [x[j - 1] if j - 1 < self.Nu else 0.0] + dus        # dus[i] = Δu(t+j-1-i)
            yn = -sum(At[i] * ys[i - 1] for i in range(1, len(At))) + sum(B[i] * dus[i] for i in range(len(B)))
            ys = [yn] + ys
            out.append(yn)
        return np.array(out)

    def step(self, y, r_future):
        self.y_hist = [y] + self.y_hist[:-1]
        free = self.predict(np.zeros(self.Nu))
        G = np.stack([self.predict(np.eye(self.Nu)[i]) - free for i in range(self.Nu)], axis=1)
        rows = slice(self.N1 - 1, self.N2)
        M = np.vstack([G[rows], np.sqrt(self.lam) * np.eye(self.Nu)])
        rhs = np.concatenate([(np.asarray(r_future) - free)[rows], np.zeros(self.Nu)])
        du = np.linalg.lstsq(M, rhs, rcond=None)[0][0]
        self.du_hist = [du] + self.du_hist[:-1]
        self.u += du
        return self.u


@pytest.mark.parametrize("delay, N1, N2, Nu, lam", [
    (0, 1, 10, 1, 1e-9),      # paper tuning
    (0, 1, 10, 3, 1e-8),
    (0, 3, 8, 2, 1e-7),
    (1, 2, 11, 1, 1e-9),      # delay-aware design
])
def test_gpc_matches_brute_force_receding_horizon(delay, N1, N2, Nu, lam):
    u_rst, u_bf, _ = run_both(delay, N1, N2, Nu, lam)
    scale = np.max(np.abs(u_bf))
    assert scale > 1.0                               # the reference change excites the loop
    np.testing.assert_allclose(u_rst, u_bf, rtol=1e-8, atol=1e-8 * scale)


def test_paper_tuning_counts_and_lead():
    A, B = carima_double_integrator(TE)
    g = gpc_rst(A, B, 1, 10, 1, 1e-9, TE)
    assert g.counts == (3, 2, 10) and g.T_lead == 10
    assert sum(g.T) == pytest.approx(sum(g.R), rel=1e-10)       # unit static gain, F_j(1) = 1
    assert is_stable(g, 0) and np.max(np.abs(closed_loop_poles(g))) == pytest.approx(0.8811, abs=1e-3)


def test_delay_aware_gpc_matches_host():
    A, B = carima_double_integrator(TE)
    plain = gpc_rst(A, B, 1, 10, 1, 1e-9, TE)
    A1, B1 = carima_double_integrator(TE, delay=1)
    aware = gpc_rst(A1, B1, 2, 11, 1, 1e-9, TE)
    assert aware.T_lead == 11 and aware.counts == (3, 3, 10)
    m_plain_1 = np.max(np.abs(closed_loop_poles(plain, 1)))
    assert m_plain_1 == pytest.approx(1.009, abs=2e-3) and not is_stable(plain, 1)
    assert is_stable(aware, 1)
    # the delay-aware design recovers the delay-free poles on the delayed loop ...
    assert np.max(np.abs(closed_loop_poles(aware, 1))) == pytest.approx(np.max(np.abs(closed_loop_poles(plain, 0))), abs=1e-6)
    # ... and is unstable without the extra delay
    assert not is_stable(aware, 0) and np.max(np.abs(closed_loop_poles(aware, 0))) > 1.05


def test_larger_lambda_slower_and_smaller_control():
    A, B = carima_double_integrator(TE)
    designs = [gpc_rst(A, B, 1, 10, 1, lam, TE) for lam in (1e-9, 1e-7, 1e-6)]
    mods = [np.max(np.abs(closed_loop_poles(g))) for g in designs]
    first_du = [sum(g.T) for g in designs]          # Δu(t) answer to a unit reference step
    assert mods[0] < mods[2] < 1                    # (not monotone in between: the poles move)
    assert first_du[0] > first_du[1] > first_du[2] > 0


def test_larger_N2_slower_poles():
    A, B = carima_double_integrator(TE)
    mods = [np.max(np.abs(closed_loop_poles(gpc_rst(A, B, 1, n2, 1, 1e-9, TE)))) for n2 in (6, 10, 16)]
    assert mods[0] < mods[1] < mods[2] < 1


@pytest.mark.parametrize("kw, name", [({"N1": 0}, "N1"), ({"N2": 0}, "N2"), ({"Nu": 11}, "Nu"),
                                      ({"lam": -1.0}, "lam")])
def test_bad_tuning(kw, name):
    A, B = carima_double_integrator(TE)
    args = dict(N1=1, N2=10, Nu=1, lam=1e-9)
    args.update(kw)
    with pytest.raises(ValueError, match=name):
        gpc_rst(A, B, Te=TE, **args)
