"""Parameter start values converted to, and checked against, the FMI 2.0 type an FMU declares
(or its FMI 3.0 counterpart: Float64 as Real, Int32 as Integer).

One rule for every entry point (``--param COMPONENT.NAME=VALUE`` text, scenario-file and system-JSON
values, Python callers): a value is accepted when it *is* a value of the declared type or is text that
reads as one; anything else is a :class:`ParameterTypeError` (a ``ValueError``) naming the parameter,
the value and the expected type, raised before any FMU is instantiated.

=============  =====================================================  ==========================
FMI type       accepted                                               converted to
=============  =====================================================  ==========================
Real           int or float (not bool); text such as ``0.5``, ``1e-9``  float
Integer        int in [-2³¹, 2³¹-1] (not bool); an integral float;    int
               text such as ``3``
Enumeration    as Integer                                             int
Boolean        bool; text ``true`` / ``false`` (any case)             bool
String         str                                                    str
=============  =====================================================  ==========================
"""

from __future__ import annotations

import math
from .errors import ParameterTypeError

__all__ = ["ParameterTypeError", "convert_parameter", "INT32_MIN", "INT32_MAX"]

INT32_MIN, INT32_MAX = -2 ** 31, 2 ** 31 - 1  # fmi2Integer is a C int

_EXPECTED = {
    "Real": "a number (e.g. 0.5 or 1e-9)",
    "Integer": f"an integer in [{INT32_MIN}, {INT32_MAX}]",
    "Enumeration": f"an integer in [{INT32_MIN}, {INT32_MAX}]",
    "Float64": "a number (e.g. 0.5 or 1e-9)",
    "Int32": f"an integer in [{INT32_MIN}, {INT32_MAX}]",
    "Boolean": "true or false",
    "String": "a string",
}


def _fail(label: str, value, fmi_type: str):
    expected = _EXPECTED.get(fmi_type, f"a value of the unsupported type {fmi_type}")
    raise ParameterTypeError(f"parameter {label} = {value!r} does not fit its FMI type {fmi_type}: "
                             f"expected {expected}")


def _integer(label: str, value, fmi_type: str) -> int:
    if isinstance(value, str):
        try:
            number = int(value.strip())
        except ValueError:
            _fail(label, value, fmi_type)
    elif isinstance(value, bool):
        _fail(label, value, fmi_type)
    elif isinstance(value, int):
        number = value
    elif isinstance(value, float) and math.isfinite(value) and value.is_integer():
        number = int(value)
    else:
        _fail(label, value, fmi_type)
    if not INT32_MIN <= number <= INT32_MAX:
        _fail(label, value, fmi_type)
    return number


def convert_parameter(label: str, value, fmi_type: str):
    """``value`` as the Python value of ``fmi_type`` for the FMI setter, or :class:`ParameterTypeError`.

    Parameters
    ----------
    label : str
        How the message names the parameter, e.g. ``"plant.seed"``.
    value : object
        The value given (text from a command line, a JSON value, a Python value).
    fmi_type : {"Real", "Integer", "Enumeration", "Boolean", "String"}
        The type declared in the FMU's modelDescription.xml.

    Examples
    --------
    >>> convert_parameter("plant.seed", "3", "Integer"), convert_parameter("plant.gravity", "9.81", "Real")
    (3, 9.81)
    >>> convert_parameter("plant.seed", "abc", "Integer")
    Traceback (most recent call last):
    ...
    orchestration.errors.ParameterTypeError: parameter plant.seed = 'abc' does not fit its FMI type Integer: expected an integer in [-2147483648, 2147483647]
    """
    if fmi_type in ("Real", "Float64"):
        if isinstance(value, str):
            try:
                return float(value.strip())
            except ValueError:
                _fail(label, value, fmi_type)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            _fail(label, value, fmi_type)
        return float(value)
    if fmi_type in ("Integer", "Enumeration", "Int32"):
        return _integer(label, value, fmi_type)
    if fmi_type == "Boolean":
        if isinstance(value, bool):
            return value
        if isinstance(value, str) and value.strip().lower() in ("true", "false"):
            return value.strip().lower() == "true"
        _fail(label, value, fmi_type)
    if fmi_type == "String":
        if not isinstance(value, str):
            _fail(label, value, fmi_type)
        return value
    _fail(label, value, fmi_type)
