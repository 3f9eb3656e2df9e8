"""FMI 3.0 co-simulation builds of the native FMUs: ``fmus/native-fmi3/<id>.fmu``.

Same model C code as the FMI 2 twins (``native/<model>/``, ``native/common/``), compiled with the
FMI 3 layer ``native/fmi3/fmi3_layer.c`` instead of the FMI 2 one. The interface comes from the
same pythonfmu twin (:func:`native_fmus.interface.read_interface`) and is written as an FMI 3.0
modelDescription by :func:`fmi3_model_description`:

- Real -> Float64, Integer -> Int32, Boolean and String kept; names, value references,
  descriptions, causality, variability, initial, start, min, max and units unchanged;
- the independent variable ``time`` [s] is added with the next free value reference (FMI 3.0
  requires exactly one variable with causality="independent");
- ModelStructure: ``<Output>`` and ``<InitialUnknown>`` by value reference with the twin's
  dependencies (FMI 2 indices translated to value references);
- ``sources/buildDescription.xml`` (FMI 3.0 §2.5) lists the C files, replacing FMI 2's
  ``<SourceFiles>``; binaries in ``binaries/<platform>`` for every target of
  :data:`native_fmus.platforms.FMI3_TARGETS` (x86_64-linux, aarch64-linux, x86_64-windows,
  x86_64-darwin, aarch64-darwin).

A failed build leaves the previous FMI 3 FMUs untouched; every FMU must pass
``fmpy.validation.validate_fmu`` before it replaces one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Iterable
from xml.etree import ElementTree as ET

from .build import FmiVariant, NativeBuildError, build_native_fmu, build_native_fmus
from .compiler import COMMON_FLAGS, compiler_line
from .interface import Interface
from .models import NativeModel
from .platforms import FMI3_TARGETS, binaries_section

__all__ = ["FMI3_HEADERS", "FMI3_FOLDER", "FMI3_PLATFORMS", "FMI3", "fmi3_model_description", "build_description",
           "build_native_fmi3_fmu", "build_native_fmi3_fmus", "TIME_VARIABLE"]

FMI3_HEADERS = ("fmi3Functions.h", "fmi3FunctionTypes.h", "fmi3PlatformTypes.h")
FMI3_FOLDER = "native-fmi3"  # default output folder, beside fmus/native (the FMI 2 builds)
FMI3_PLATFORMS = tuple(t.folder for t in FMI3_TARGETS)  # FMI 3.0 platform tuples of the binaries
TIME_VARIABLE = "time"
_SHARED_FOLDERS = ("include", "fmi3", "common")
_TYPES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean", "String": "String"}
_TYPED_ATTRIBUTES = ("declaredType", "quantity", "unit", "displayUnit", "relativeQuantity", "min", "max",
                     "nominal", "unbounded", "start")
# FMI 2 CoSimulation attributes with an FMI 3 counterpart (FMI 3 spells FMUState with a capital S)
_CS_ATTRIBUTES = {"modelIdentifier": "modelIdentifier", "needsExecutionTool": "needsExecutionTool",
                  "canBeInstantiatedOnlyOncePerProcess": "canBeInstantiatedOnlyOncePerProcess",
                  "canGetAndSetFMUstate": "canGetAndSetFMUState", "canSerializeFMUstate": "canSerializeFMUState",
                  "providesDirectionalDerivative": "providesDirectionalDerivatives",
                  "canHandleVariableCommunicationStepSize": "canHandleVariableCommunicationStepSize",
                  "maxOutputDerivativeOrder": "maxOutputDerivativeOrder"}


def _variable_element(scalar: ET.Element) -> ET.Element:
    """One FMI 2 ScalarVariable as the FMI 3 typed element (Float64, Int32, Boolean, String)."""
    typed = scalar[0]
    if typed.tag not in _TYPES:
        raise NativeBuildError(f"variable {scalar.get('name')}: type {typed.tag} has no FMI 3 build")
    element = ET.Element(_TYPES[typed.tag])
    for name in ("name", "valueReference", "description", "causality", "variability", "initial"):
        if scalar.get(name) is not None:
            element.set(name, scalar.get(name))
    for name in _TYPED_ATTRIBUTES:
        value = typed.get(name)
        if value is None:
            continue
        if typed.tag == "String" and name == "start":
            ET.SubElement(element, "Start", value=value)  # FMI 3: a String's start is an element
        else:
            element.set(name, value)
    return element


def _unknown(tag: str, unknown: ET.Element, vr_of_index: dict[int, str]) -> ET.Element:
    """An FMI 2 ``<Unknown index=...>`` as FMI 3 ``<Output|InitialUnknown valueReference=...>``."""
    element = ET.Element(tag, valueReference=vr_of_index[int(unknown.get("index"))])
    dependencies = unknown.get("dependencies")
    if dependencies is not None:  # absent: depends on every known (same meaning in FMI 2 and 3)
        element.set("dependencies", " ".join(vr_of_index[int(i)] for i in dependencies.split()))
        if unknown.get("dependenciesKind") is not None:
            element.set("dependenciesKind", unknown.get("dependenciesKind"))
    return element


def fmi3_model_description(interface: Interface, token: str, generation_tool: str,
                           generation_date_and_time: str) -> bytes:
    """The FMI 3.0 modelDescription of the native build of ``interface`` (see the module doc), with
    its own ``instantiationToken`` (``token``) and date (``generation_date_and_time``)."""
    twin = interface.root
    root = ET.Element("fmiModelDescription")
    root.set("fmiVersion", "3.0")
    for name, value in twin.attrib.items():
        if name not in ("fmiVersion", "guid", "numberOfEventIndicators", "generationTool"):
            root.set(name, value)
    root.set("instantiationToken", token)
    root.set("generationTool", generation_tool)
    root.set("generationDateAndTime", generation_date_and_time)
    cs = ET.SubElement(root, "CoSimulation")
    for fmi2_name, fmi3_name in _CS_ATTRIBUTES.items():
        if twin.find("CoSimulation").get(fmi2_name) is not None:
            cs.set(fmi3_name, twin.find("CoSimulation").get(fmi2_name))
    cs.set("needsExecutionTool", "false")
    cs.set("hasEventMode", "false")
    cs.set("providesIntermediateUpdate", "false")
    cs.set("mightReturnEarlyFromDoStep", "false")
    units = twin.find("UnitDefinitions")
    units = ET.fromstring(ET.tostring(units)) if units is not None else ET.Element("UnitDefinitions")
    if not any(u.get("name") == "s" for u in units):
        ET.SubElement(ET.SubElement(units, "Unit", name="s"), "BaseUnit", s="1")
    root.append(units)
    if twin.find("TypeDefinitions") is not None:
        raise NativeBuildError(f"{interface.model_identifier}: TypeDefinitions have no FMI 3 translation yet")
    categories = twin.find("LogCategories")
    if categories is not None:
        categories = ET.fromstring(ET.tostring(categories))
        for category in categories:
            if category.get("description"):
                category.set("description", category.get("description").replace("fmi2", "fmi3"))
        root.append(categories)
    if twin.find("DefaultExperiment") is not None:
        root.append(ET.fromstring(ET.tostring(twin.find("DefaultExperiment"))))
    variables = ET.SubElement(root, "ModelVariables")
    scalars = twin.find("ModelVariables").findall("ScalarVariable")
    for scalar in scalars:
        variables.append(_variable_element(scalar))
    ET.SubElement(variables, "Float64", name=TIME_VARIABLE, valueReference=str(len(scalars)),
                  causality="independent", variability="continuous", unit="s",
                  description="Simulation time [s] (the independent variable FMI 3.0 requires)")
    vr_of_index = {i + 1: s.get("valueReference") for i, s in enumerate(scalars)}
    structure = ET.SubElement(root, "ModelStructure")
    twin_structure = twin.find("ModelStructure")
    for unknown in twin_structure.findall("Outputs/Unknown"):
        structure.append(_unknown("Output", unknown, vr_of_index))
    for unknown in twin_structure.findall("InitialUnknowns/Unknown"):
        structure.append(_unknown("InitialUnknown", unknown, vr_of_index))
    ET.indent(root, space="\t")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def build_description(model_identifier: str, c_files: list[str]) -> bytes:
    """``sources/buildDescription.xml``: one C99 source set, include directory ``.``, libm."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    configuration = ET.SubElement(root, "BuildConfiguration", modelIdentifier=model_identifier,
                                  description="C99; all sources in this folder (see README.txt)")
    files = ET.SubElement(configuration, "SourceFileSet", language="C99",
                          compilerOptions=" ".join(COMMON_FLAGS))
    for name in c_files:
        ET.SubElement(files, "SourceFile", name=name)
    ET.SubElement(files, "IncludeDirectory", name=".")
    ET.SubElement(configuration, "Library", name="m", description="the C maths library (not on Windows)")
    ET.indent(root, space="\t")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def _readme(model_identifier: str, c_files: list[str]) -> str:
    return f"""C99 sources of the native FMI 3.0 FMU {model_identifier} (orthoglide-fmi).

Rebuild the binary of your machine from this folder with your own C compiler (no other file is
needed; it then needs the glibc of your machine; on aarch64 put it in binaries/aarch64-linux):

    {compiler_line(model_identifier)}
    mkdir -p ../binaries/x86_64-linux && mv {model_identifier}.so ../binaries/x86_64-linux/

{binaries_section(FMI3_TARGETS, model_identifier)}
The darwin binaries were compiled and checked (Mach-O architecture, libSystem only, exactly the
fmi3* functions exported besides the two image symbols zig's linker adds to every dylib) but
never run: no Mac was at hand. On a Mac, the cc line above with -o {model_identifier}.dylib
rebuilds them.

buildDescription.xml lists the same files for tools that build FMUs from source.
Files: variables.h is generated from the pythonfmu twin's modelDescription.xml, robot_parameters.h
from the robot's parameter declaration (orthoglide_model.parameters); model.h is the
contract between the model (model.c, model_state.h) and the FMI 3 layer (fmi3_layer.c, over
the version-independent instance of fmi_instance.c); the
fmi3*.h headers are the FMI 3.0 standard headers (Modelica Association, 2-clause BSD) as shipped
with FMPy. C files: {', '.join(c_files)}.
"""


def _build_description_file(model_identifier: str, c_files: list[str], sources: Path) -> None:
    (sources / "buildDescription.xml").write_bytes(build_description(model_identifier, c_files))


def _description(interface: Interface, token: str, c_files: list[str], date: str) -> bytes:
    return fmi3_model_description(interface, token, "orthoglide-fmi native_fmus (C99, FMI 3.0 layer)", date)


FMI3 = FmiVariant("FMI 3", FMI3_FOLDER, _SHARED_FOLDERS, FMI3_HEADERS, FMI3_TARGETS, _readme, _description,
                  extra_sources=_build_description_file, build_info=(("fmi_version", "3.0"),))


def build_native_fmi3_fmu(model: NativeModel, python_fmu: Path, dest: Path, native_hash: str,
                          win64: bool = True, epoch: int | None = None) -> Path:
    """Build the FMI 3.0 FMU ``dest/<id>.fmu`` from the twin ``python_fmu``, dated ``epoch`` [s]
    (default :func:`native_fmus.reproducible.source_date_epoch`); returns its path."""
    return build_native_fmu(model, python_fmu, dest, native_hash, win64, FMI3, epoch)


def build_native_fmi3_fmus(python_fmu_dir: Path | str = "fmus", out_dir: Path | str | None = None,
                           only: Iterable[str] | None = None, win64: bool = True,
                           progress: Callable[[str], None] = print) -> dict:
    """Build the FMI 3.0 native FMUs of the pythonfmu twins in ``python_fmu_dir`` into ``out_dir``
    (default ``<python_fmu_dir>/native-fmi3``) and write ``manifest.json`` there."""
    return build_native_fmus(python_fmu_dir, out_dir, only, win64, progress, FMI3)
