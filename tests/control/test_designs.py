import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from orthoglide_control.analysis import closed_loop_poles, is_stable
from orthoglide_control.designs import DEFAULTS, design, load_design

SRC = Path(__file__).resolve().parents[2] / "src"


@pytest.mark.parametrize("controller, delay, counts, lead", [
    ("ctc", 0, (3, 2, 3), 0), ("ctc", 1, (3, 2, 3), 0),
    ("gpc", 0, (3, 2, 10), 10), ("gpc", 1, (3, 3, 10), 11),
    ("rgpc", 0, (8, 7, 15), 10), ("rgpc", 1, (8, 8, 15), 11),
])
def test_default_designs(default_designs, controller, delay, counts, lead):
    rst = default_designs[(controller, delay)]
    assert rst.counts == counts and rst.T_lead == lead
    assert rst.design["controller"] == controller and rst.design["loop_delay_steps"] == delay
    assert is_stable(rst, delay)


def test_ctc_same_for_both_delays(default_designs):
    assert default_designs[("ctc", 0)].R == default_designs[("ctc", 1)].R
    assert is_stable(default_designs[("ctc", 0)], 1)


def test_rgpc_tolerates_extra_delay_gpc_does_not(default_designs):
    assert not is_stable(default_designs[("gpc", 0)], 1)
    assert np.max(np.abs(closed_loop_poles(default_designs[("rgpc", 0)], 1))) < 0.92


def test_overrides_and_trends():
    slow, fast = design("ctc", omega_r=30.0), design("ctc", omega_r=70.0)
    assert np.max(np.abs(closed_loop_poles(fast))) < np.max(np.abs(closed_loop_poles(slow)))
    assert design("gpc", N2=14).T_lead == 14
    assert DEFAULTS[("gpc", 1)]["N1"] == 2


@pytest.mark.parametrize("args, kw, word", [
    (("pid",), {}, "controller must be one of"), (("gpc", 2), {}, "loop_delay_steps must be one of"),
    (("ctc",), {"N2": 3}, "unknown setting"), (("gpc",), {"noise_bound": 3}, "unknown setting"),
])
def test_bad_choices(args, kw, word):
    with pytest.raises(ValueError, match=word):
        design(*args, **kw)


def test_unstable_override_is_refused():
    from orthoglide_control.analysis import UnstableDesignError
    with pytest.raises(UnstableDesignError, match="unstable"):
        design("gpc", lam=1e-5)          # Nu = 1 with heavy weighting: pole at |z| = 1.026


def test_load_design_round_trip(tmp_path, default_designs):
    rst = default_designs[("rgpc", 0)]
    path = tmp_path / "rgpc.json"
    path.write_text(rst.to_json())
    assert load_design(path) == rst and load_design(str(path)) == rst
    assert load_design(rst.to_json()) == rst and load_design(rst.to_dict()) == rst


def test_loading_path_is_light():
    code = ("import sys; import orthoglide_control.designs as d; import orthoglide_control.rst;"
            "print(sorted(m for m in ('numpy', 'cvxpy', 'control', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env={"PYTHONPATH": str(SRC)})
    assert out.stdout.strip() == "[]"
