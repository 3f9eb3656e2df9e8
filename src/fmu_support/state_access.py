"""The FMU state of a :class:`fmu_support.slave.DescribedSlave`: the bytes of the native twin.

pythonfmu saves only the registered variables, which misses everything else that changes after
initialisation (the RST histories, the plant's integrator and noise generator, the trajectory's
sample index, the FMI state). Our patched loader (fmu_support/loader/pythonfmu-loader.patch,
item 11) calls the three methods here instead: :meth:`StateAccess.get_fmu_state` (fmi2GetFMUstate:
the serialized blob, which is also the in-memory state), :meth:`StateAccess.check_fmu_state`
(fmi2DeSerializeFMUstate) and :meth:`StateAccess.set_fmu_state` (fmi2SetFMUstate). The format is
:mod:`fmu_support.state_format` (docs/fmu-state.md), byte for byte what native/common/fmu_state.c
writes, so that a state moves between the flavours.

A slave class names its layout (``STATE_LAYOUT``, a key of ``state_format.LAYOUTS``) and implements
:meth:`model_state` / :meth:`restore_model_state` (its own fields) and :meth:`discard_model`; a
feedthrough slave also :meth:`held_outputs` / :meth:`restore_outputs`.
"""

from __future__ import annotations

import json
import uuid
from pathlib import Path
from typing import ClassVar, Optional

from . import state_format as sf
from .build_info import BUILD_INFO_FILE, loaded_source_hash
from .errors import CallRefused, StateFormatError

__all__ = ["StateAccess", "STATE_NAMESPACE"]

#: uuid5 namespace of the state tokens: uuid5(this, "<model>:<source hash>")
STATE_NAMESPACE = uuid.UUID("6d1c3f0e-2a8b-5c47-9e1d-4f0a7b3c2e15")
_STRING_CAPACITY = 4096  # MODEL_STRING_CAPACITY of native/include/model.h (with the NUL)
_BUILT_STATES = ("Step Mode", "Terminated")  # states that need a built model


class StateAccess:
    """Mixin of the FMU-state callbacks (before ``Fmi2Slave`` in the class's bases)."""

    STATE_LAYOUT: ClassVar[str] = "passthrough"

    # -- hooks of the model slaves -------------------------------------------------------------
    def model_state(self) -> dict:
        """The model's own fields (name -> sequence of values) of its layout."""
        return {}

    def restore_model_state(self, fields: dict) -> None:
        """Continue from :meth:`model_state`'s fields (the model was just built); ValueError if
        they do not fit the model."""

    def discard_model(self) -> None:
        """Forget the built model (a state restored from before initialisation)."""

    def held_outputs(self) -> Optional[tuple]:
        """Feedthrough slaves: the outputs a read gives now, or None when the next read evaluates."""
        return tuple(getattr(self, v.name) for v in self.VARIABLES if v.kind == "output")

    def restore_outputs(self, values: Optional[tuple]) -> None:
        """Set the outputs of :meth:`held_outputs` (None: evaluated at the next read)."""
        for var, value in zip((v for v in self.VARIABLES if v.kind == "output"), values):
            setattr(self, var.name, value)

    # -- identity ------------------------------------------------------------------------------
    @property
    def state_token(self) -> str:
        """The state token: uuid5 of this FMU's model name and source hash, which its native twins
        carry as MODEL_STATE_TOKEN (native_fmus.interface.state_token); the GUID is derived from
        the whole content of the FMU when the build seals it (native_fmus.reproducible)."""
        info = Path(self.resources) / BUILD_INFO_FILE if self.resources else None
        digest = (json.loads(info.read_text())["source_hash"] if info is not None and info.is_file()
                  else loaded_source_hash())
        return str(uuid.uuid5(STATE_NAMESPACE, f"{self.__class__.__name__}:{digest}"))

    # -- the loader's callbacks ----------------------------------------------------------------
    def get_fmu_state(self) -> bytes:
        """fmi2GetFMUstate: the serialized state (also the in-memory one)."""
        return sf.seal(self.__class__.__name__, self._token(), self._payload())

    def check_fmu_state(self, blob: bytes, function: str = "fmi2DeSerializeFMUstate",
                        size: Optional[int] = None) -> bytes:
        """fmi2DeSerializeFMUstate: ``blob`` if it is a state of this FMU, else CallRefused saying why.

        Parameters
        ----------
        blob : bytes
            The serialized state.
        function : str
            The FMI call, for the message.
        size : int, optional
            The host's byte count [bytes] (the loader hands over no bytes beyond MAX_STATE_SIZE).
        """
        try:
            self._parse(sf.open_blob(bytes(blob), self.__class__.__name__, self._token(),
                                     size if size is not None and size > sf.MAX_STATE_SIZE else None))
        except StateFormatError as err:
            raise CallRefused(self._state_message(function, err)) from None
        return bytes(blob)

    def set_fmu_state(self, blob: bytes, function: str = "fmi2SetFMUstate") -> None:
        """fmi2SetFMUstate: continue from ``blob``; CallRefused (the instance as before) if it is not
        a state of this FMU or its model cannot be built here.

        Parameters
        ----------
        blob : bytes
            The serialized state.
        function : str
            The FMI call, for the message.
        """
        try:
            parsed = self._parse(sf.open_blob(bytes(blob), self.__class__.__name__, self._token()))
        except StateFormatError as err:
            raise CallRefused(self._state_message(function, err)) from None
        backup = self._parse(sf.open_blob(self.get_fmu_state(), self.__class__.__name__, self._token()))
        problem = self._apply(parsed)
        if problem is not None:
            self._apply(backup)  # as before the call: its model was built before
            raise CallRefused(self._state_message(function, problem))

    # pythonfmu's own names, which its stock loader (the win64 binary) calls: the same state, checked
    # when it is set (a refusal there is fmi2Fatal: the stock loader has no item 8)
    def _get_fmu_state(self) -> bytes:
        return self.get_fmu_state()

    def _set_fmu_state(self, state: bytes) -> None:
        self.set_fmu_state(state)

    @staticmethod
    def _fmu_state_to_bytes(state: bytes) -> bytes:
        return bytes(state)

    @staticmethod
    def _fmu_state_from_bytes(state: bytes) -> bytes:
        return bytes(state)

    # -- the payload ---------------------------------------------------------------------------
    def _token(self) -> str:
        token = getattr(self, "_state_token_cache", None)
        if token is None:
            token = self._state_token_cache = self.state_token
        return token

    def _state_message(self, function: str, err) -> str:
        return f"{self.__class__.__name__} '{self.instance_name}': {function}: {err}"

    def _model_built(self) -> bool:
        return (self._model_ready and not self._parameters_changed
                and self._state not in ("Instantiated", sf.FMI_STATES[3]))

    def _payload(self) -> bytes:
        w = sf.Writer()
        built = self._model_built()
        w.u8(sf.FMI_STATES.index(self._state))
        w.u8(built)
        w.f64s((self._start_time, self._time))
        w.text(self._failure or "" if self._state == sf.FMI_STATES[3] else "")
        values = [v for v in self.VARIABLES if v.kind != "output"]
        w.u32(len(values))
        for var in values:
            value = getattr(self, var.name)
            if var.type == "real":
                w.f64s((float(value),))
            elif var.type == "integer":
                w.i32s((int(value),))
            elif var.type == "boolean":
                w.u8(1 if value else 0)
            else:
                w.text(str(value))
        if built:
            held = self.held_outputs()
            n = sum(v.kind == "output" for v in self.VARIABLES)
            w.u8(held is None)
            w.f64s(tuple(float(v) for v in held) if held is not None else (0.0,) * n)
            fields = self.model_state()
            for field in sf.LAYOUTS[self.STATE_LAYOUT].fields:
                w.field(field, fields[field.name])
        return w.payload()

    def _parse(self, payload: bytes) -> dict:
        """The payload's contents, checked as native/common/fmu_state.c checks them."""
        r = sf.Reader(payload)
        code = r.u8("the FMI state", len(sf.FMI_STATES) - 1)
        built = r.u8("the model-built flag", 1)
        times = r.numbers("d", 2, "the start time")
        if not all(abs(t) < float("inf") for t in times):
            raise StateFormatError("malformed payload: the start time or the time is not finite")
        failure = r.text("the failure message", 2048)
        state = sf.FMI_STATES[code]
        if built and state in ("Instantiated", sf.FMI_STATES[3]):
            raise StateFormatError(f"malformed payload: a built model in state {state}")
        variables = [v for v in self.VARIABLES if v.kind != "output"]
        n = r.u32("the number of values")
        if n != len(variables):
            raise StateFormatError(f"malformed payload: {n} values, this model has {len(variables)} parameters "
                                   "and inputs")
        values = {}
        for var in variables:
            if var.type == "real":
                values[var.name] = r.f64(var.name)
            elif var.type == "integer":
                values[var.name] = r.numbers("i", 1, var.name)[0]
            elif var.type == "boolean":
                values[var.name] = bool(r.u8(var.name, 1))
            else:
                values[var.name] = r.text(var.name, _STRING_CAPACITY)
        parsed = {"state": state, "built": bool(built), "start_time": times[0], "time": times[1],
                  "failure": failure, "values": values}
        if built:
            pending = r.u8("the outputs-pending flag", 1)
            outputs = tuple(r.f64(v.name) for v in self.VARIABLES if v.kind == "output")
            parsed["outputs"] = None if pending else outputs
            parsed["fields"] = {f.name: r.field(f) for f in sf.LAYOUTS[self.STATE_LAYOUT].fields}
        elif state in _BUILT_STATES:
            raise StateFormatError(f"malformed payload: state {state} without a built model")
        r.end()
        return parsed

    def _apply(self, parsed: dict) -> Optional[str]:
        """Continue from a parsed state; the problem (the instance then half restored) or None."""
        for name, value in parsed["values"].items():
            setattr(self, name, value)
        self._state, self._start_time, self._time = parsed["state"], parsed["start_time"], parsed["time"]
        self._failure = parsed["failure"] if self._state == sf.FMI_STATES[3] else None
        self._real_setters = dict(self._all_real_setters) if self._state in ("Instantiated", "Initialization Mode") \
            else {vr: s for vr, s in self._all_real_setters.items() if vr not in self._fixed_vrs}
        if not parsed["built"]:
            self.discard_model()
            self._model_ready, self._parameters_changed = False, True
            self.restore_outputs(tuple(v.start for v in self.VARIABLES if v.kind == "output"))
            return None
        message = self._initialize()
        if message is not None:
            return f"the model cannot be built from the state's parameters: {message}"
        try:
            self.restore_outputs(parsed["outputs"])
            self.restore_model_state(parsed["fields"])
        except ValueError as err:
            return f"malformed payload: {err}"
        return None
