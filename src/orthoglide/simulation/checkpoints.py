"""A scenario's checkpoint: what ``orthoglide run --save-state-at`` stores beside the FMU states
(the scenario, the FMU folder and flavour it was run with, the system it made), and the scenario
that ``orthoglide run --restart`` rebuilds from it (docs/checkpoint.md).

On restart only the stop time and the FMU folder may change: everything else would make another
system than the one whose states the file holds. The rebuilt system must set the same parameter
values as the saved one, or the file is refused.
"""

from __future__ import annotations

import json
from dataclasses import asdict, fields
from typing import Mapping

from orchestration import SystemSpec
from orchestration.checkpoint import Checkpoint
from orchestration.errors import CheckpointError

from .flavours import FLAVOURS, flavour_dir
from .scenarios import Scenario, build_system

__all__ = ["RECORD_KIND", "scenario_record", "restart_scenario"]

RECORD_KIND = "orthoglide run"
_FIELDS = tuple(f.name for f in fields(Scenario))


def _plain(spec: SystemSpec) -> dict:
    """The system without its FMU paths (the folder may move), JSON-normalised."""
    data = json.loads(json.dumps(spec.to_dict(), sort_keys=True, default=str))
    for component in data["components"]:
        component.pop("path", None)
    return data


def scenario_record(scenario: Scenario, spec: SystemSpec, fmus: str, flavour: str) -> dict:
    """The ``application`` record of a checkpoint of ``scenario`` (JSON-serializable).

    Parameters
    ----------
    scenario : Scenario
        The scenario run.
    spec : SystemSpec
        The system it made.
    fmus : str
        The ``--fmus`` folder.
    flavour : str
        ``python`` or ``native``.
    """
    plain = {k: (dict(v) if k == "params" else v) for k, v in asdict(scenario).items()}
    return {"kind": RECORD_KIND, "scenario": plain, "fmus": str(fmus), "flavour": flavour, "system": _plain(spec)}


def _record(checkpoint: Checkpoint, label: str) -> Mapping:
    record = checkpoint.application
    if record.get("kind") != RECORD_KIND or not isinstance(record.get("scenario"), dict):
        raise CheckpointError(f"{label} was not saved by `orthoglide run --save-state-at` (no scenario in it)")
    if record.get("flavour") not in FLAVOURS or not isinstance(record.get("fmus"), str):
        raise CheckpointError(f"{label}: its record names no FMU folder and flavour")
    unknown = sorted(set(record["scenario"]) - set(_FIELDS))
    if unknown:
        raise CheckpointError(f"{label}: unknown scenario key(s) {unknown}")
    return record


def restart_scenario(checkpoint: Checkpoint, label: str, stop_time: float | None = None,
                     fmus: str | None = None) -> tuple[Scenario, SystemSpec, float, str, str]:
    """The scenario of ``checkpoint`` with a new ``stop_time`` [s] and FMU folder ``fmus`` (None:
    the saved ones), its system, stop time [s], folder and flavour.

    Parameters
    ----------
    checkpoint : Checkpoint
        A checkpoint saved by ``orthoglide run``.
    label : str
        The file as the user named it, for messages.
    stop_time : float or None
        New end of the run [s] (after the checkpoint's time).
    fmus : str or None
        New ``--fmus`` folder (the same builds, checked by their hashes when the run starts).

    Raises
    ------
    CheckpointError
        Not a checkpoint of ``orthoglide run``, or the scenario now makes another system.
    """
    record = _record(checkpoint, label)
    saved = dict(record["scenario"])
    fmus = record["fmus"] if fmus is None else fmus
    saved["fmu_dir"] = flavour_dir(fmus, record["flavour"])
    if stop_time is not None:
        saved["stop_time"] = stop_time
    try:
        scenario = Scenario(**saved)
    except TypeError as err:
        raise CheckpointError(f"{label}: its scenario cannot be rebuilt: {err}") from None
    spec, stop = build_system(scenario)
    if _plain(spec) != record.get("system"):
        raise CheckpointError(f"{label}: its scenario now makes another system (other parameter values or "
                              "connections, e.g. from another version of orthoglide-fmi): it cannot be continued")
    return scenario, spec, stop, fmus, record["flavour"]
