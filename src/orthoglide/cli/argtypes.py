"""argparse value types shared by every ``orthoglide`` sub-command: each rejects a bad value with
a message naming the option, the value and the allowed range (argparse then exits with code 2)."""

from __future__ import annotations

import argparse
import math
from typing import Callable

__all__ = ["number", "integer", "compact"]


def number(name: str, unit: str = "", low: float | None = None, strict: bool = False,
           high: float | None = None, open_high: bool = False) -> Callable[[str], float]:
    """A finite float, optionally ``> low`` (``strict``) or ``>= low``, and ``<= high`` (``< high``)."""
    bounds = []
    if low is not None:
        bounds.append(f"{'>' if strict else '>='} {low:g}")
    if high is not None:
        bounds.append(f"{'<' if open_high else '<='} {high:g}")
    wanted = "a finite number" + (" " + " and ".join(bounds) if bounds else "") + (f" [{unit}]" if unit else "")

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r} is not a number; expected {wanted}") from None
        ok = math.isfinite(value)
        if ok and low is not None:
            ok = value > low if strict else value >= low
        if ok and high is not None:
            ok = value < high if open_high else value <= high
        if not ok:
            raise argparse.ArgumentTypeError(f"{name} = {text!r} must be {wanted}")
        return value
    return parse


def integer(name: str, low: int | None = None, high: int | None = None) -> Callable[[str], int]:
    """An integer, optionally ``>= low`` and ``<= high``."""
    bounds = [f"{op} {b}" for op, b in ((">=", low), ("<=", high)) if b is not None]
    wanted = "an integer" + (" " + " and ".join(bounds) if bounds else "")

    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{name} = {text!r} is not an integer") from None
        if (low is not None and value < low) or (high is not None and value > high):
            raise argparse.ArgumentTypeError(f"{name} = {value} must be {wanted}")
        return value
    return parse


def compact(value: float) -> str:
    """A number as the help texts write it: ``2.5e-3``, ``1e-5`` below 0.01, else ``%g`` (``1``, ``30``)."""
    if value != 0.0 and abs(value) < 1e-2:
        mantissa, exponent = f"{value:e}".split("e")
        return f"{mantissa.rstrip('0').rstrip('.')}e{int(exponent)}"
    return f"{value:g}"
