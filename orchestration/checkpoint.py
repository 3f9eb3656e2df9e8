"""Checkpoint files: every component's serialized FMU state at one communication point, with what
the master needs to continue from there (docs/checkpoint.md).

A checkpoint is a zip archive (stored with fixed member dates, so that the same run writes the same
bytes) of:

- ``checkpoint.json``: the header, UTF-8 JSON: format name and version, the time T [s] and its step
  index n (T = t0 + n·h; the index is authoritative), the start time t0 [s], the communication step
  h [s], the exchange, the run's output columns with their units, one entry per component (name,
  FMI version, model name, instantiation token, the FMU file's name and SHA-256, its state's member,
  size [bytes] and SHA-256) and ``application``, what the caller stores to rebuild the system
  (``orthoglide run``: the scenario);
- ``states/<component>.bin``: the bytes the FMU's serialize call returned, unchanged.

The master keeps no value of its own between two communication points (:mod:`.continuation`).

:func:`read_checkpoint` refuses a file that is not such an archive, a header of another format or
version, a missing, truncated or altered member (size and SHA-256 checked), with a
:class:`~orchestration.errors.CheckpointError` naming the file and what is wrong.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import tempfile
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

from .errors import CheckpointError

__all__ = ["FORMAT", "FORMAT_VERSION", "ComponentState", "Checkpoint", "write_checkpoint", "read_checkpoint",
           "grid_step", "file_sha256", "identity_problems"]

FORMAT = "orthoglide-fmi checkpoint"
FORMAT_VERSION = 1
HEADER = "checkpoint.json"
_DATE = (1980, 1, 1, 0, 0, 0)  # every member's date: the same checkpoint, the same bytes
_MAX_HEADER = 16 * 1024 * 1024  # [bytes] a larger header is not one of ours
_MAX_MEMBER = 256 * 1024 * 1024  # [bytes] nor a larger state (ours have a few kB)


def file_sha256(path: str | Path) -> str:
    """The SHA-256 of the file at ``path``, hexadecimal.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    """
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def grid_step(label: str, time: float, start_time: float, step_size: float, first: int, last: int) -> int:
    """The step index n of ``time`` = start_time + n·step_size, n in [first, last]; a time off the
    grid (by more than 1e-9 relative) or outside that range raises :class:`CheckpointError` naming
    ``label``, the value and the allowed range.

    Parameters
    ----------
    label : str
        The option or parameter, for the message.
    time : float
        The time [s].
    start_time : float
        t0 [s].
    step_size : float
        h [s].
    first, last : int
        The allowed step indices.
    """
    low, high = start_time + first * step_size, start_time + last * step_size
    allowed = (f"allowed: a time on the grid t = {start_time!r} + n·{step_size!r} s in [{low!r}, {high!r}] s"
               f" (n = {first} .. {last})")
    if not (isinstance(time, (int, float)) and math.isfinite(time)):
        raise CheckpointError(f"{label} = {time!r} s is not a finite time; {allowed}")
    n = round((time - start_time) / step_size)
    if abs(n * step_size - (time - start_time)) > 1e-9 * max(1.0, abs(time)):
        raise CheckpointError(f"{label} = {time!r} s is not on the sample grid; {allowed}")
    if not first <= n <= last:
        raise CheckpointError(f"{label} = {time!r} s is outside the run; {allowed}")
    return n


@dataclass(frozen=True)
class ComponentState:
    """One component's identity and serialized FMU state.

    Parameters
    ----------
    name : str
        Instance name.
    fmi_version : str
        ``"2.0"`` or ``"3.0"``.
    model_name : str
        The modelDescription's modelName.
    instantiation_token : str
        FMI 2.0 guid / FMI 3.0 instantiationToken.
    fmu_file : str
        The FMU's file name (no folder).
    fmu_sha256 : str
        SHA-256 of the ``.fmu`` file.
    state : bytes
        The FMU's serialized state.
    """

    name: str
    fmi_version: str
    model_name: str
    instantiation_token: str
    fmu_file: str
    fmu_sha256: str
    state: bytes = field(repr=False)


@dataclass(frozen=True)
class Checkpoint:
    """A co-simulation at the communication point ``step`` (before its exchange).

    Parameters
    ----------
    step : int
        Step index n of the time T = start_time + n·step_size.
    start_time : float
        t0 [s].
    step_size : float
        h [s].
    exchange : str
        ``"ordered"`` or ``"jacobi"``.
    columns : sequence of str
        The run's output columns (``component.variable``).
    units : mapping of str to str or None
        Unit of each column.
    components : sequence of ComponentState
        Every component, in the master's step order.
    application : mapping
        What the caller needs to rebuild the system (JSON-serializable).
    """

    step: int
    start_time: float
    step_size: float
    exchange: str
    columns: tuple[str, ...]
    units: Mapping[str, Any]
    components: tuple[ComponentState, ...]
    application: Mapping[str, Any] = field(default_factory=dict)

    @property
    def time(self) -> float:
        """T = start_time + step·step_size [s]."""
        return self.start_time + self.step * self.step_size

    def component(self, name: str) -> ComponentState:
        """The state of component ``name``.

        Parameters
        ----------
        name : str
            Instance name.
        """
        return next(c for c in self.components if c.name == name)


def _member(name: str) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name, _DATE)
    info.compress_type = zipfile.ZIP_DEFLATED
    info.external_attr = 0o644 << 16
    return info


def write_checkpoint(path: str | Path, checkpoint: Checkpoint) -> Path:
    """Write ``checkpoint`` to ``path`` atomically (a temporary file in the same folder, then a rename).

    Parameters
    ----------
    path : str or pathlib.Path
        The checkpoint file.
    checkpoint : Checkpoint
        What to write.
    """
    path = Path(path)
    header = {"format": FORMAT, "format_version": FORMAT_VERSION, "time_s": checkpoint.time,
              "step_index": checkpoint.step, "start_time_s": checkpoint.start_time,
              "step_size_s": checkpoint.step_size, "exchange": checkpoint.exchange,
              "columns": list(checkpoint.columns), "units": dict(checkpoint.units),
              "components": [], "application": checkpoint.application}
    blobs = []
    for c in checkpoint.components:
        member = f"states/{c.name}.bin"
        header["components"].append({
            "name": c.name, "fmi_version": c.fmi_version, "model_name": c.model_name,
            "instantiation_token": c.instantiation_token, "fmu_file": c.fmu_file, "fmu_sha256": c.fmu_sha256,
            "state": {"member": member, "bytes": len(c.state), "sha256": hashlib.sha256(c.state).hexdigest()}})
        blobs.append((member, c.state))
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr(_member(HEADER), json.dumps(header, indent=2, allow_nan=False) + "\n")
        for name, data in blobs:
            archive.writestr(_member(name), data)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(buffer.getvalue())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _need(where: str, obj: Mapping, key: str, kind, label: str):
    value = obj.get(key) if isinstance(obj, Mapping) else None
    if isinstance(value, bool) and kind is not bool or not isinstance(value, kind):
        raise CheckpointError(f"{label}: {where}{key!r} is missing or not a {getattr(kind, '__name__', kind)}")
    return value


def _blob(archive: zipfile.ZipFile, entry: Mapping, where: str, label: str) -> bytes:
    member = _need(where, entry, "member", str, label)
    size = _need(where, entry, "bytes", int, label)
    digest = _need(where, entry, "sha256", str, label)
    try:
        info = archive.getinfo(member)
    except KeyError:
        raise CheckpointError(f"{label}: member {member!r} is missing") from None
    if not 0 <= size <= _MAX_MEMBER or info.file_size != size:
        raise CheckpointError(f"{label}: member {member!r} has {info.file_size} bytes, the header says {size} "
                              f"(at most {_MAX_MEMBER})")
    data = archive.read(info)
    if len(data) != size:
        raise CheckpointError(f"{label}: member {member!r} has {len(data)} bytes, the header says {size}")
    if hashlib.sha256(data).hexdigest() != digest:
        raise CheckpointError(f"{label}: member {member!r} does not match its SHA-256 (altered)")
    return data


def read_checkpoint(path: str | Path) -> Checkpoint:
    """The checkpoint in ``path``, every member checked (module docstring).

    Parameters
    ----------
    path : str or pathlib.Path
        The checkpoint file.

    Raises
    ------
    CheckpointError
        Unreadable, not a checkpoint, another format version, or damaged.
    """
    label = f"checkpoint {path}"
    try:
        with zipfile.ZipFile(path) as archive:
            return _parse(archive, label)
    except OSError as err:
        raise CheckpointError(f"{label}: {err.strerror or err}") from None
    except (zipfile.BadZipFile, zipfile.LargeZipFile, zlib.error, EOFError, ValueError, NotImplementedError) as err:
        if isinstance(err, CheckpointError):
            raise
        raise CheckpointError(f"{label} is not a readable checkpoint (a zip archive of {HEADER} and the "
                              f"states): {err}") from None


def _parse(archive: zipfile.ZipFile, label: str) -> Checkpoint:
    try:
        info = archive.getinfo(HEADER)
    except KeyError:
        raise CheckpointError(f"{label}: no {HEADER}: not a checkpoint") from None
    if info.file_size > _MAX_HEADER:
        raise CheckpointError(f"{label}: {HEADER} has {info.file_size} bytes (at most {_MAX_HEADER})")
    try:
        header = json.loads(archive.read(HEADER).decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise CheckpointError(f"{label}: {HEADER} is not valid JSON: {err}") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise CheckpointError(f"{label}: {HEADER} is not an {FORMAT!r} header")
    if header.get("format_version") != FORMAT_VERSION:
        raise CheckpointError(f"{label}: format version {header.get('format_version')!r}; this version reads "
                              f"{FORMAT_VERSION}")
    step = _need("", header, "step_index", int, label)
    start, h = (float(_need("", header, k, (int, float), label)) for k in ("start_time_s", "step_size_s"))
    if step < 0 or not (math.isfinite(start) and math.isfinite(h) and h > 0):
        raise CheckpointError(f"{label}: step_index {step}, start_time_s {start}, step_size_s {h}: need n >= 0 "
                              "and a finite t0 and h > 0")
    exchange = _need("", header, "exchange", str, label)
    columns = tuple(_need("", header, "columns", list, label))
    units = _need("", header, "units", dict, label)
    if not all(isinstance(c, str) for c in columns):
        raise CheckpointError(f"{label}: 'columns' must be a list of names")
    components = []
    for i, entry in enumerate(_need("", header, "components", list, label)):
        where = f"components[{i}]."
        fields = {k: _need(where, entry, k, str, label) for k in
                  ("name", "fmi_version", "model_name", "instantiation_token", "fmu_file", "fmu_sha256")}
        state = _blob(archive, _need(where, entry, "state", dict, label), where + "state.", label)
        components.append(ComponentState(**fields, state=state))
    if not components or len({c.name for c in components}) != len(components):
        raise CheckpointError(f"{label}: the components must be present, each once")
    application = header.get("application") or {}
    if not isinstance(application, dict):
        raise CheckpointError(f"{label}: 'application' must be an object")
    return Checkpoint(step, start, h, exchange, columns, units, tuple(components), application)


def identity_problems(checkpoint: Checkpoint, loaded: Sequence) -> list[str]:
    """What differs between the checkpoint's components and the loaded ``FmuComponent`` objects
    (names, FMI version, model, instantiation token, FMU file hash); empty if they are the same.

    Parameters
    ----------
    checkpoint : Checkpoint
        The checkpoint.
    loaded : sequence of FmuComponent
        The components of the system to continue.
    """
    saved = {c.name: c for c in checkpoint.components}
    if set(saved) != {c.name for c in loaded}:
        return [f"components {sorted(saved)} in the checkpoint, {sorted(c.name for c in loaded)} in the system"]
    problems = []
    for component in loaded:
        s, md = saved[component.name], component.model_description
        now = {"fmi_version": str(md.fmiVersion), "model_name": md.modelName, "instantiation_token": md.guid}
        differ = [f"{component.name}: {key} {getattr(s, key)!r} in the checkpoint, {value!r} in {component.path}"
                  for key, value in now.items() if getattr(s, key) != value]
        problems += differ
        if not differ and file_sha256(component.path) != s.fmu_sha256:
            problems.append(f"{component.name}: {component.path} is another build of {s.fmu_file} (SHA-256 "
                            f"{file_sha256(component.path)[:12]}..., the checkpoint's {s.fmu_sha256[:12]}...)")
    return problems
