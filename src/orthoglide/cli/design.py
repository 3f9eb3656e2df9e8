"""``design`` sub-command: build, check and print/export an RST design.

Register it in a parent parser with :func:`add_design_parser`; the handler is :func:`run_design`
(stored as ``args.func``)::

    orthoglide design rgpc --loop-delay-steps 0 --noise-bound 6 --json --out rgpc.json
"""

from __future__ import annotations

import argparse
import math
import sys

from orthoglide_control.sampling import PREVIEW_STEPS_RANGE, SAMPLE_TIME, SAMPLE_TIME_RANGE

from .argtypes import compact, integer, number

__all__ = ["add_design_parser", "run_design", "parse_envelope", "parse_coefficients"]

_DEF = {  # defaults for help texts (delay 0); the library's DEFAULTS are authoritative
    "xi": 1.0, "omega_r": 50.0, "N": 30.0, "N1": 1, "N2": 10, "Nu": 1, "lam": 1e-9, "deg_N": 4,
    "deg_D": 5, "D_pole": 0.6, "noise_bound": 4.5, "Te": SAMPLE_TIME}


_pole = number("--D-pole", low=-1.0, strict=True, high=1.0, open_high=True)  # a stable pole, in (-1, 1)


def parse_envelope(text: str) -> tuple:
    """Parse ``"t:v,t:v,..."`` (t [s] or ``inf``) into ((t_end, value), ...)."""
    try:
        pairs = tuple((float(t), float(v)) for t, v in (item.split(":") for item in text.split(",")))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected 't:v,t:v,...' with the last t = inf, got {text!r}") from None
    if not pairs or not math.isinf(pairs[-1][0]):
        raise argparse.ArgumentTypeError(f"the last segment must end at t = inf, got {text!r}")
    return pairs


def parse_coefficients(text: str) -> tuple:
    """Parse ``"c0,c1,..."`` (ascending powers of z⁻¹)."""
    try:
        coeffs = tuple(float(c) for c in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(c) for c in coeffs) or coeffs[0] == 0:
        raise argparse.ArgumentTypeError(f"expected finite coefficients with a non-zero first one, got {text!r}")
    return coeffs


_MAX_HORIZON = PREVIEW_STEPS_RANGE[1]  # [samples]: the largest preview_steps the controller FMUs accept


def add_design_parser(subparsers) -> argparse.ArgumentParser:
    """Register the ``design`` sub-command on an argparse ``subparsers`` object."""
    p = subparsers.add_parser("design", help="design an RST outer loop (CTC, GPC, RGPC) and check it",
                              description="Design an RST outer loop (CTC, GPC or RGPC, the paper's tuning unless an "
                              "option changes it), check its stability on the linear model and print it, or "
                              "write it as JSON for a controller FMU's rst_file; without tuning options, the "
                              "committed built-in design.")
    p.add_argument("controller", nargs="?", choices=("ctc", "gpc", "rgpc"),
                   help="design method; without tuning options the committed built-in design is shown")
    p.add_argument("--update-builtins", action="store_true",
                   help="re-solve the six built-in designs (every controller, both delays), print how each "
                        "coefficient, pole and margin moved, and write them (make designs; on purpose only)")
    p.add_argument("--loop-delay-steps", type=int, choices=(0, 1), default=0,
                   help="extra loop delay of the host [samples] (1 for a Jacobi master); default 0")
    p.add_argument("--json", action="store_true", help="write the design as JSON instead of a summary")
    p.add_argument("--out", metavar="FILE", help="write the output to FILE instead of stdout")
    g = p.add_argument_group("tuning (defaults: the paper's)")
    low, high = SAMPLE_TIME_RANGE  # the controller FMUs' sample_time range
    g.add_argument("--Te", type=number("--Te", "s", low=low, high=high),
                   help=f"sample period [s], in [{compact(low)}, {compact(high)}]; default {_DEF['Te']}")
    g.add_argument("--xi", type=number("--xi", low=0.0, strict=True), help=f"CTC damping ratio ξ [-]; default {_DEF['xi']}")
    g.add_argument("--omega-r", type=number("--omega-r", low=0.0, strict=True), help=f"CTC pulsation ω_r [rad/s]; default {_DEF['omega_r']}")
    g.add_argument("--derivative-filter-n", type=number("--derivative-filter-n", low=0.0, strict=True),
                   help=f"CTC derivative filter constant N [-]; default {_DEF['N']}")
    # N2 is the design's reference anticipation T_lead: at most the controller FMUs' preview_steps (100)
    g.add_argument("--N1", type=integer("--N1", 1, _MAX_HORIZON),
                   help=f"GPC first prediction step [samples], <= {_MAX_HORIZON}; default 1 (2 with delay 1)")
    g.add_argument("--N2", type=integer("--N2", 1, _MAX_HORIZON),
                   help=f"GPC last prediction step [samples], <= {_MAX_HORIZON}; default 10 (11 with delay 1)")
    g.add_argument("--Nu", type=integer("--Nu", 1, _MAX_HORIZON),
                   help=f"GPC control horizon [samples], <= {_MAX_HORIZON}; default {_DEF['Nu']}")
    g.add_argument("--lam", type=number("--lam", low=0.0), help=f"GPC control weighting λ [m²/(m/s²)²]; default {_DEF['lam']}")
    g.add_argument("--deg-N", type=integer("--deg-N", 0, 100), help=f"RGPC degree of the Youla numerator N; default {_DEF['deg_N']}")
    g.add_argument("--deg-D", type=integer("--deg-D", 0, 24), help=f"RGPC degree of the fixed denominator D; default {_DEF['deg_D']}")
    g.add_argument("--D-pole", type=_pole, help=f"RGPC pole of D = (1 - p z⁻¹)^deg_D [-], in (-1, 1); default {_DEF['D_pole']}")
    g.add_argument("--noise-bound", type=number("--noise-bound", low=0.0, strict=True),
                   help="RGPC bound on |u| for the u/b noise response [m/s²]; default 4.5 (9.0 with delay 1)")
    g.add_argument("--yd-upper", type=parse_envelope,
                   help="RGPC upper y/d step envelope 't:v,...' (t [s], v [-], last t inf); "
                        "default 0.006:1,0.03:0.6,0.09:0.15,inf:0.02")
    g.add_argument("--yd-lower", type=parse_envelope,
                   help="RGPC lower y/d step envelope; default 0.06:-0.6,0.09:-0.15,inf:-0.02")
    g.add_argument("--weight-num", type=parse_coefficients, help="RGPC weight W numerator (z⁻¹); default 1,-0.6")
    g.add_argument("--weight-den", type=parse_coefficients, help="RGPC weight W denominator (z⁻¹); default 0.4")
    p.set_defaults(func=run_design)
    return p


_OPTION_KEYS = {"Te": "Te", "xi": "xi", "omega_r": "omega_r", "derivative_filter_n": "N", "N1": "N1",
                "N2": "N2", "Nu": "Nu", "lam": "lam", "deg_N": "deg_N", "deg_D": "deg_D",
                "D_pole": "D_pole", "noise_bound": "noise_bound", "yd_upper": "yd_upper",
                "yd_lower": "yd_lower"}


def _overrides(args) -> dict:
    from orthoglide_control.designs import default_settings
    allowed = default_settings(args.controller, args.loop_delay_steps)
    out = {}
    for opt, key in _OPTION_KEYS.items():
        value = getattr(args, opt, None)
        if value is not None:
            if key not in allowed:
                raise ValueError(f"--{opt.replace('_', '-')} does not apply to {args.controller!r}")
            out[key] = value
    if args.weight_num is not None or args.weight_den is not None:
        if "W" not in allowed:
            raise ValueError(f"--weight-num/--weight-den do not apply to {args.controller!r}")
        num, den = allowed["W"]
        out["W"] = (args.weight_num or num, args.weight_den or den)
    return out


def _summary(rst, ana) -> str:
    lines = [f"controller: {rst.name}  (loop_delay_steps = {ana.delay}, Te = {rst.Te!r} s)",
             f"counts (R, S, T): {rst.counts}   T_lead = {rst.T_lead} samples"]
    for name in ("R", "S", "T"):
        lines.append(f"{name} = [" + ", ".join(repr(c) for c in getattr(rst, name)) + "]")
    lines.append("closed-loop poles (z, |z|):")
    lines += [f"  {float(p.real)!r} {float(p.imag):+.17g}j   |z| = {float(abs(p))!r}" for p in ana.poles]
    m = ana.margins
    lines += [f"gain margin: {m['gain_margin']:.4g} ({m['gain_margin_db']:.3f} dB) at {m['phase_crossover_rad_s']:.4g} rad/s",
              f"phase margin: {m['phase_margin_deg']:.3f} deg at {m['gain_crossover_rad_s']:.4g} rad/s",
              f"sensitivity peak max|y/d|: {ana.sensitivity_peak:.4g}",
              f"|u/b| at Nyquist: {ana.noise_to_control_nyquist:.4g} (m/s²)/m; max {ana.noise_to_control_peak:.4g}"]
    if "gamma" in rst.design:
        lines.append(f"gamma = min ||P W||inf: {rst.design['gamma']!r}")
    return "\n".join(lines) + "\n"


def _update_builtins(args) -> int:
    from orthoglide_control.builtin_solve import update_builtins

    tuning = [opt for opt in (*_OPTION_KEYS, "weight_num", "weight_den") if getattr(args, opt, None) is not None]
    if args.controller is not None or tuning or args.json or args.out:
        print("design: error: --update-builtins takes no controller, tuning option, --json or --out "
              "(it re-solves all six built-in designs)", file=sys.stderr)
        return 2
    update_builtins()
    return 0


def _design(args):
    """The committed built-in design without tuning options, else a design solved now."""
    from orthoglide_control.builtin import builtin_design
    from orthoglide_control.designs import design

    overrides = _overrides(args)
    if overrides:
        return design(args.controller, args.loop_delay_steps, **overrides)
    return builtin_design(args.controller, args.loop_delay_steps)


def run_design(args) -> int:
    """Build the design selected by ``args``, print a summary or JSON; returns an exit code."""
    from orthoglide_control.analysis import UnstableDesignError, analyse
    from orthoglide_control.youla import YoulaDesignError
    if args.update_builtins:
        return _update_builtins(args)
    if args.controller is None:
        print("design: error: the controller (ctc, gpc or rgpc) is required, unless --update-builtins",
              file=sys.stderr)
        return 2
    try:
        rst = _design(args)
    except (UnstableDesignError, YoulaDesignError) as exc:  # the settings are valid, the design is not
        print(f"design {args.controller}: error: {exc}", file=sys.stderr)
        return 1
    except ValueError as exc:  # settings that do not fit together (e.g. N2 < N1): a usage error
        print(f"design {args.controller}: error: {exc}", file=sys.stderr)
        return 2
    if args.json:
        from ..api.tools import design_json

        text = design_json(rst, args.loop_delay_steps)
    else:
        text = _summary(rst, analyse(rst, delay=args.loop_delay_steps))
    if args.out:
        with open(args.out, "w", encoding="utf-8") as fh:
            fh.write(text)
    else:
        sys.stdout.write(text)
    return 0
