"""The connections of a :class:`~orchestration.system.SystemSpec` checked against the loaded FMUs:
each from an output to an input, both Real (FMI 2.0) or Float64 (FMI 3.0), with agreeing units."""

from __future__ import annotations

from .component import REAL_TYPES
from .system import SpecError

__all__ = ["check_connections"]


def check_connections(spec, components) -> list[str]:
    """Raise :class:`~orchestration.system.SpecError` for a bad connection of ``spec``; return the
    warnings (a unit declared on one side only).

    Parameters
    ----------
    spec : SystemSpec
        Components and connections.
    components : mapping of str to FmuComponent
        The loaded FMUs by instance name.
    """
    warnings: list[str] = []
    for con in spec.connections:
        src, dst = components[con.src_component], components[con.dst_component]
        try:
            s, d = src.variable(con.src_variable), dst.variable(con.dst_variable)
        except KeyError as err:
            raise SpecError(f"connection {con}: {err.args[0]}") from None
        if s.causality != "output":
            raise SpecError(f"connection {con}: {con.src_component}.{con.src_variable} has causality "
                            f"{s.causality!r}, expected 'output'")
        if d.causality != "input":
            raise SpecError(f"connection {con}: {con.dst_component}.{con.dst_variable} has causality "
                            f"{d.causality!r}, expected 'input'")
        if s.type not in REAL_TYPES or d.type not in REAL_TYPES:
            raise SpecError(f"connection {con}: types {s.type} -> {d.type}; only Real (FMI 2) or Float64 "
                            "(FMI 3) connections are supported")
        if s.unit and d.unit and s.unit != d.unit:
            raise SpecError(f"connection {con}: unit {s.unit!r} -> {d.unit!r} do not agree")
        if not (s.unit and d.unit) and s.unit != d.unit:
            warnings.append(f"connection {con}: unit {s.unit!r} -> {d.unit!r} (one side declares none)")
    return warnings
