"""The paper's default designs (CTC, GPC, RGPC) for a loop delay of 0 or 1 sample.

``design("gpc", loop_delay_steps=1)`` returns the delay-aware GPC (model B with one leading
zero, N1 = 2, N2 = 11, so ``T_lead = 11``: an RstFilter needs ``preview_steps >= 11``).
Every design is checked stable on its own delay: closed loop of the RST with the ZOH double
integrator plus ``loop_delay_steps`` extra samples (:class:`UnstableDesignError` otherwise).

Loading path (imported inside FMUs): this module imports only :mod:`.rst`, :mod:`.sampling` and the
standard library at import time; the design machinery (numpy, cvxpy, python-control) is imported
lazily inside :func:`design`.  :func:`load_design` needs nothing more than :mod:`.rst`.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

from .rst import RstController
from .sampling import SAMPLE_TIME

__all__ = ["CONTROLLERS", "LOOP_DELAYS", "DEFAULTS", "design", "default_settings", "load_design"]

CONTROLLERS = ("ctc", "gpc", "rgpc")
LOOP_DELAYS = (0, 1)

_CTC = {"xi": 1.0, "omega_r": 50.0, "N": 30.0, "Te": SAMPLE_TIME}
_GPC = {0: {"N1": 1, "N2": 10, "Nu": 1, "lam": 1e-9, "Te": SAMPLE_TIME},
        1: {"N1": 2, "N2": 11, "Nu": 1, "lam": 1e-9, "Te": SAMPLE_TIME}}
_YOULA = {"deg_N": 4, "D_pole": 0.6, "deg_D": 5, "W": ((1.0, -0.6), (0.4,)), "noise_bound": 4.5,
          "noise_samples": 400, "noise_variance": 1e-9, "noise_seed": 0,
          "yd_upper": ((0.006, 1.0), (0.030, 0.6), (0.090, 0.15), (math.inf, 0.02)),
          "yd_lower": ((0.060, -0.6), (0.090, -0.15), (math.inf, -0.02)),
          "n_freq": 800, "horizon": 0.5, "solver": "CLARABEL"}
# With one sample of loop delay the default template needs |u| >= 8.3 m/s² (measured):
# the delay-aware RGPC uses the smallest round bound above it.
_YOULA_DELAY = {0: {}, 1: {"noise_bound": 9.0}}

def default_settings(controller: str, loop_delay_steps: int = 0) -> dict:
    """Every tuning setting of ``controller`` for ``loop_delay_steps`` (a fresh dict).

    Parameters
    ----------
    controller : str
        ``"ctc"``, ``"gpc"`` or ``"rgpc"``.
    loop_delay_steps : int
        Extra loop delay of the host [samples], 0 or 1.
    """
    _check_choice(controller, loop_delay_steps)
    if controller == "ctc":
        return dict(_CTC)
    settings = dict(_GPC[loop_delay_steps])
    if controller == "rgpc":
        settings.update(_YOULA, **_YOULA_DELAY[loop_delay_steps])
    return settings


def _check_choice(controller, loop_delay_steps) -> None:
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {list(CONTROLLERS)}, got {controller!r}")
    if loop_delay_steps not in LOOP_DELAYS or isinstance(loop_delay_steps, bool):
        raise ValueError(f"loop_delay_steps must be one of {list(LOOP_DELAYS)}, got {loop_delay_steps!r}")


#: Default settings per (controller, loop_delay_steps).
DEFAULTS = {(c, d): default_settings(c, d) for c in CONTROLLERS for d in LOOP_DELAYS}


def _merge(controller: str, loop_delay_steps: int, overrides: dict) -> dict:
    settings = default_settings(controller, loop_delay_steps)
    unknown = sorted(set(overrides) - set(settings))
    if unknown:
        raise ValueError(f"unknown setting(s) {unknown} for {controller!r}; allowed: {sorted(settings)}")
    settings.update(overrides)
    return settings


def _build(controller: str, loop_delay_steps: int, s: dict) -> RstController:
    if controller == "ctc":
        from .ctc import ctc_rst
        return ctc_rst(s["xi"], s["omega_r"], s["N"], s["Te"])
    from .gpc import carima_double_integrator, gpc_rst
    A, B = carima_double_integrator(s["Te"], delay=loop_delay_steps)
    base = gpc_rst(A, B, s["N1"], s["N2"], s["Nu"], s["lam"], s["Te"])
    if controller == "gpc":
        return base
    from .youla import youla_robustify
    youla_keys = set(_YOULA)
    return youla_robustify(base, A, B, **{k: v for k, v in s.items() if k in youla_keys})


def design(controller: str, loop_delay_steps: int = 0, **overrides) -> RstController:
    """Build and check one of the paper's designs.

    Parameters
    ----------
    controller : {"ctc", "gpc", "rgpc"}
    loop_delay_steps : {0, 1}
        Extra loop delay of the host [samples] (1 for a Jacobi co-simulation master).
        CTC is the same design for both delays.
    **overrides
        Any key of :func:`default_settings` (e.g. ``omega_r=60.0``, ``N2=12``, ``noise_bound=6``).

    Returns
    -------
    RstController
        ``design`` holds every setting plus ``loop_delay_steps``.

    Raises
    ------
    ValueError
        Unknown controller, delay or setting.
    UnstableDesignError
        The closed loop on ``loop_delay_steps`` has a pole with ``|z| >= 1``.
    YoulaDesignError
        The RGPC templates are infeasible.
    """
    _check_choice(controller, loop_delay_steps)
    settings = _merge(controller, loop_delay_steps, overrides)
    rst = _build(controller, loop_delay_steps, settings)
    meta = dict(rst.design, controller=controller, loop_delay_steps=int(loop_delay_steps))
    rst = dataclasses.replace(rst, design=meta)
    from .analysis import check_stable
    return check_stable(rst, delay=loop_delay_steps)


def load_design(source) -> RstController:
    """Load an RstController from JSON text, a path to a JSON file, or a dict (no numpy needed).

    Parameters
    ----------
    source : str, pathlib.Path or mapping
        A JSON file of ``orthoglide design --json``, or its content as a dict.
    """
    if isinstance(source, dict):
        return RstController.from_dict(source)
    if isinstance(source, Path) or (isinstance(source, str) and not source.lstrip().startswith("{")):
        return RstController.from_json(Path(source).read_text(encoding="utf-8"))
    return RstController.from_json(source)
