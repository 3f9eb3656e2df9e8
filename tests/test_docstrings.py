"""numpydoc over the public API of ``orthoglide_model``, ``orthoglide_control`` and ``orchestration``.

The public API is what each module of these packages lists in ``__all__`` and defines itself
(re-exports are checked where they are defined), with the public methods and properties of its
classes. For each of them:

- there is a docstring;
- every parameter of the signature is documented in a numpydoc ``Parameters`` section (for a
  class, of the class or of its ``__init__``; a dataclass may document its fields, which are its
  constructor's parameters, under ``Attributes``), and nothing is documented that the signature
  lacks;
- every real-valued parameter (its numpydoc type names ``float``, ``complex`` or an array) states
  its unit: a unit in square brackets in its description, ``[m]``, ``[m/s²]``, ``[N·s/m]``,
  ``[rad/s]``, ``[m/s² per m]``; ``[1]`` or ``[-]`` for a dimensionless quantity; ``[per column]``
  or ``[per variable]`` for values that each have the unit of their result column or FMU
  variable. Integers (counts, indices, seeds), booleans and strings carry no unit.

The docstrings are read with ``numpydoc.docscrape``, as python-control's docstring test does.
Nothing is exempt.
"""

from __future__ import annotations

import dataclasses
import importlib
import inspect
import pkgutil
import re
import warnings

import pytest
from numpydoc.docscrape import ClassDoc, FunctionDoc, NumpyDocString

PACKAGES = ("orthoglide_model", "orthoglide_control", "orchestration")

#: A unit in square brackets: SI symbols, products, quotients and powers (``m/s² per m`` for a
#: gain), "1" or "-" for dimensionless, "samples" for a count of sample periods, "per column" /
#: "per variable" for values each in the unit of its column or FMU variable; an interval such as
#: ``[0, 1]`` or a remark ``[see above]`` is no unit.
_SYMBOL = r"[A-Za-zµΩ°][A-Za-zµΩ°0-9²³⁻¹/·.^()*-]*"
UNIT = re.compile(rf"\[(1|-|samples?|per column|per variable|{_SYMBOL}( per {_SYMBOL})*)\]")
#: numpydoc types that are real-valued quantities, which must state their unit
REAL_TYPE = re.compile(r"\b(float|complex|array_like|ndarray|array|sequence of float|tuple of float)", re.I)


def modules():
    for package in PACKAGES:
        root = importlib.import_module(package)
        yield root
        for info in pkgutil.iter_modules(root.__path__, prefix=f"{package}."):
            yield importlib.import_module(info.name)


def public_objects():
    """(qualified name, object, owner class or None) of the public API, each once."""
    seen = set()
    for module in modules():
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)) or obj.__module__ != module.__name__:
                continue  # a constant, or a re-export (checked in its own module)
            if id(obj) in seen:
                continue
            seen.add(id(obj))
            qualified = f"{module.__name__}.{name}"
            yield qualified, obj, None
            if inspect.isclass(obj):
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    function = member.__func__ if isinstance(member, (staticmethod, classmethod)) else member
                    if inspect.isfunction(function) or isinstance(member, property):
                        yield f"{qualified}.{attr}", member, obj


OBJECTS = sorted(public_objects(), key=lambda item: item[0])


def signature_parameters(obj, owner) -> list[str]:
    """The parameter names a caller passes (self and cls left out; ``*args`` as ``*args``)."""
    if isinstance(obj, property):
        return []
    function = obj.__func__ if isinstance(obj, (staticmethod, classmethod)) else obj
    bound = owner is not None and not isinstance(obj, staticmethod)
    if inspect.isclass(obj):
        init = next(vars(k)["__init__"] for k in obj.__mro__ if "__init__" in vars(k))
        if not inspect.isfunction(init):
            return []  # a built-in constructor (an exception's message)
        function, bound = init, True
    names = []
    for i, p in enumerate(inspect.signature(function).parameters.values()):
        if i == 0 and bound:
            continue
        names.append({p.VAR_POSITIONAL: "*", p.VAR_KEYWORD: "**"}.get(p.kind, "") + p.name)
    return names


def documented(obj) -> list:
    """The numpydoc parameter entries of ``obj`` (a class: its own, else its __init__'s)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpydoc warns of unknown sections; the entries are what counts
        if inspect.isclass(obj):
            doc = ClassDoc(obj, config={"show_class_members": False})
            entries = list(doc["Parameters"])
            if not entries and "__init__" in vars(obj) and obj.__init__.__doc__:
                entries = list(NumpyDocString(inspect.getdoc(obj.__init__))["Parameters"])
            if not entries and dataclasses.is_dataclass(obj):
                entries = list(doc["Attributes"])
            return entries
        function = obj.fget if isinstance(obj, property) else obj
        function = function.__func__ if isinstance(function, (staticmethod, classmethod)) else function
        return list(FunctionDoc(function)["Parameters"])


def split_names(entry) -> list[str]:
    return [n.strip() for n in entry.name.split(",") if n.strip()]


def test_the_api_was_found():
    names = {q for q, _, _ in OBJECTS}
    assert {"orthoglide_model.parameters.RobotParameters", "orthoglide_control.rst.RstController",
            "orchestration.master.Master", "orchestration.component.FmuComponent.set_value"} <= names
    assert len(OBJECTS) > 150


@pytest.mark.parametrize("qualified, obj, owner", OBJECTS, ids=[q for q, _, _ in OBJECTS])
def test_public_api_is_documented_with_units(qualified, obj, owner):
    doc = inspect.getdoc(obj.fget if isinstance(obj, property) else obj)
    if inspect.isclass(obj) and dataclasses.is_dataclass(obj):
        generated = obj.__name__ + "("  # the docstring dataclasses writes when there is none
        assert doc and not doc.startswith(generated), f"{qualified} has no docstring"
    assert doc and doc.strip(), f"{qualified} has no docstring"
    wanted = signature_parameters(obj, owner)
    entries = documented(obj)
    names = [n.lstrip("*") for e in entries for n in split_names(e)]
    missing = [n for n in wanted if n.lstrip("*") not in names]
    assert not missing, f"{qualified}: parameter(s) {missing} not documented under 'Parameters'"
    if not (inspect.isclass(obj) and dataclasses.is_dataclass(obj)):  # Attributes may document more
        extra = [n for n in names if n not in [w.lstrip("*") for w in wanted]]
        assert not extra, f"{qualified}: 'Parameters' documents {extra}, which the signature lacks"
    no_unit = [n for e in entries for n in split_names(e)
               if REAL_TYPE.search(e.type or "") and not UNIT.search(" ".join(e.desc))]
    assert not no_unit, (f"{qualified}: real-valued parameter(s) {no_unit} state no unit "
                         "(a unit in brackets, [1] if dimensionless)")


def test_the_unit_rule_tells_units_from_intervals():
    assert UNIT.search("Window bounds [s], inclusive") and UNIT.search("Gain [N·s/m]")
    assert UNIT.search("relative error [1]") and UNIT.search("acceleration [m/s²]") and UNIT.search("ξ [-]")
    assert UNIT.search("feedback gain [m/s² per m]")
    assert UNIT.search("each in its column's unit [per column]")
    assert not UNIT.search("in [0, 1]") and not UNIT.search("q_ref_1..3 and [t_start, t_end]")
    assert not UNIT.search("the values [see above]")


def _undocumented(x, y):
    """Has a docstring, but not its parameters."""


def _without_unit(length):
    """Documents its parameter without a unit.

    Parameters
    ----------
    length : float
        A length.
    """


def _documented(length, count):
    """Documents both.

    Parameters
    ----------
    length : float
        A length [m].
    count : int
        How many.
    """


@pytest.mark.parametrize("function, problem", [(_undocumented, "not documented"), (_without_unit, "state no unit")])
def test_the_check_finds_what_is_missing(function, problem):
    with pytest.raises(AssertionError, match=problem):
        test_public_api_is_documented_with_units(function.__name__, function, None)
    test_public_api_is_documented_with_units("_documented", _documented, None)
