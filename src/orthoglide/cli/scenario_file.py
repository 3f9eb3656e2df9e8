"""Scenario files: a JSON object whose keys are :class:`~orthoglide.simulation.scenarios.Scenario` fields.

Used by ``orthoglide run --scenario FILE.json``; options given on the command line override the
file. Every key and value is checked, with a message naming the key, its value and what is allowed.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..simulation.scenarios import ScenarioError, TRAJECTORIES

__all__ = ["load_scenario_file", "read_json_object", "SCENARIO_KEYS"]

_NUMBERS = ("max_acceleration", "size", "noise_variance", "load_mass", "load_time", "stop_time")
SCENARIO_KEYS = ("controller", "trajectory", "exchange", "seed", "uncertainty", "params") + _NUMBERS


def _number(key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ScenarioError(f"scenario key {key!r} = {value!r} must be a finite number")
    return float(value)


def read_json_object(path: Path, label: str, allowed: tuple[str, ...], error: type[ValueError]) -> dict:
    """The JSON object in ``path`` whose keys are all in ``allowed``; else ``error`` with a message
    starting with ``label`` (the file as the user named it)."""
    try:
        data = json.loads(path.read_text())
    except OSError as err:
        raise error(f"{label}: {err.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise error(f"{label} is not valid JSON: {err}") from None
    if not isinstance(data, dict):
        raise error(f"{label} must hold a JSON object, found {type(data).__name__}")
    unknown = sorted(set(data) - set(allowed))
    if unknown:
        raise error(f"{label}: unknown key(s) {unknown}; allowed: {', '.join(allowed)}")
    return data


def load_scenario_file(path: str | Path) -> dict:
    """Read and check a scenario file; returns argparse defaults of ``orthoglide run``.

    Raises
    ------
    ScenarioError
        Unreadable file, malformed JSON, unknown key or a value of the wrong type.
    """
    path = Path(path)
    data = read_json_object(path, f"scenario file {path}", SCENARIO_KEYS, ScenarioError)
    defaults: dict = {}
    for key in _NUMBERS:
        if key in data and not (key == "stop_time" and data[key] is None):
            defaults[key] = _number(key, data[key])
    for key in ("controller", "trajectory", "exchange"):
        if key in data:
            if not isinstance(data[key], str):
                raise ScenarioError(f"scenario key {key!r} = {data[key]!r} must be a string")
            defaults[key] = data[key]
    if defaults.get("trajectory", "triangle") not in TRAJECTORIES:
        raise ScenarioError(f"scenario key 'trajectory' = {defaults['trajectory']!r}; allowed: "
                            f"{', '.join(TRAJECTORIES)}")
    if "seed" in data:
        if isinstance(data["seed"], bool) or not isinstance(data["seed"], int):
            raise ScenarioError(f"scenario key 'seed' = {data['seed']!r} must be an integer")
        defaults["seed"] = data["seed"]
    if "uncertainty" in data:
        if not isinstance(data["uncertainty"], bool):
            raise ScenarioError(f"scenario key 'uncertainty' = {data['uncertainty']!r} must be true or false")
        defaults["no_uncertainty"] = not data["uncertainty"]
    if "params" in data:
        if not isinstance(data["params"], dict) or not all(isinstance(k, str) for k in data["params"]):
            raise ScenarioError("scenario key 'params' must be an object mapping 'component.name' to a value")
        defaults["file_params"] = dict(data["params"])
    return defaults
