"""The Youla templates of Fig. 9 and the responses drawn on them."""

import math

import numpy as np
import pytest

from loop_simulation import simulate_loop
from orthoglide_control.templates import (INSIDE_TOLERANCE, check_templates, templates_of, ub_noise_response,
                                          yd_step_response)


@pytest.fixture(scope="module")
def templates(default_designs):
    return templates_of(default_designs[("rgpc", 0)])


def test_templates_are_the_recorded_design_settings(default_designs, templates):
    d = default_designs[("rgpc", 0)].design
    assert templates.noise_bound == d["noise_bound"] == 4.5
    assert len(templates.noise) == d["noise_samples"]
    assert np.std(templates.noise) == pytest.approx(math.sqrt(d["noise_variance"]), rel=0.1)
    assert templates.t[-1] == pytest.approx(d["horizon"] - templates.Te)
    first = templates.t < d["yd_upper"][0][0]
    assert np.all(templates.yd_upper[first] == d["yd_upper"][0][1])
    assert templates.yd_upper[-1] == 0.02 and templates.yd_lower[-1] == -0.02


def test_responses_match_the_run_time_rst_filter(default_designs, templates):
    for c in ("gpc", "rgpc"):
        rst = default_designs[(c, 0)]
        steps = len(templates.t)
        y, _ = simulate_loop(rst, steps, out_dist=np.ones(steps))
        np.testing.assert_allclose(yd_step_response(rst, templates.t), y, atol=1e-9)
        _, u = simulate_loop(rst, len(templates.noise), noise=templates.noise)
        np.testing.assert_allclose(ub_noise_response(rst, templates.t_noise, templates.noise), u,
                                   atol=1e-9 * np.max(np.abs(u)))


def test_rgpc_stays_inside_both_templates_and_gpc_does_not_meet_the_noise_bound(default_designs, templates):
    rgpc = {c.template: c for c in check_templates(default_designs[("rgpc", 0)], templates)}
    gpc = {c.template: c for c in check_templates(default_designs[("gpc", 0)], templates)}
    assert rgpc["y/d"].inside and rgpc["u/b"].inside
    assert rgpc["u/b"].peak == pytest.approx(4.5, rel=1e-4)  # the optimum sits on the noise bound
    assert not gpc["u/b"].inside and gpc["u/b"].peak > 10 * 4.5
    assert gpc["u/b"].largest_excess == pytest.approx(gpc["u/b"].peak - 4.5)
    assert "leaves its template" in gpc["u/b"].sentence() and "stays inside" in rgpc["y/d"].sentence()


def test_an_excess_above_the_tolerance_is_outside(default_designs, templates):
    rgpc = default_designs[("rgpc", 0)]
    tight = templates.__class__(**{**templates.__dict__, "noise_bound": 4.5 * (1 - 10 * INSIDE_TOLERANCE)})
    check = {c.template: c for c in check_templates(rgpc, tight)}["u/b"]
    assert not check.inside and check.largest_excess > 0 and math.isfinite(check.excess_time)


def test_a_design_without_templates_is_refused(default_designs):
    with pytest.raises(ValueError, match="records no Youla template: missing"):
        templates_of(default_designs[("gpc", 0)])
