import ast
import json
import math
from pathlib import Path

import numpy as np
import pytest

from orthoglide_control.rst import RstController, RstFilter


def make(**kw):
    base = dict(R=(3.0, -2.5, 0.7), S=(1.0, 0.3), T=(0.4, 0.5, 0.3, 0.2), T_lead=2, Te=0.01,
                design={"controller": "test", "x": 1.5})
    base.update(kw)
    return RstController(**base)


@pytest.mark.parametrize("kw, word", [
    ({"R": ()}, "R must have at least one"),
    ({"S": (1.0, float("nan"))}, "S[1] must be finite"),
    ({"T": (float("inf"),)}, "T[0] must be finite"),
    ({"S": (0.0, 1.0)}, "S[0] must be non-zero"),
    ({"Te": 0.0}, "Te must be"),
    ({"Te": float("nan")}, "Te must be"),
    ({"T_lead": -1}, "T_lead must be an integer >= 0"),
    ({"T_lead": 1.5}, "T_lead must be an integer >= 0"),
    ({"design": {"x": float("inf")}}, "JSON-serialisable"),
    ({"R": ("a",)}, "R must be a sequence"),
])
def test_validation_messages(kw, word):
    with pytest.raises(ValueError) as exc:
        make(**kw)
    assert word in str(exc.value)


def test_counts_and_types():
    c = make(R=[1, 2], S=np.array([2.0]))
    assert c.counts == (2, 1, 4)
    assert isinstance(c.R, tuple) and all(type(x) is float for x in c.R + c.S)


def test_json_round_trip_exact():
    c = make(R=(1 / 3, math.pi * 1e5, -2.0 ** -40))
    data = json.loads(c.to_json())
    assert set(data) >= {"controller", "R", "S", "T", "T_lead", "Te", "counts", "design"}
    assert data["controller"] == "test" and data["counts"] == [3, 2, 4]
    back = RstController.from_json(c.to_json())
    assert back == c and back.R == c.R
    assert RstController.from_dict(c.to_dict()) == c


def test_from_dict_rejects_inconsistent_counts():
    d = make().to_dict()
    d["counts"] = [9, 9, 9]
    with pytest.raises(ValueError, match="counts"):
        RstController.from_dict(d)
    del d["R"]
    with pytest.raises(ValueError, match="'R'"):
        RstController.from_dict(d)


def test_filter_requires_enough_preview():
    with pytest.raises(ValueError) as exc:
        RstFilter(make(T_lead=5), 4)
    assert "T_lead=5" in str(exc.value) and "preview_steps=4" in str(exc.value)
    with pytest.raises(ValueError, match="preview_steps"):
        RstFilter(make(), -1)


def direct_law(c, y, r_future, P):
    """Vectorised reference implementation; r_future[t] = r(t + P), r(k<0) = r(0)."""
    n = len(y)
    r = lambda k: r_future[k - P] if k - P >= 0 else r_future[0]   # noqa: E731
    yy = lambda k: y[k] if k >= 0 else y[0]                         # noqa: E731
    du, u = np.zeros(n), np.zeros(n)
    for t in range(n):
        acc = -sum(R * yy(t - i) for i, R in enumerate(c.R))
        acc += sum(T * r(t + c.T_lead - i) for i, T in enumerate(c.T))
        acc -= sum(S * du[t - i] for i, S in enumerate(c.S) if i >= 1 and t - i >= 0)
        du[t] = acc / c.S[0]
        u[t] = (u[t - 1] if t else 0.0) + du[t]
    return u


@pytest.mark.parametrize("P", [2, 3, 7])
def test_filter_matches_difference_equation(P):
    c = make()
    rng = np.random.default_rng(1)
    y = rng.standard_normal(40)
    rf = rng.standard_normal(40)
    f = RstFilter(c, P)
    f.reset(y[0], rf[0])
    u = [f.commit(y[t], rf[t]) for t in range(40)]
    # histories before t=0 hold y(0) and r(P) (rest values); the reference does the same
    np.testing.assert_allclose(u, direct_law(c, y, rf, P), rtol=1e-12, atol=1e-12)


def test_output_is_pure():
    f = RstFilter(make(), 3)
    f.reset(0.2, 0.1)
    f.commit(0.25, 0.3)
    before = (list(f._y_hist), list(f._du_hist), list(f._r_hist), f.u)
    a, b = f.output(0.3, 0.4), f.output(0.3, 0.4)
    assert a == b
    assert (list(f._y_hist), list(f._du_hist), list(f._r_hist), f.u) == before
    assert f.commit(0.3, 0.4) == a


def test_reset_at_rest_gives_zero(default_designs):
    for rst in default_designs.values():
        f = RstFilter(rst, 11)
        f.reset(0.31058, 0.31058)
        for _ in range(5):
            assert abs(f.commit(0.31058, 0.31058)) < 1e-6 * max(abs(c) for c in rst.R)


def _imported_names(module: str) -> set[str]:
    """Top-level names of the imports of ``src/orthoglide_control/<module>.py``, relative ones as ``.name``."""
    source = Path(__file__).resolve().parents[2].joinpath(f"src/orthoglide_control/{module}.py").read_text()
    tree = ast.parse(source)
    names = {a.name.split(".")[0] for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {("." if n.level else "") + n.module.split(".")[0]
              for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module}
    return names


def test_rst_module_imports_only_stdlib():
    # the controller FMUs run rst.py with the standard library only; its one sibling, sampling.py
    # (the sample time Te), imports nothing
    assert _imported_names("rst") <= {"__future__", "json", "math", "dataclasses", "typing", ".sampling"}
    assert _imported_names("sampling") <= {"__future__"}
