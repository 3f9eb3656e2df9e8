"""The closed loop of a scenario as ONE FMU, for tools that import FMUs but not SSPs (Simulink).

Built with FMPy's container FMU (``fmpy.container_fmu``; its prebuilt ``container_fmu`` binary for
x86_64-linux, x86_64-windows, x86_64-darwin and aarch64-darwin ships with FMPy): an FMI 3.0
co-simulation FMU whose ``resources/`` hold the native FMI 3.0 FMUs of trajectory, controller and
plant (``<fmus>/native-fmi3``), the connections of :func:`orthoglide.simulation.scenarios.build_system`
and the scenario's parameter values (``resources/container.json``). Nothing but the FMU is needed
to run it: no Python, no other file.

Interface (names as our result columns, ``component.variable``):

- outputs: the platform position ``plant.x|y|z`` [m], the joint positions ``plant.q_1..3`` [m],
  the reference ``trajectory.q_ref_1..3`` [m] and ``trajectory.x_ref|y_ref|z_ref`` [m], the forces
  ``controller.force_1..3`` [N]. The container copies variables but cannot compute, so the joint
  errors are not an output: e_i = trajectory.q_ref_i - plant.q_i [m] (one Subtract block);
- parameters the container passes through to the plant and the trajectory before initialisation:
  ``plant.load_mass`` [kg], ``plant.load_time`` [s], ``plant.position_noise_variance`` [m²],
  ``plant.seed``, ``trajectory.max_acceleration`` [m/s²] (the DefaultExperiment's stopTime is the
  exported scenario's: a lower acceleration lengthens the figure);
- every other parameter the scenario sets (figure, initial pose, plant errors, the controllers'
  design) is a ``local``/``constant`` variable of the container with the scenario's value: fixed,
  because changing one alone would break the scenario (e.g. the figure without the initial pose).

Exchange (measured, tests/hosts/test_container_fmu.py): after stepping every component the
container copies the connections in the order of its ``container.json``. The export lists them in
dependency order (the plant's and the trajectory's outputs into the controller first, then the
controller's forces into the plant), so the controller reads the plant's output of the same
communication point: the container performs the **ordered** exchange of ``orthoglide run
--exchange ordered`` and the controllers keep their ``loop_delay_steps = 0`` design. (In the order
of the SSP, per axis, the controller would read partly updated inputs: neither exchange.)

The same scenario and the same nested FMUs give the same bytes (:mod:`native_fmus.reproducible`):
the instantiationToken (in modelDescription.xml and ``resources/container.json``) is derived from
the container's content, ``generationDateAndTime`` is the build date of the project
(``SOURCE_DATE_EPOCH`` or the commit), and the archive FMPy zipped is written again with its
entries in a fixed order, with fixed times and modes, without the partial copy of itself that
FMPy 0.3.32 puts in it (``Container.zip``, zipped while it was being written).
"""

from __future__ import annotations

import json
import re
import shutil
import tempfile
from pathlib import Path

from fmpy import read_model_description
from native_fmus.reproducible import (PLACEHOLDER_TOKEN, content_token, generation_date_and_time, read_entries,
                                      source_date_epoch, write_zip)

from ..simulation.scenarios import SAMPLE_TIME, Scenario, build_system
from ..errors import ContainerError

__all__ = ["CONTAINER_EXCHANGE", "PASSED_PARAMETERS", "OUTPUTS", "ContainerError", "export_fmu", "EXPORT_INFO"]

CONTAINER_EXCHANGE = "ordered"  # measured: see the module docstring
PASSED_PARAMETERS = (("plant", "load_mass"), ("plant", "load_time"), ("plant", "position_noise_variance"),
                     ("plant", "seed"), ("trajectory", "max_acceleration"))
OUTPUTS = (tuple(("plant", n) for n in ("x", "y", "z", "q_1", "q_2", "q_3"))
           + tuple(("trajectory", n) for n in ("q_ref_1", "q_ref_2", "q_ref_3", "x_ref", "y_ref", "z_ref"))
           + tuple(("controller", f"force_{i}") for i in (1, 2, 3)))
EXPORT_INFO = "resources/orthoglide_export.json"
_FMPY_SELF_ARCHIVE = "Container.zip"  # fmpy.container_fmu.cli.create_container_fmu's own archive
_ERROR_NOTE = " The joint error is e_i = trajectory.q_ref_i - plant.q_i [m] (not an output: the container cannot subtract)."


def _text(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value) if isinstance(value, float) else str(value)


def _component_variables(spec):
    """The nested FMUs: Component objects and their variables by name (FMI 3 and native only)."""
    from fmpy.container_fmu.config import Component

    components, variables = {}, {}
    for c in spec.components:
        md = read_model_description(str(c.path))
        if not str(md.fmiVersion).startswith("3.") or md.coSimulation is None:
            raise ContainerError(f"{c.path} is not an FMI 3.0 co-simulation FMU: export-fmu holds the native "
                                 "FMI 3.0 builds (<fmus>/native-fmi3, made by `orthoglide build`)")
        if md.coSimulation.needsExecutionTool:
            raise ContainerError(f"{c.path} needs an execution tool: export-fmu holds native FMUs only")
        components[c.name] = Component(name=c.name, filename=Path(c.path), modelDescription=md)
        variables[c.name] = {v.name: v for v in md.modelVariables}
    return components, variables


def _dependency_rank(spec, variables) -> dict[str, int]:
    """Topological rank of each component over the direct-feedthrough connections (0: its outputs
    depend on no input); the container copies the connections of lower-ranked sources first."""
    feedthrough = {c.name: any(u.dependencies is None or u.dependencies
                               for u in read_model_description(str(c.path)).outputs) for c in spec.components}
    rank = {c.name: 0 for c in spec.components}
    for _ in spec.components:  # longest path, at most one pass per component
        for con in spec.connections:
            if feedthrough[con.dst_component]:
                rank[con.dst_component] = max(rank[con.dst_component], rank[con.src_component] + 1)
    return rank


def _container_variable(name: str, source, causality: str, variability: str, start=None, description=None):
    from fmpy.model_description import ModelVariable

    variable = ModelVariable(name=name, type=source.type, causality=causality, variability=variability,
                             unit=source.unit, description=description if description is not None
                             else source.description)
    if start is not None:
        variable.start = _text(start)
        variable.initial = "exact"
    elif causality == "output":
        variable.initial = "calculated"
    return variable


def _configuration(spec, stop: float, model_name: str, date: str):
    from fmpy.container_fmu import Configuration
    from fmpy.container_fmu.config import Connection
    from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown

    components, variables = _component_variables(spec)
    mappings = {}
    for c in spec.components:
        for name, value in c.parameters.items():
            source = variables[c.name][name]
            passed = (c.name, name) in PASSED_PARAMETERS
            mine = _container_variable(f"{c.name}.{name}", source, "parameter" if passed else "local",
                                       "fixed" if passed else "constant", start=value)
            mappings[mine] = [(components[c.name], source)]
    for component, name in OUTPUTS:
        source = variables[component][name]
        note = _ERROR_NOTE if name.startswith("q_") else ""
        mine = _container_variable(f"{component}.{name}", source, "output", "continuous",
                                   description=(source.description or "") + note)
        mappings[mine] = [(components[component], source)]
    md = ModelDescription(fmiVersion="3.0", modelName=model_name, instantiationToken=PLACEHOLDER_TOKEN)
    md.generationDateAndTime = date
    md.description = ("Orthoglide closed loop (trajectory -> controller -> plant) as one FMU; "
                      "FMPy container of the native FMI 3.0 FMUs; SI units")
    md.generationTool = "orthoglide-fmi export-fmu (FMPy container_fmu)"
    md.coSimulation = CoSimulation(modelIdentifier="container_fmu", fixedInternalStepSize=SAMPLE_TIME)
    md.defaultExperiment = DefaultExperiment(startTime="0.0", stopTime=_text(float(stop)), stepSize=_text(SAMPLE_TIME))
    time = ModelVariable(name="time", type="Float64", causality="independent", variability="continuous",
                         description="Simulation time [s]")
    time.unit = "s"
    md.modelVariables = [time, *mappings]  # value reference i <-> container variable i (0: time)
    units = {}
    for component in components.values():
        for unit in component.modelDescription.unitDefinitions:
            units.setdefault(unit.name, unit)
    md.unitDefinitions = list(units.values())
    outputs = [v for v in md.modelVariables if v.causality == "output"]
    md.outputs = [Unknown(variable=v, dependencies=[], dependenciesKind=[]) for v in outputs]
    md.initialUnknowns = [Unknown(variable=v) for v in outputs]
    rank = _dependency_rank(spec, variables)
    ordered = sorted(spec.connections, key=lambda con: rank[con.src_component])  # stable within a rank
    connections = [Connection(startElement=components[con.src_component],
                              startConnectors=[variables[con.src_component][con.src_variable]],
                              endElement=components[con.dst_component],
                              endConnectors=[variables[con.dst_component][con.dst_variable]]) for con in ordered]
    return Configuration(parallelDoStep=False, modelDescription=md, components=list(components.values()),
                         connections=connections, variableMappings=mappings)


def _string_starts_as_elements(xml: str) -> str:
    """FMI 3.0 gives a String's start as ``<Start value=...>`` (FMPy's writer puts an attribute)."""
    return re.sub(r'<String ((?:[^>"]|"[^"]*")*?) start="([^"]*)"((?:[^>"]|"[^"]*")*?)/>',
                  r'<String \1\3><Start value="\2"/></String>', xml)


def _finish(archive: Path, out: Path, info: dict, epoch: int) -> None:
    """Write the container as ``out`` with the String fix, our export record and the token derived
    from that content, reproducibly (:func:`native_fmus.reproducible.write_zip`, dated ``epoch`` [s])."""
    entries = read_entries(archive)
    # FMPy zips the container's folder into a file inside that folder, and zips that partial file too
    entries.pop(_FMPY_SELF_ARCHIVE, None)
    entries["modelDescription.xml"] = _string_starts_as_elements(
        entries["modelDescription.xml"].decode("utf-8")).encode("utf-8")
    entries[EXPORT_INFO] = (json.dumps(info, indent=2) + "\n").encode("utf-8")
    token = content_token(entries).encode()
    for name in ("modelDescription.xml", "resources/container.json"):
        entries[name] = entries[name].replace(PLACEHOLDER_TOKEN.encode(), token)
    write_zip(out, entries, epoch)


def export_fmu(scenario: Scenario, out: str | Path) -> Path:
    """Write the closed loop of ``scenario`` as one FMU to ``out`` (see the module docstring).

    ``scenario.fmu_dir`` must hold the native FMI 3.0 FMUs. The exchange is replaced by the
    container's (:data:`CONTAINER_EXCHANGE`), which selects the controllers' designs; explicit
    ``params`` still win. The result passes ``fmpy.validation.validate_fmu`` or nothing is written.

    Returns
    -------
    Path
        ``out``.
    """
    try:
        from fmpy.container_fmu.cli import create_container_fmu
    except ImportError as err:  # an FMPy before 0.3.32 has another container API
        raise ContainerError(f"export-fmu needs FMPy >= 0.3.32 (fmpy.container_fmu): {err}") from err
    from fmpy.validation import validate_fmu

    out = Path(out)
    if out.suffix != ".fmu":
        raise ContainerError(f"{out}: the file name must end in .fmu")
    scenario = scenario.replace(exchange=CONTAINER_EXCHANGE)
    spec, stop = build_system(scenario)
    epoch = source_date_epoch()
    config = _configuration(spec, stop, model_name=out.stem, date=generation_date_and_time(epoch))
    info = {"exchange": CONTAINER_EXCHANGE, "step_size_s": SAMPLE_TIME, "stop_time_s": stop,
            "loop_delay_steps": spec.component("controller").parameters.get("loop_delay_steps"),
            "components": {c.name: Path(c.path).name for c in spec.components},
            "scenario": {"controller": scenario.controller, "trajectory": scenario.trajectory,
                         "max_acceleration": scenario.max_acceleration, "size": scenario.size,
                         "noise_variance": scenario.noise_variance, "seed": scenario.seed,
                         "load_mass": scenario.load_mass, "load_time": scenario.load_time,
                         "uncertainty": scenario.uncertainty, "params": dict(scenario.params)}}
    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=".export-fmu-", dir=out.parent) as tmp:
        unzipped, archive, partial = Path(tmp) / "container", Path(tmp) / "container.fmu", Path(tmp) / out.name
        unzipped.mkdir()
        create_container_fmu(config, unzipped, archive)
        _finish(archive, partial, info, epoch)
        problems = validate_fmu(str(partial))
        if problems:
            raise ContainerError(f"{out.name} does not validate:\n" + "\n".join(problems))
        shutil.move(str(partial), out)
    return out
