"""The interface of a native FMU, read from its pythonfmu twin's modelDescription.xml.

The native FMU must expose exactly the variables of the Python flavour (names, value references,
causality, variability, units, ranges, descriptions, start values, output dependencies). Both the
generated C header ``variables.h`` (:func:`variables_header`) and the native modelDescription
(:func:`native_model_description`) are derived from the twin's XML, so they cannot drift from it.
"""

from __future__ import annotations

import math
import uuid
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Optional
from xml.etree import ElementTree as ET

__all__ = ["Variable", "Interface", "read_interface", "variables_header", "native_model_description"]

_C_CAUSALITY = {"parameter": "MODEL_PARAMETER", "input": "MODEL_INPUT", "output": "MODEL_OUTPUT",
                "local": "MODEL_LOCAL", "calculatedParameter": "MODEL_LOCAL"}
_C_VARIABILITY = {"fixed": "MODEL_FIXED", "tunable": "MODEL_TUNABLE", "discrete": "MODEL_DISCRETE",
                  "continuous": "MODEL_CONTINUOUS", "constant": "MODEL_FIXED"}


@dataclass(frozen=True)
class Variable:
    """One ScalarVariable of the twin (the FMI defaults filled in)."""

    name: str
    value_reference: int
    type: str  # Real, Integer, Boolean, String
    causality: str
    variability: str
    start: Optional[str]
    min: Optional[str]
    max: Optional[str]
    unit: Optional[str]


@dataclass(frozen=True)
class Interface:
    """The twin's modelDescription as an element tree plus its variables in document order."""

    model_identifier: str
    root: ET.Element
    variables: tuple[Variable, ...]
    source_hash: str


def read_interface(python_fmu: Path | str) -> Interface:
    """Read the modelDescription and the recorded source hash of a pythonfmu FMU."""
    import json

    with zipfile.ZipFile(python_fmu) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
        try:
            info = json.loads(archive.read("resources/orthoglide_build.json"))
        except KeyError:
            raise ValueError(f"{python_fmu} has no resources/orthoglide_build.json: "
                             "not an FMU of `orthoglide build`") from None
    identifier = root.find("CoSimulation").get("modelIdentifier")
    variables = []
    for element in root.find("ModelVariables").findall("ScalarVariable"):
        typed = element[0]
        causality = element.get("causality", "local")
        default_variability = "continuous" if typed.tag == "Real" else "discrete"
        variables.append(Variable(
            name=element.get("name"),
            value_reference=int(element.get("valueReference")),
            type=typed.tag,
            causality=causality,
            variability=element.get("variability", default_variability),
            start=typed.get("start"),
            min=typed.get("min"),
            max=typed.get("max"),
            unit=typed.get("unit"),
        ))
    vrs = [v.value_reference for v in variables]
    if sorted(vrs) != list(range(len(vrs))):
        raise ValueError(f"{python_fmu}: value references {vrs} are not 0..{len(vrs) - 1}")
    return Interface(identifier, root, tuple(variables), info["source_hash"])


def state_token(model_identifier: str, source_hash: str) -> str:
    """The state token of a model's FMU states: the one its pythonfmu twin computes at run time
    (:attr:`fmu_support.state_access.StateAccess.state_token`), uuid5 of model name and source hash."""
    from fmu_support.state_access import STATE_NAMESPACE

    return str(uuid.uuid5(STATE_NAMESPACE, f"{model_identifier}:{source_hash}"))


def _c_string(text: str) -> str:
    escaped = text.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n")
    return f'"{escaped}"'


def _c_real(text: Optional[str], default: str) -> str:
    if text is None:
        return default
    value = float(text)
    if math.isinf(value):
        return "HUGE_VAL" if value > 0 else "(-HUGE_VAL)"
    return repr(value)


def _bound_text(text: Optional[str], kind: str, default: str) -> str:
    """The bound as the Python flavour prints it (repr of the float, or of the int)."""
    if text is None:
        return default
    return repr(float(text)) if kind == "Real" else str(int(text))


def _unit_text(unit: Optional[str]) -> str:
    return f" {unit}" if unit and unit != "1" else ""


def variables_header(interface: Interface, token: str) -> str:
    """The generated ``variables.h`` of one model (see native/include/model.h)."""
    rows: dict[str, list[str]] = {"Real": [], "Integer": [], "Boolean": [], "String": []}
    for v in sorted(interface.variables, key=lambda v: v.value_reference):
        head = f"{v.value_reference}, {v.name}, {_C_CAUSALITY[v.causality]}, {_C_VARIABILITY[v.variability]}"
        if v.type == "Real":
            row = (f"{head}, {_c_real(v.start, '0.0')}, {_c_real(v.min, '(-HUGE_VAL)')}, "
                   f"{_c_real(v.max, 'HUGE_VAL')}, {_c_string(_bound_text(v.min, 'Real', '-inf'))}, "
                   f"{_c_string(_bound_text(v.max, 'Real', 'inf'))}, {_c_string(_unit_text(v.unit))}")
        elif v.type == "Integer":
            row = (f"{head}, {int(v.start or 0)}, {int(v.min) if v.min else 'INT_MIN'}, "
                   f"{int(v.max) if v.max else 'INT_MAX'}, {_c_string(_bound_text(v.min, 'Integer', '-inf'))}, "
                   f"{_c_string(_bound_text(v.max, 'Integer', 'inf'))}, {_c_string(_unit_text(v.unit))}")
        elif v.type == "Boolean":
            row = f"{head}, {1 if (v.start or 'false') in ('true', '1') else 0}"
        elif v.type == "String":
            row = f"{head}, {_c_string(v.start or '')}"
        else:
            raise ValueError(f"{interface.model_identifier}.{v.name}: type {v.type} is not supported")
        rows[v.type].append(f"    X({row})")

    def table(macro: str, lines: list[str]) -> str:
        return f"#define {macro}(X) \\\n" + " \\\n".join(lines) + "\n" if lines else f"#define {macro}(X)\n"

    name = interface.model_identifier
    return "\n".join([
        f"/* variables.h of {name}: GENERATED by src/native_fmus from the pythonfmu twin's",
        " * modelDescription.xml. Do not edit; see native/include/model.h for the tables. */",
        "#ifndef ORTHOGLIDE_VARIABLES_H",
        "#define ORTHOGLIDE_VARIABLES_H",
        "#include <limits.h>",
        "#include <math.h>",
        "",
        f"#define MODEL_IDENTIFIER {name}",
        f"#define MODEL_NAME {_c_string(name)}",
        f"#define MODEL_TOKEN {_c_string(token)}",
        f"#define MODEL_SOURCE_HASH {_c_string(interface.source_hash)}",
        "/* the state token of the pythonfmu twin (uuid5 of its model name and source hash): the identity",
        " * of the model's FMU states */",
        f"#define MODEL_STATE_TOKEN {_c_string(state_token(interface.model_identifier, interface.source_hash))}",
        f"#define MODEL_N_VARIABLES {len(interface.variables)}",
        "",
        table("MODEL_REALS", rows["Real"]),
        table("MODEL_INTEGERS", rows["Integer"]),
        table("MODEL_BOOLEANS", rows["Boolean"]),
        table("MODEL_STRINGS", rows["String"]),
        "#endif",
        "",
    ])


def native_model_description(interface: Interface, token: str, source_files: list[str],
                             generation_tool: str, generation_date_and_time: str) -> bytes:
    """The native FMU's modelDescription: the twin's, with its own GUID (``token``), tool, date
    (``generation_date_and_time``, :func:`native_fmus.reproducible.generation_date_and_time`) and
    source list.

    Everything that describes the interface (variables, units, ranges, descriptions, start values,
    ModelStructure, DefaultExperiment, capability flags) is kept; ``needsExecutionTool`` becomes
    false (the FMU needs no Python) and ``<SourceFiles>`` lists the C sources (FMI 2.0 §4.3.1).
    """
    root = ET.fromstring(ET.tostring(interface.root))
    root.set("guid", token)
    root.set("generationTool", generation_tool)
    root.set("generationDateAndTime", generation_date_and_time)
    cs = root.find("CoSimulation")
    cs.set("needsExecutionTool", "false")
    for old in cs.findall("SourceFiles"):
        cs.remove(old)
    files = ET.SubElement(cs, "SourceFiles")
    for name in source_files:
        ET.SubElement(files, "File", name=name)
    ET.indent(root, space="\t")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"
