"""The closed loop of an RST law on the exact ZOH double integrator, for the control tests (a
module of its own: `from conftest import` would pick whichever conftest.py pytest imported first)."""

import numpy as np

from orthoglide_control.rst import RstFilter

TE = 2.5e-3


def simulate_loop(rst, steps, ref=None, out_dist=None, noise=None, in_dist=None, delay=0, preview=None):
    """Closed loop of ``rst`` (RstFilter) with the exact ZOH double integrator.

    ``ref(k)`` reference [m]; ``out_dist``/``noise``/``in_dist`` arrays over the steps: output
    disturbance d [m] (added to y), measurement noise b [m], input disturbance on w [m/s²];
    ``delay`` extra samples between controller output and plant input.
    Returns (y, u) arrays (y includes d, u is the controller output).
    """
    P = rst.T_lead if preview is None else preview
    ref = ref or (lambda k: 0.0)
    zeros = np.zeros(steps)
    d = zeros if out_dist is None else out_dist
    b = zeros if noise is None else noise
    w_d = zeros if in_dist is None else in_dist
    f = RstFilter(rst, P)
    f.reset(0.0, ref(0))
    q = v = 0.0
    pending = [0.0] * delay
    y_out, u_out = np.zeros(steps), np.zeros(steps)
    for k in range(steps):
        y = q + d[k]
        u = f.commit(y + b[k], ref(k + P))
        y_out[k], u_out[k] = y, u
        pending.append(u)
        w = pending.pop(0) + w_d[k]
        q, v = q + TE * v + TE ** 2 / 2 * w, v + TE * w
    return y_out, u_out
