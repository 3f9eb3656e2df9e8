"""Two-degree-of-freedom RST controller: data, serialisation and run-time filter.

The outer loop of every controller of the paper (CTC eq. 5, GPC eq. 8, robustified
GPC eq. 9) is the RST law on one decoupled double-integrator axis::

    S(z⁻¹) Δ u(t) = -R(z⁻¹) y(t) + T(z) r(t),     Δ = 1 - z⁻¹

with ``u`` the outer-loop output ``w`` [m/s²] (acceleration command of eq. 2), ``y`` the
measured joint position [m] and ``r`` the reference joint position [m].  Polynomials are
stored in ascending powers of z⁻¹; ``S`` is the paper's S' (the integrator Δ is *not*
included) and ``T(z) = z^T_lead Σ_i T[i] z⁻ⁱ`` may be anticipative (GPC: T_lead = N2).

This module is imported inside the controller FMUs at run time: it depends on the
standard library only (numpy is deliberately not used on the per-sample path).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

from .sampling import SAMPLE_TIME

__all__ = ["RstController", "RstFilter", "MAX_COEFFICIENTS"]

#: Most coefficients an R, S or T polynomial may have: the native controller FMUs hold the law in
#: fixed-size arrays (``RST_MAX_COEFFS`` in native/controller/rst.h, checked equal by a test), so both
#: flavours accept the same designs. Every design ``orthoglide design`` can make fits (N2 <= 100,
#: deg D <= 24, deg N <= 100).
MAX_COEFFICIENTS = 128


def _coefficients(name: str, values: Sequence[float]) -> tuple[float, ...]:
    """Return ``values`` as a non-empty tuple of finite floats or raise ValueError."""
    try:
        coeffs = tuple(float(v) for v in values)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a sequence of real numbers, got {values!r}") from exc
    if not coeffs:
        raise ValueError(f"{name} must have at least one coefficient, got an empty sequence")
    if len(coeffs) > MAX_COEFFICIENTS:
        raise ValueError(f"{name} has more than {MAX_COEFFICIENTS} coefficients, the most the controller FMUs accept")
    for i, c in enumerate(coeffs):
        if not math.isfinite(c):
            raise ValueError(f"{name}[{i}] must be finite, got {c!r}")
    return coeffs


@dataclass(frozen=True)
class RstController:
    """Discrete RST controller ``S Δu = -R y + T r`` for one axis.

    Parameters
    ----------
    R : tuple of float
        Feedback polynomial R(z⁻¹), ascending powers of z⁻¹ [m/s² per m].
    S : tuple of float
        S'(z⁻¹) without the integrator Δ, ascending powers of z⁻¹ [1]; ``S[0] != 0``.
    T : tuple of float
        Reference polynomial: ``T(z) = z^T_lead Σ_i T[i] z⁻ⁱ`` [m/s² per m].
    T_lead : int
        Anticipation of T in samples (``>= 0``); the law uses ``r(t+T_lead-i)``.
    Te : float
        Sample period [s], ``> 0``.
    design : dict
        Name of the method (key ``"controller"``) and every design setting;
        must be JSON-serialisable (strict JSON: no NaN / infinity).

    Examples
    --------
    >>> c = RstController(R=(2.0, -1.0), S=(1.0,), T=(1.0,), T_lead=0, Te=0.01)
    >>> c.counts
    (2, 1, 1)
    """

    R: tuple[float, ...]
    S: tuple[float, ...]
    T: tuple[float, ...]
    T_lead: int = 0
    Te: float = SAMPLE_TIME
    design: dict = field(default_factory=dict, hash=False)

    def __post_init__(self) -> None:
        for name in ("R", "S", "T"):
            object.__setattr__(self, name, _coefficients(name, getattr(self, name)))
        if self.S[0] == 0.0:
            raise ValueError("S[0] must be non-zero (the law divides by it), got 0.0")
        self._check_scalars()
        object.__setattr__(self, "design", dict(self.design))
        try:
            json.dumps(self.design, allow_nan=False)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"design must be JSON-serialisable (no NaN/inf), got {self.design!r}") from exc

    def _check_scalars(self) -> None:
        if isinstance(self.T_lead, bool) or int(self.T_lead) != self.T_lead or self.T_lead < 0:
            raise ValueError(f"T_lead must be an integer >= 0, got {self.T_lead!r}")
        object.__setattr__(self, "T_lead", int(self.T_lead))
        te = float(self.Te)
        if not (math.isfinite(te) and te > 0.0):
            raise ValueError(f"Te must be a finite sample period > 0 s, got {self.Te!r}")
        object.__setattr__(self, "Te", te)

    @property
    def counts(self) -> tuple[int, int, int]:
        """Coefficient counts ``(len R, len S, len T)`` (the paper's "orders")."""
        return (len(self.R), len(self.S), len(self.T))

    @property
    def name(self) -> str:
        """Design method name (``design["controller"]``, ``"rst"`` if absent)."""
        return str(self.design.get("controller", "rst"))

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with keys controller, R, S, T, T_lead, Te, counts, design."""
        return {
            "controller": self.name,
            "R": list(self.R),
            "S": list(self.S),
            "T": list(self.T),
            "T_lead": self.T_lead,
            "Te": self.Te,
            "counts": list(self.counts),
            "design": dict(self.design),
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "RstController":
        """Inverse of :meth:`to_dict` (``counts`` is checked when present).

        Parameters
        ----------
        data : mapping
            The form of :meth:`to_dict` (R, S, T, T_lead, Te, design).
        """
        for key in ("R", "S", "T", "Te"):
            if key not in data:
                raise ValueError(f"RST data lacks key {key!r}; keys present: {sorted(data)}")
        design = dict(data.get("design", {}))
        if "controller" in data:
            design.setdefault("controller", data["controller"])
        rst = cls(R=tuple(data["R"]), S=tuple(data["S"]), T=tuple(data["T"]),
                  T_lead=data.get("T_lead", 0), Te=data["Te"], design=design)
        if "counts" in data and tuple(data["counts"]) != rst.counts:
            raise ValueError(f"counts {tuple(data['counts'])} disagree with coefficients {rst.counts}")
        return rst

    def to_json(self, indent: int | None = 2) -> str:
        """JSON text; floats are written with ``repr`` precision (exact round trip).

        Parameters
        ----------
        indent : int or None
            JSON indentation (None: one line).
        """
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False)

    @classmethod
    def from_json(cls, text: str) -> "RstController":
        """Inverse of :meth:`to_json`.

        Parameters
        ----------
        text : str
            JSON of :meth:`to_json`.
        """
        return cls.from_dict(json.loads(text))


class RstFilter:
    """Run-time RST law on one axis (plain Python floats; no numpy).

    At each sample t the caller supplies the measurement ``y(t)`` [m] and the newest
    previewed reference ``r(t+P)`` [m], ``P = preview_steps``.  :meth:`output` is a pure
    function of the committed history and these inputs; :meth:`commit` advances one
    sample with the same inputs.  The law (``u`` in m/s²)::

        Δu(t) = (-Σ R[i] y(t-i) + Σ T[i] r(t+T_lead-i) - Σ_{i≥1} S[i] Δu(t-i)) / S[0]
        u(t)  = u(t-1) + Δu(t)

    Parameters
    ----------
    controller : RstController
        The polynomials.
    preview_steps : int
        Reference preview P in samples; must satisfy ``controller.T_lead <= P``
        (GPC with N2 = 10 needs P >= 10, the delay-aware GPC with N2 = 11 needs P >= 11).

    Examples
    --------
    >>> f = RstFilter(RstController(R=(1.0,), S=(1.0,), T=(1.0,), Te=0.01), 0)
    >>> f.reset(0.0, 0.0); f.output(0.0, 1.0)
    1.0
    """

    def __init__(self, controller: RstController, preview_steps: int) -> None:
        if isinstance(preview_steps, bool) or int(preview_steps) != preview_steps or preview_steps < 0:
            raise ValueError(f"preview_steps must be an integer >= 0, got {preview_steps!r}")
        preview_steps = int(preview_steps)
        if controller.T_lead > preview_steps:
            raise ValueError(
                f"controller T_lead={controller.T_lead} needs preview_steps >= {controller.T_lead}, "
                f"got preview_steps={preview_steps}")
        self.controller = controller
        self.preview_steps = preview_steps
        self._r0, self._r1 = controller.R[0], list(controller.R[1:])
        self._s0, self._s1 = controller.S[0], list(controller.S[1:])
        self._t = list(controller.T)
        # r(t+T_lead-i) sits at index (P - T_lead + i) of [r(t+P), r(t+P-1), ...]
        self._t_offset = preview_steps - controller.T_lead
        self._n_ref = self._t_offset + len(self._t)
        self.reset(0.0, 0.0)

    def reset(self, y0: float, r0: float) -> None:
        """Fill every history slot with rest values: y = y0 [m], r = r0 [m], Δu = u = 0.

        Parameters
        ----------
        y0 : float
            Output held before the start [m].
        r0 : float
            Reference held before the start [m].
        """
        self._y_hist = [float(y0)] * len(self._r1)      # y(t-1), y(t-2), ...
        self._du_hist = [0.0] * len(self._s1)            # Δu(t-1), Δu(t-2), ...
        self._r_hist = [float(r0)] * (self._n_ref - 1)   # r(t+P-1), r(t+P-2), ...
        self._u = 0.0
        self._last = None

    def _delta_u(self, y: float, r_newest: float) -> float:
        acc = -self._r0 * y
        for c, v in zip(self._r1, self._y_hist):
            acc -= c * v
        refs = [r_newest] + self._r_hist
        off = self._t_offset
        for i, c in enumerate(self._t):
            acc += c * refs[off + i]
        for c, v in zip(self._s1, self._du_hist):
            acc -= c * v
        return acc / self._s0

    def output(self, y: float, r_newest: float) -> float:
        """u(t) [m/s²] for y(t) [m] and r(t+P) [m]; does not change the state.

        Parameters
        ----------
        y : float
            Measured output y(t) [m].
        r_newest : float
            Newest reference r(t + T_lead) [m].
        """
        du = self._delta_u(y, r_newest)
        self._last = (y, r_newest, du)  # commit() with the same inputs reuses it
        return self._u + du

    def commit(self, y: float, r_newest: float) -> float:
        """Advance one sample with y(t), r(t+P); returns the committed u(t) [m/s²].

        Parameters
        ----------
        y : float
            Measured output y(t) [m].
        r_newest : float
            Newest reference r(t + T_lead) [m].
        """
        last = self._last
        du = last[2] if last is not None and last[0] == y and last[1] == r_newest else self._delta_u(y, r_newest)
        self._last = None
        self._u += du
        if self._y_hist:
            self._y_hist.pop()
            self._y_hist.insert(0, float(y))
        if self._du_hist:
            self._du_hist.pop()
            self._du_hist.insert(0, du)
        if self._r_hist:
            self._r_hist.pop()
            self._r_hist.insert(0, float(r_newest))
        return self._u

    @property
    def u(self) -> float:
        """Last committed control u(t-1) [m/s²]."""
        return self._u

    def get_state(self) -> tuple[tuple[float, ...], tuple[float, ...], tuple[float, ...], float]:
        """The histories y(t-1).. [m], Δu(t-1).. [m/s²], r(t+P-1).. [m] and u(t-1) [m/s²]."""
        return tuple(self._y_hist), tuple(self._du_hist), tuple(self._r_hist), self._u

    def set_state(self, y_hist, du_hist, r_hist, u: float) -> None:
        """Continue from a state of :meth:`get_state`; ValueError if a length is not this law's.

        Parameters
        ----------
        y_hist : sequence of float
            y(t-1), y(t-2), ... [m].
        du_hist : sequence of float
            Δu(t-1), ... [m/s²].
        r_hist : sequence of float
            r(t+P-1), r(t+P-2), ... [m].
        u : float
            u(t-1) [m/s²].
        """
        for name, new, old in (("y_hist", y_hist, self._y_hist), ("du_hist", du_hist, self._du_hist),
                               ("r_hist", r_hist, self._r_hist)):
            if len(new) != len(old):
                raise ValueError(f"{name} has {len(new)} values, the law has {len(old)}")
        self._y_hist, self._du_hist = [float(v) for v in y_hist], [float(v) for v in du_hist]
        self._r_hist, self._u, self._last = [float(v) for v in r_hist], float(u), None
