"""SSP 1.0 export of a scenario: the system that ``orthoglide run`` simulates, as a package that
third-party co-simulation hosts (ecos, libcosim, FMPy's ``simulate_ssp``, OMSimulator) load.

Layout of the ``.ssp`` (a zip archive)::

    SystemStructure.ssd            components, connectors (with units), connections, units,
                                   default experiment (+ OSP fixed-step annotation: the step size)
    resources/<Model>.fmu          the FMUs, unchanged
    resources/<component>.ssv      one SSV parameter set per component, all named ``default``,
                                   bound to its component in the SSD (``ssd:ParameterBinding``)

The parameter values are exactly the start values :func:`orthoglide.simulation.scenarios.build_system`
gives our master, for the exchange scheme of the host the SSP targets. ecos, libcosim and
FMPy's ``simulate_ssp`` are all Jacobi hosts (docs/design.md §6), so the export sets the controllers'
``loop_delay_steps`` to 1 (and one more sample of reference preview), i.e. it describes
``orthoglide run --exchange jacobi``. A ``--param controller.loop_delay_steps=0`` override is
kept (it is how the documentation shows what the wrong design does in such a host).

FMI 3.0 FMUs (``--fmus fmus/native-fmi3``) get SSP 1.0 types (:data:`SSP_TYPES`: Float64 -> Real,
Int32 -> Integer); a host that cannot load them is refused (:mod:`.hosts.fmi_versions`).

The XML prefixes ``ssd:``, ``ssc:``, ``ssv:`` and ``osp:`` are the ones the SSP standard uses;
ecos and libcosim match element names literally, so they must not be renamed.
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Mapping
from xml.sax.saxutils import quoteattr

from fmpy import read_model_description

from ..simulation.scenarios import SAMPLE_TIME, Scenario, build_system
from ..errors import SspError
from .ssp_archive import write_ssp_archive

__all__ = ["HOSTS", "HOST_EXCHANGE", "export_ssp", "read_ssp", "SspSystem", "SspError", "PARAMETER_SET"]

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
}
#: the exchange scheme of each supported host (docs/design.md §6; measured, see docs/hosts/)
HOST_EXCHANGE = {"ecos": "jacobi", "libcosim": "jacobi", "fmpy-ssp": "jacobi"}
HOSTS = tuple(HOST_EXCHANGE)
PARAMETER_SET = "default"
ORTHOGLIDE_ANNOTATION = "org.orthoglide-fmi.export"
OSP_ANNOTATION = "com.opensimulationplatform"
_BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class SspComponent:
    name: str
    source: str  # path inside the archive, e.g. resources/GpcController.fmu
    parameters: Mapping[str, tuple[str, object]]  # name -> (FMI type, value) of the bound set
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]  # every Real output declared as a connector


@dataclass(frozen=True)
class SspSystem:
    """What a host driver needs from an exported SSP."""

    path: Path
    components: tuple[SspComponent, ...]
    connections: tuple[tuple[str, str, str, str], ...]  # (src comp, src var, dst comp, dst var)
    start_time: float
    stop_time: float
    step_size: float
    export: dict = field(default_factory=dict)  # our annotation: host, exchange, scenario

    def component(self, name: str) -> SspComponent:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(name)

    @property
    def columns(self) -> list[str]:
        """Result columns in our CSV order (``time`` excluded)."""
        return [f"{c.name}.{o}" for c in self.components for o in c.outputs]

    @property
    def steps(self) -> int:
        return round((self.stop_time - self.start_time) / self.step_size)


# -- writing ------------------------------------------------------------------------------------
#: SSP 1.0 connector/parameter type of each FMI 2.0 and FMI 3.0 variable type. SSP 1.0 knows
#: Real, Integer, Boolean, String, Enumeration and Binary only (SystemStructureCommon.xsd):
#: FMI 3.0's sized types map to the class they belong to. An ssc:Enumeration needs an
#: ssd:Enumerations entry, so an enumeration is written as the Integer it is on the wire.
SSP_TYPES = {"Real": "Real", "Float64": "Real", "Float32": "Real",
             "Integer": "Integer", "Enumeration": "Integer",
             **{f"{sign}Int{bits}": "Integer" for sign in ("", "U") for bits in (8, 16, 32, 64)},
             "Boolean": "Boolean", "String": "String", "Binary": "Binary"}
_INT32 = (-2**31, 2**31 - 1)  # the range of SSP 1.0's Integer (xs:int)


def _ssp_type(fmi_type: str, where: str) -> str:
    """The SSP 1.0 type of an FMI variable type; :class:`SspError` for one SSP 1.0 cannot carry."""
    try:
        return SSP_TYPES[fmi_type]
    except KeyError:
        raise SspError(f"{where} is an FMI {fmi_type}, which SSP 1.0 has no type for (it knows "
                       "Real, Integer, Boolean, String, Enumeration, Binary)") from None


def _format(ssp_type: str, value: object, where: str) -> str:
    """``value`` as the ``value`` attribute of an SSV parameter of ``ssp_type``."""
    if ssp_type == "Real":
        value = float(value)
        if not math.isfinite(value):
            raise SspError(f"{where} = {value!r} is not finite")
        return repr(value)
    if ssp_type == "Integer":
        value = int(value)
        if not _INT32[0] <= value <= _INT32[1]:
            raise SspError(f"{where} = {value} is outside SSP 1.0's Integer range [{_INT32[0]}, {_INT32[1]}]")
        return str(value)
    if ssp_type == "Boolean":
        return "true" if bool(value) else "false"
    if ssp_type == "Binary":
        return bytes(value).hex() if isinstance(value, (bytes, bytearray)) else str(value)
    return str(value)


def _type_element(prefix: str, ssp_type: str, attrs: Mapping[str, str]) -> str:
    text = "".join(f" {k}={quoteattr(v)}" for k, v in attrs.items() if v is not None)
    return f"<{prefix}:{ssp_type}{text}/>"


def _ssv(name: str, parameters: Mapping[str, object], variables: Mapping) -> str:
    lines = ['<?xml version="1.0" encoding="UTF-8"?>',
             f'<ssv:ParameterSet xmlns:ssv="{NS["ssv"]}" xmlns:ssc="{NS["ssc"]}" version="1.0" '
             f'name="{PARAMETER_SET}">',
             "  <ssv:Parameters>"]
    for pname, value in parameters.items():
        var = variables[pname]
        kind = _ssp_type(var.type, f"{name}.{pname}")
        attrs = {"value": _format(kind, value, f"parameter {name}.{pname}")}
        if kind == "Real" and var.unit:
            attrs["unit"] = var.unit
        lines.append(f"    <ssv:Parameter name={quoteattr(pname)}>{_type_element('ssv', kind, attrs)}"
                     "</ssv:Parameter>")
    lines += ["  </ssv:Parameters>", "</ssv:ParameterSet>", ""]
    return "\n".join(lines)


def _unit_xml(unit) -> str:
    base = unit.baseUnit
    attrs = {}
    if base is not None:
        for key in _BASE_UNITS:
            exponent = getattr(base, key, 0) or 0
            if exponent:
                attrs[key] = str(int(exponent))
        if getattr(base, "factor", 1.0) not in (None, 1.0):
            attrs["factor"] = repr(float(base.factor))
        if getattr(base, "offset", 0.0) not in (None, 0.0):
            attrs["offset"] = repr(float(base.offset))
    text = "".join(f" {k}={quoteattr(v)}" for k, v in attrs.items())
    return f"    <ssc:Unit name={quoteattr(unit.name)}><ssc:BaseUnit{text}/></ssc:Unit>"


def export_ssp(scenario: Scenario, out: str | Path, host: str = "ecos") -> Path:
    """Write the SSP of ``scenario`` for ``host`` (one of :data:`HOSTS`) to ``out``.

    The scenario's exchange is replaced by the host's (all supported hosts are Jacobi), which
    selects the controllers' one-sample-delay designs; explicit ``params`` still win.

    Returns
    -------
    Path
        ``out``.
    """
    if host not in HOST_EXCHANGE:
        raise SspError(f"host = {host!r}; supported: {', '.join(HOSTS)}")
    out = Path(out)
    if out.suffix != ".ssp":
        raise SspError(f"{out}: the file name must end in .ssp (hosts select the loader by suffix)")
    scenario = scenario.replace(exchange=HOST_EXCHANGE[host])
    spec, stop = build_system(scenario)
    mds = {c.name: read_model_description(str(c.path)) for c in spec.components}
    from .hosts.fmi_versions import refusal

    reason = refusal(host, {Path(c.path).name: mds[c.name].fmiVersion for c in spec.components}, HOSTS)
    if reason:
        raise SspError(f"--host {host}: {reason}")
    sources: dict[str, str] = {}
    for c in spec.components:
        source = f"resources/{Path(c.path).name}"
        if source in sources.values() and sources.get(c.name) != source:
            others = [n for n, s in sources.items() if s == source]
            raise SspError(f"components {others + [c.name]} use FMUs with the same file name "
                           f"{Path(c.path).name}: rename one")
        sources[c.name] = source

    units: dict[str, object] = {}
    connected_inputs = {(con.dst_component, con.dst_variable) for con in spec.connections}
    elements = []
    for c in spec.components:
        md = mds[c.name]
        variables = {v.name: v for v in md.modelVariables}
        for u in md.unitDefinitions:
            units.setdefault(u.name, u)
        connectors = []
        for v in md.modelVariables:
            real = SSP_TYPES.get(v.type) == "Real"
            if v.causality == "input" and (c.name, v.name) in connected_inputs:
                kind = "input"
            elif v.causality == "output" and real:
                kind = "output"
            elif v.causality == "parameter" and v.name in c.parameters:
                kind = "parameter"
            else:
                continue
            attrs = {"unit": v.unit} if real and v.unit else {}
            if v.unit and v.unit not in units:
                raise SspError(f"{c.path}: variable {v.name} has unit {v.unit!r} without a UnitDefinition")
            ssp_type = _ssp_type(v.type, f"{c.path}: variable {v.name}")
            connectors.append(f'        <ssd:Connector name={quoteattr(v.name)} kind="{kind}">'
                              f"{_type_element('ssc', ssp_type, attrs)}</ssd:Connector>")
        elements.append(
            f'    <ssd:Component name="{c.name}" type="application/x-fmu-sharedlibrary" '
            f'source={quoteattr(sources[c.name])}>\n'
            "      <ssd:Connectors>\n" + "\n".join(connectors) + "\n      </ssd:Connectors>\n"
            "      <ssd:ParameterBindings>\n"
            f'        <ssd:ParameterBinding type="application/x-ssp-parameter-set" '
            f'source="resources/{c.name}.ssv"/>\n'
            "      </ssd:ParameterBindings>\n"
            "    </ssd:Component>")
    connections = [
        f'      <ssd:Connection startElement="{con.src_component}" startConnector={quoteattr(con.src_variable)} '
        f'endElement="{con.dst_component}" endConnector={quoteattr(con.dst_variable)}/>'
        for con in spec.connections]
    export_meta = {"host": host, "exchange": scenario.exchange, "step_size_s": SAMPLE_TIME,
                   "loop_delay_steps": spec.component("controller").parameters.get("loop_delay_steps"),
                   "scenario": {"controller": scenario.controller, "trajectory": scenario.trajectory,
                                "max_acceleration": scenario.max_acceleration, "size": scenario.size,
                                "noise_variance": scenario.noise_variance, "seed": scenario.seed,
                                "load_mass": scenario.load_mass, "load_time": scenario.load_time,
                                "uncertainty": scenario.uncertainty, "stop_time": stop,
                                "params": dict(scenario.params)}}
    ssd = "\n".join([
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription xmlns:ssd="{NS["ssd"]}" xmlns:ssc="{NS["ssc"]}" '
        f'xmlns:ssv="{NS["ssv"]}" xmlns:osp="{NS["osp"]}" version="1.0" name="orthoglide" '
        'generationTool="orthoglide-fmi export-ssp">',
        '  <ssd:System name="orthoglide" description="Orthoglide position control: trajectory -> '
        'controller -> plant (standard controller I/O)">',
        "    <ssd:Elements>",
        *("  " + e.replace("\n", "\n  ") for e in elements),
        "    </ssd:Elements>",
        "    <ssd:Connections>",
        *connections,
        "    </ssd:Connections>",
        "  </ssd:System>",
        "  <ssd:Units>",
        *(_unit_xml(units[name]) for name in sorted(units)),
        "  </ssd:Units>",
        f'  <ssd:DefaultExperiment startTime="0.0" stopTime="{stop!r}">',
        "    <ssd:Annotations>",
        f'      <ssc:Annotation type="{OSP_ANNOTATION}">',
        f'        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{SAMPLE_TIME!r}"/></osp:Algorithm>',
        "      </ssc:Annotation>",
        f'      <ssc:Annotation type="{ORTHOGLIDE_ANNOTATION}">',
        f"        <orthoglide-export>{_escape(json.dumps(export_meta, sort_keys=True))}</orthoglide-export>",
        "      </ssc:Annotation>",
        "    </ssd:Annotations>",
        "  </ssd:DefaultExperiment>",
        "</ssd:SystemStructureDescription>",
        ""])

    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = out.with_name(f".{out.name}.tmp")
    try:
        parameter_sets = {c.name: _ssv(c.name, c.parameters, {v.name: v for v in mds[c.name].modelVariables})
                          for c in spec.components}
        write_ssp_archive(tmp, ssd, parameter_sets, {c.name: (sources[c.name], Path(c.path)) for c in spec.components})
        tmp.replace(out)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return out


def _escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


# -- reading ------------------------------------------------------------------------------------
def _convert(fmi_type: str, raw: str | None, where: str):
    try:
        if fmi_type == "Real":
            return float(raw)
        if fmi_type in ("Integer", "Enumeration"):
            return int(raw)
        if fmi_type == "Boolean":
            if raw not in ("true", "false", "1", "0"):
                raise ValueError(raw)
            return raw in ("true", "1")
        return "" if raw is None else raw
    except (TypeError, ValueError):
        raise SspError(f"{where}: value {raw!r} is not a valid {fmi_type}") from None


def read_ssp(path: str | Path, validate: bool = True) -> SspSystem:
    """Read an SSP (ours or any flat SSP 1.0 of co-simulation FMUs) into an :class:`SspSystem`.

    ``validate`` checks the SSD against the SSP schema (FMPy's ``read_ssd(..., validate=True)``).
    Raises :class:`SspError` for a missing, corrupted or unsupported file.
    """
    from lxml import etree
    from fmpy.ssp.ssd import Component, read_ssd

    path = Path(path)
    if not path.is_file():
        raise SspError(f"{path}: no such file")
    try:
        with zipfile.ZipFile(path) as zf:
            names = set(zf.namelist())
            if "SystemStructure.ssd" not in names:
                raise SspError(f"{path}: no SystemStructure.ssd in the archive")
            root = etree.parse(io.BytesIO(zf.read("SystemStructure.ssd"))).getroot()
        ssd = read_ssd(str(path), validate=validate)
    except SspError:
        raise
    except zipfile.BadZipFile as err:
        raise SspError(f"{path}: not a zip archive ({err})") from None
    except Exception as err:  # FMPy raises plain Exceptions (schema, XML, missing resources)
        raise SspError(f"{path}: not a valid SSP: {err}") from None

    components = []
    for element in ssd.system.elements:
        if not isinstance(element, Component):
            raise SspError(f"{path}: element {element.name!r} is not a component (nested systems and "
                           "signal dictionaries are not supported)")
        if element.source not in names:
            raise SspError(f"{path}: component {element.name!r}: source {element.source!r} is not in the archive")
        parameters: dict[str, tuple[str, object]] = {}
        for binding in element.parameterBindings:
            for pset in binding.parameterValues:
                for p in pset.parameters:
                    parameters[p.name] = (p.type, _convert(p.type, p.value, f"{path}: {element.name}.{p.name}"))
        inputs = tuple(c.name for c in element.connectors if c.kind == "input")
        outputs = tuple(c.name for c in element.connectors if c.kind == "output")
        components.append(SspComponent(element.name, element.source, parameters, inputs, outputs))
    connections = tuple((c.startElement, c.startConnector, c.endElement, c.endConnector)
                        for c in ssd.system.connections)

    experiment = root.find("ssd:DefaultExperiment", NS)
    start, stop, step, export = 0.0, None, None, {}
    if experiment is not None:
        start = float(experiment.get("startTime", 0.0))
        stop = float(experiment.get("stopTime")) if experiment.get("stopTime") else None
        algo = experiment.find("ssd:Annotations/ssc:Annotation/osp:Algorithm/osp:FixedStepAlgorithm", NS)
        if algo is not None:
            step = float(algo.get("baseStepSize"))
        for annotation in experiment.findall("ssd:Annotations/ssc:Annotation", NS):
            if annotation.get("type") == ORTHOGLIDE_ANNOTATION:
                node = annotation.find("orthoglide-export")
                if node is not None and node.text:
                    export = json.loads(node.text)
    return SspSystem(path, tuple(components), connections, start, stop if stop is not None else math.nan,
                     step if step is not None else math.nan, export)
