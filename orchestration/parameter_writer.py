"""Setting a component's parameters for a run again and again: the values converted to the FMU's
declared types once, then one raw FMI 2 call per type (:class:`ParameterWriter`), for
:class:`~orchestration.rerun.RerunnableSystem`."""

from __future__ import annotations

from ctypes import c_char_p, c_double, c_int, c_uint
from typing import Mapping

from .component import INTEGER_TYPES, REAL_TYPES, FmuComponent
from .parameter_types import INT32_MAX, INT32_MIN, convert_parameter
from .raw_access import holding_the_gil

__all__ = ["ParameterWriter"]


def _converted(label: str, value, fmi_type: str):
    """:func:`~orchestration.parameter_types.convert_parameter`, without its work for a float of a
    real or an int of an integer (that function returns those unchanged)."""
    kind = type(value)
    if (kind is float and fmi_type in REAL_TYPES) or (kind is int and fmi_type in INTEGER_TYPES
                                                      and INT32_MIN <= value <= INT32_MAX):
        return value
    return convert_parameter(label, value, fmi_type)


class ParameterWriter:
    """Sets one component's parameters of known names: one raw FMI 2 call per type (FMI 3 through
    :meth:`FmuComponent.set_value`, one call per value).

    Parameters
    ----------
    component : FmuComponent
        An instantiated component.
    names : iterable of str
        The parameters every run sets, in the order of the value lists.
    """

    def __init__(self, component: FmuComponent, names):
        self.component, self.names = component, list(names)
        self.types = [component.variable(n).type for n in self.names]
        self.labels = [f"{component.name}.{n}" for n in self.names]
        self._positions = {n: i for i, n in enumerate(self.names)}
        self.groups = []  # (call, function, instance, ctypes value type, refs, positions)
        if component.fmi_major != 2:
            return
        kinds = (("set_real", REAL_TYPES, c_double), ("set_integer", INTEGER_TYPES, c_int),
                 ("set_boolean", ("Boolean",), c_int), ("set_string", ("String",), c_char_p))
        for call, types, ctype in kinds:
            positions = [i for i, t in enumerate(self.types) if t in types]
            if positions:
                name = component._calls[call]
                function, instance = component._raw(name)
                function = holding_the_gil(function)
                refs = (c_uint * len(positions))(*component.value_references([self.names[i] for i in positions]))
                self.groups.append((name, function, instance, ctype, refs, positions))

    def position(self, name: str) -> int:
        """Where the parameter ``name`` is in the value lists.

        Parameters
        ----------
        name : str
            A parameter of :attr:`names`.
        """
        try:
            return self._positions[name]
        except KeyError:
            raise KeyError(f"{self.component.name}.{name} is not one of the parameters the runs set") from None

    def converted(self, name: str, value) -> object:
        """``value`` of the parameter ``name`` as the FMU is given it (its declared type).

        Parameters
        ----------
        name : str
            A parameter of :attr:`names`.
        value : float, int, bool or str
            Its value [per variable]: in the parameter's declared unit.
        """
        i = self.position(name)
        return _converted(self.labels[i], value, self.types[i])

    def convert(self, values: Mapping[str, object]) -> list:
        """The values of :attr:`names` in ``values``, as the FMU is given them (its declared types).

        Parameters
        ----------
        values : mapping
            Parameter name -> value [in the parameter's unit], every one of :attr:`names`.
        """
        return [_converted(label, values[name], kind) for label, name, kind in zip(self.labels, self.names, self.types)]

    def write(self, converted: list) -> None:
        """Set the values of :meth:`convert` (in the order of :attr:`names`).

        Parameters
        ----------
        converted : list
            Values [in the parameters' units] from :meth:`convert`.
        """
        if self.component.fmi_major != 2:
            for name, value in zip(self.names, converted):
                self.component.set_value(name, value)
            return
        for call, function, instance, ctype, refs, positions in self.groups:
            picked = [converted[i] for i in positions]
            if ctype is c_char_p:
                picked = [str(v).encode("utf-8") for v in picked]
            status = function(instance, refs, len(positions), (ctype * len(positions))(*picked))
            if status > 1:  # as FmuComponent.set_value says it
                self.component._call_failed(call, status)
