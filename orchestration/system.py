"""Declarative description of a co-simulation: components (name, FMU path, parameters) and
connections ``src.var -> dst.var``. Plain data, JSON round-trip; no FMI calls here."""

from __future__ import annotations

import json
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping
from .errors import SpecError

__all__ = ["ComponentSpec", "Connection", "SystemSpec", "SpecError"]

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


@dataclass(frozen=True)
class ComponentSpec:
    """One FMU instance: its name (column prefix), the FMU file and parameter start values.

    Parameters
    ----------
    name : str
        Instance name (prefix of its result columns).
    path : str
        The ``.fmu`` file.
    parameters : mapping of str to object
        Parameter start values by name.
    """

    name: str
    path: str
    parameters: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if not _NAME.match(self.name):
            raise SpecError(f"component name {self.name!r} must be an identifier")


def _component(index: int, entry) -> ComponentSpec:
    """One entry of 'components' in the JSON form, each field checked."""
    where = f"system description: components[{index}]"
    if not isinstance(entry, Mapping):
        raise SpecError(f"{where} must be an object with name, path and parameters, found {entry!r}")
    for key in ("name", "path"):
        if key not in entry:
            raise SpecError(f"{where} lacks {key!r}")
        if not isinstance(entry[key], str):
            raise SpecError(f"{where}: {key!r} = {entry[key]!r} must be a string")
    parameters = entry.get("parameters", {})
    if not isinstance(parameters, Mapping):
        raise SpecError(f"{where}: 'parameters' must be an object mapping names to values, found {parameters!r}")
    return ComponentSpec(entry["name"], entry["path"], dict(parameters))


@dataclass(frozen=True)
class Connection:
    """``src_component.src_variable -> dst_component.dst_variable``.

    Parameters
    ----------
    src_component, src_variable : str
        Output of the source component.
    dst_component, dst_variable : str
        Input of the destination component.
    """

    src_component: str
    src_variable: str
    dst_component: str
    dst_variable: str

    @classmethod
    def parse(cls, text: str) -> "Connection":
        """Parse ``"plant.q_meas_1 -> controller.q_meas_1"``.

        Parameters
        ----------
        text : str
            ``"a.x -> b.y"``.
        """
        parts = [p.strip() for p in text.split("->")]
        if len(parts) != 2 or not all("." in p for p in parts):
            raise SpecError(f"connection {text!r} must read 'component.variable -> component.variable'")
        (sc, sv), (dc, dv) = (p.split(".", 1) for p in parts)
        return cls(sc, sv, dc, dv)

    def __str__(self) -> str:
        return f"{self.src_component}.{self.src_variable} -> {self.dst_component}.{self.dst_variable}"


@dataclass(frozen=True)
class SystemSpec:
    """Components and connections of one co-simulation.

    Parameters
    ----------
    components : tuple of ComponentSpec
        The FMU instances.
    connections : tuple of Connection
        Output -> input connections.
    """

    components: tuple[ComponentSpec, ...]
    connections: tuple[Connection, ...]

    def __post_init__(self):
        names = [c.name for c in self.components]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        if duplicates:
            raise SpecError(f"duplicate component names: {duplicates}")
        known = set(names)
        targets = set()
        for con in self.connections:
            for comp in (con.src_component, con.dst_component):
                if comp not in known:
                    raise SpecError(f"connection {con}: unknown component {comp!r}; known: {sorted(known)}")
            target = (con.dst_component, con.dst_variable)
            if target in targets:
                raise SpecError(f"connection {con}: input {con.dst_component}.{con.dst_variable} is "
                                "already connected")
            targets.add(target)

    def component(self, name: str) -> ComponentSpec:
        """The component named ``name``; KeyError lists the names.

        Parameters
        ----------
        name : str
            Component name.
        """
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"no component {name!r}")

    def to_dict(self) -> dict:
        """The JSON form (inverse of :meth:`from_dict`)."""
        return {
            "components": [{"name": c.name, "path": str(c.path), "parameters": dict(c.parameters)}
                           for c in self.components],
            "connections": [str(c) for c in self.connections],
        }

    @classmethod
    def from_dict(cls, data: Mapping) -> "SystemSpec":
        """Build from the JSON form; a malformed entry is a :class:`SpecError` naming it.

        Parameters
        ----------
        data : mapping
            The JSON form: ``components`` (name, path, parameters) and ``connections``.
        """
        expected = "expected 'components' (name, path, parameters) and 'connections' ('a.x -> b.y')"
        if not isinstance(data, Mapping):
            raise SpecError(f"system description must be a JSON object, found {type(data).__name__}; {expected}")
        for key in ("components", "connections"):
            if key not in data:
                raise SpecError(f"system description lacks {key!r}: {expected}")
            if not isinstance(data[key], list):
                raise SpecError(f"system description: {key!r} must be a list, found {type(data[key]).__name__}")
        components = tuple(_component(i, c) for i, c in enumerate(data["components"]))
        for i, c in enumerate(data["connections"]):
            if not isinstance(c, str):
                raise SpecError(f"system description: connections[{i}] = {c!r} must be a string 'a.x -> b.y'")
        return cls(components, tuple(Connection.parse(c) for c in data["connections"]))

    @classmethod
    def load(cls, path: str | Path) -> "SystemSpec":
        """Read a system description JSON file (:meth:`from_dict`).

        Parameters
        ----------
        path : str or pathlib.Path
            The JSON file.
        """
        try:
            return cls.from_dict(json.loads(Path(path).read_text()))
        except json.JSONDecodeError as err:
            raise SpecError(f"{path}: not valid JSON ({err})") from err
