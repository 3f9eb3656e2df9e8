"""Declarative description of an FMU variable and the SI units the FMUs use."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Optional

__all__ = ["Var", "UNITS"]

# unit name -> SI base-unit exponents (FMI 2.0 UnitDefinitions/BaseUnit)
UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "s": {"s": 1},
    "m": {"m": 1},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "m2": {"m": 2},
    "m2/s2": {"m": 2, "s": -2},
    "kg": {"kg": 1},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N.s/m": {"kg": 1, "s": -1},
}

_TYPES = ("real", "integer", "boolean", "string")
_KINDS = ("parameter", "input", "output")


@dataclass(frozen=True)
class Var:
    """One FMU variable.

    Attributes
    ----------
    name : str
        Variable name (also the attribute of the slave object).
    kind : str
        ``parameter``, ``input`` or ``output``.
    description : str
        Written into the modelDescription.
    unit : str, optional
        One of :data:`UNITS` (Real variables only).
    start : Any
        Start value of parameters and inputs; initial value of outputs.
    type : str
        ``real``, ``integer``, ``boolean`` or ``string``.
    min, max : float, optional
        Allowed range written into the modelDescription (and enforced by the FMU's validation).
    tunable : bool
        Parameter variability ``tunable`` instead of ``fixed``.
    """

    name: str
    kind: str
    description: str
    unit: Optional[str] = None
    start: Any = 0.0
    type: str = "real"
    min: Optional[float] = None
    max: Optional[float] = None
    tunable: bool = False

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ValueError(f"Var {self.name}: kind = {self.kind!r}, allowed {_KINDS}")
        if self.type not in _TYPES:
            raise ValueError(f"Var {self.name}: type = {self.type!r}, allowed {_TYPES}")
        if self.unit is not None and self.unit not in UNITS:
            raise ValueError(f"Var {self.name}: unit = {self.unit!r}, allowed {sorted(UNITS)}")
        if self.type == "real" and self.unit is None:
            raise ValueError(f"Var {self.name}: every Real variable needs a unit")
