"""The host's access to the variables of a :class:`fmu_support.slave.DescribedSlave`, as the native
FMI layer answers it: every refusal is fmi2Error with the native layer's message, a write is all or
nothing, and no output leaves with OK unless it is finite.

pythonfmu raises on a value reference of the wrong type or on setting a variable without setter
(an output, a constant); any other exception from a callback would be fmi2Fatal, so a write is
refused with :class:`CallRefused` and a read with :class:`ReadRefused`, which our loader answers
with fmi2Error and logs.
"""

from __future__ import annotations

import math

from pythonfmu.enums import Fmi2Causality

from .errors import CallRefused, ParameterFixed, ReadRefused

__all__ = ["VariableAccess"]


class VariableAccess:
    """Mixin of the fmi2Get/Set callbacks (before ``Fmi2Slave`` in the class's bases). It uses the
    slave's ``vars``, ``_real_getters``/``_real_setters`` (the hot path of Reals), ``_fixed_vrs``,
    ``_output_of``, ``_state`` (the FMI state's name) and ``_refuse_in_state``."""

    def _refusal(self, call: str, vrs, err: Exception) -> str:
        names = [self.vars[vr].name if vr in self.vars else f"#{vr}" for vr in vrs]
        return f"{self.__class__.__name__} '{self.instance_name}': {call} of {names} refused: " \
               f"{err or type(err).__name__}"

    def _guarded(self, call: str, function, vrs, *values):
        self._refuse_in_state(call)
        try:
            return function(vrs, *values)
        except ParameterFixed as err:
            raise CallRefused(self._fixed_refusal(call, err.name)) from None
        except CallRefused:
            raise
        except Exception as err:
            raise CallRefused(self._refusal(call, vrs, err)) from None

    def _fixed_refusal(self, call: str, name: str) -> str:
        return (f"{self.__class__.__name__} '{self.instance_name}': {call}: {name} cannot be set in state "
                f"{self._state} (a fixed parameter is set before initialisation)")  # the native text

    def _read(self, call: str, function, vrs) -> list:
        try:
            return function(vrs)
        except Exception as err:
            raise ReadRefused(self._refusal(call, vrs, err)) from None

    def _fast_set_real(self, vrs, values):
        setters = self._real_setters
        if not all(vr in setters for vr in vrs):  # all or nothing, as the native layer: check first
            self._refuse_real_write(vrs)
        for vr, value in zip(vrs, values):
            setters[vr](value)

    def _refuse_real_write(self, vrs) -> None:
        bad = next(vr for vr in vrs if vr not in self._real_setters)
        variable = self.vars.get(bad)
        if variable is not None and variable.causality in (Fmi2Causality.output, Fmi2Causality.local):
            raise CallRefused(f"{self.__class__.__name__} '{self.instance_name}': fmi2SetReal: {variable.name} is "
                              "an output and cannot be set")  # the native layer's text
        if bad in self._fixed_vrs:  # out of the table only once initialised
            raise CallRefused(self._fixed_refusal("fmi2SetReal", variable.name))
        raise KeyError(bad)  # another variable type, or no such reference: the generic refusal

    def _fast_get_real(self, vrs):
        getters = self._real_getters
        return [float(getters[vr]()) for vr in vrs]

    def set_real(self, vrs, values):
        self._guarded("fmi2SetReal", self._fast_set_real, vrs, values)

    def set_integer(self, vrs, values):
        self._guarded("fmi2SetInteger", super().set_integer, vrs, values)

    def set_boolean(self, vrs, values):
        self._guarded("fmi2SetBoolean", super().set_boolean, vrs, values)

    def set_string(self, vrs, values):
        self._guarded("fmi2SetString", super().set_string, vrs, values)

    # No output leaves with OK unless finite (the native layer's read_real, native/common): a read
    # that would hand out a NaN or an infinity is refused with ReadRefused, which our loader answers
    # with fmi2Error and logs after the messages logged before it (the model's reason, if any), as
    # the native twin logs them.
    def get_real(self, vrs):
        if self._state == "Initialization Mode":
            self._refresh_in_initialization()
        values = self._read("fmi2GetReal", self._fast_get_real, vrs)
        if not math.isfinite(sum(values)):  # one test on the hot path; a sum can also overflow
            self._refuse_non_finite_output(vrs, values)
        return values

    def _refuse_non_finite_output(self, vrs, values) -> None:
        for vr, value in zip(vrs, values):
            var = self._output_of.get(vr)
            if var is not None and not math.isfinite(value):
                unit = f" {var.unit}" if var.unit and var.unit != "1" else ""
                raise ReadRefused(f"{self.__class__.__name__} '{self.instance_name}': fmi2GetReal: output "
                                  f"{var.name} = {value!r}{unit} is not finite: refused")

    def get_integer(self, vrs):
        return self._read("fmi2GetInteger", super().get_integer, vrs)

    def get_boolean(self, vrs):
        return self._read("fmi2GetBoolean", super().get_boolean, vrs)

    def get_string(self, vrs):
        return self._read("fmi2GetString", super().get_string, vrs)
