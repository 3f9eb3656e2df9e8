"""Base class of the orthoglide FMUs: variables from a declarative table, a complete
modelDescription (units, ranges, descriptions, ModelStructure with dependencies), and parameter
validation that names the parameter through the FMU logger before failing.

pythonfmu 0.7.0 writes no units, no InitialUnknowns and no dependencies; :meth:`to_xml` adds them
at build time so that ``fmpy validate`` reports no problem (docs/pythonfmu.md).
"""

from __future__ import annotations

import math
from typing import Any, Callable, ClassVar, Optional
from xml.etree.ElementTree import Element, SubElement

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.default_experiment import DefaultExperiment
from pythonfmu.variables import Boolean, Integer, Real, String

from orthoglide_control.sampling import SAMPLE_TIME

from .build_info import check_same_build
from .errors import CallRefused, ParameterFixed
from .state_access import StateAccess
from .variable_access import VariableAccess
from .variables import UNITS, Var

__all__ = ["DescribedSlave"]

_PYTHONFMU_TYPES = {"real": Real, "integer": Integer, "boolean": Boolean, "string": String}
_CAUSALITY = {
    "parameter": Fmi2Causality.parameter,
    "input": Fmi2Causality.input,
    "output": Fmi2Causality.output,
}


_FAILED = "Error (a failed initialisation or step)"  # the native layer's name of that state


class DescribedSlave(StateAccess, VariableAccess, Fmi2Slave):
    """pythonfmu slave whose variables come from :attr:`VARIABLES`.

    Subclasses set ``VARIABLES`` (a tuple of :class:`Var`), ``FEEDTHROUGH`` (whether the outputs
    depend on the inputs of the same communication point), ``DESCRIPTION``, and implement
    :meth:`initialize_model` (build the plain model from the parameters; raise ``ValueError`` with
    a message naming the parameter) and ``do_step``.
    """

    VARIABLES: ClassVar[tuple[Var, ...]] = ()
    FEEDTHROUGH: ClassVar[bool] = False
    DESCRIPTION: ClassVar[str] = ""
    STEP_SIZE: ClassVar[float] = SAMPLE_TIME  # Te [s]: the DefaultExperiment's step
    STOP_TIME: ClassVar[float] = 1.0

    author = "orthoglide-fmi"
    license = "MIT"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._failure: Optional[str] = None
        self._state = "Instantiated"  # the native layer's name of the FMI state this instance is in
        self._parameters_changed = False
        self._model_ready = False
        self._start_time = 0.0  # [s] of fmi2SetupExperiment
        self._time = 0.0  # [s]: the end of the last completed step (kept for the FMU state only)
        self.description = self.DESCRIPTION
        self.version = "0.1.0"
        self.default_experiment = DefaultExperiment(start_time=0.0, stop_time=self.STOP_TIME,
                                                    step_size=self.STEP_SIZE)
        for var in self.VARIABLES:
            getter = self.output_getter(var.name) if var.kind == "output" else None
            if getter is not None:
                getter = self.safe_output(getter)
            setter = self.input_setter(var.name) if var.kind == "input" else None
            if var.kind == "parameter":
                setter = self._parameter_setter(var.name, fixed=not var.tunable)
            if getter is None:
                setattr(self, var.name, var.start)
            self.register_variable(self._pythonfmu_variable(var, getter, setter))
        # value reference -> getter/setter of the Real variables: the hot path of fmi2Get/SetReal
        # (a KeyError for a wrong reference or a variable without setter is refused by _guarded)
        self._real_getters = {vr: v.getter for vr, v in self.vars.items() if isinstance(v, Real)}
        info = {var.name: var for var in self.VARIABLES}
        self._output_of = {vr: info[v.name] for vr, v in self.vars.items() if info[v.name].kind == "output"}
        self._real_setters = {vr: v.setter for vr, v in self.vars.items()
                              if isinstance(v, Real) and v.setter is not None}
        self._fixed_vrs = {vr for vr, v in self.vars.items()  # the fixed parameters
                               if info[v.name].kind == "parameter" and not info[v.name].tunable}
        self._all_real_setters = dict(self._real_setters)  # before initialisation (an FMU state restores it)

    # -- hooks for subclasses ------------------------------------------------------------------
    def output_getter(self, name: str) -> Optional[Callable[[], Any]]:
        """Getter of an output computed when read (direct feedthrough); None for a plain attribute."""
        return None

    def input_setter(self, name: str) -> Optional[Callable[[Any], None]]:
        """Setter of an input with a side effect (e.g. marking fresh inputs); None for setattr."""
        return None

    def initialize_model(self) -> None:
        """Build the model from the parameters; raise ValueError naming a bad parameter."""

    def step(self, current_time: float, step_size: float) -> None:
        """Advance one communication step; raise ValueError to reject it (fmi2Discard)."""
        raise NotImplementedError

    # -- FMI callbacks -------------------------------------------------------------------------
    # pythonfmu's loader answers a callback that raises with fmi2Fatal (the instance is then
    # corrupted for the standard), and pythonfmu 0.7.0's stock loader released the Python instance
    # twice (a host crash at random; our patched loader of fmu_support.loader releases it once). So
    # no callback raises, but with CallRefused (ReadRefused for a read), which our loader answers
    # with fmi2Error and logs: a failed initialisation is fmi2Error, and so is, as in the native
    # FMI layer's state "Error", every later call but a read, fmi2Terminate and fmi2Reset.
    def setup_experiment(self, start_time: float, stop_time=None, tolerance=None):
        self._require_state("fmi2SetupExperiment", "Instantiated")
        self._start_time = self._time = float(start_time)

    def enter_initialization_mode(self):
        # Build the model already here so that outputs read in Initialization Mode (InitialUnknowns,
        # which ecos and libcosim propagate to connected inputs) are the initial values, not zeros;
        # a parameter set in Initialization Mode (ecos applies its parameter set there) rebuilds it
        # before the next read. A failure is reported by exit_initialization_mode.
        self._require_state("fmi2EnterInitializationMode", "Instantiated")
        self._state = "Initialization Mode"
        self._time = self._start_time
        self._initialize()

    def exit_initialization_mode(self):
        self._require_state("fmi2ExitInitializationMode", "Initialization Mode")
        if not self._model_ready or self._parameters_changed:  # else built in Initialization Mode
            message = self._initialize()
            if message:
                self._failure, self._state = message, _FAILED
                raise CallRefused(message)  # fmi2Error, the message logged once (the native twin's)
        self._state = "Step Mode"
        self._real_setters = {vr: setter for vr, setter in self._real_setters.items()
                              if vr not in self._fixed_vrs}  # fixed from now on: refused

    def terminate(self):
        if self._state not in ("Step Mode", _FAILED):
            self._refuse("fmi2Terminate")
        self._state = "Terminated"

    def _refuse_in_state(self, call: str) -> None:
        """Refuse `call` where the native layer's state check does: in state Error (a failed
        initialisation) and after fmi2Terminate, every call but a read, fmi2Reset and fmi2FreeInstance."""
        if self._state in (_FAILED, "Terminated"):
            self._refuse(call)

    def _require_state(self, call: str, state: str) -> None:
        if self._state != state:  # e.g. a second initialisation: the native layer's check
            self._refuse(call)

    def _refuse(self, call: str) -> None:
        raise CallRefused(f"{self.__class__.__name__} '{self.instance_name}': {call} is not allowed in "
                          f"state {self._state}")

    def _parameter_setter(self, name: str, fixed: bool) -> Callable[[Any], None]:
        def setter(value):
            if fixed and self._state not in ("Instantiated", "Initialization Mode"):
                raise ParameterFixed(name)
            setattr(self, name, value)
            self._parameters_changed = True
        return setter

    def _refresh_in_initialization(self) -> None:
        if self._state == "Initialization Mode" and self._parameters_changed:
            self._parameters_changed = False
            self._initialize()

    def _initialize(self) -> Optional[str]:
        """Check the build and the parameters and build the model; the error message or None."""
        self._parameters_changed = False
        self._model_ready = False
        try:
            message = check_same_build(self.resources)
            if message is None:
                message = self.declared_range_violation()
            if message is None:
                self.initialize_model()
        except ValueError as err:
            message = f"{self.__class__.__name__} '{self.instance_name}': {err}"
        except Exception as err:  # a bug must not crash the host either
            message = f"{self.__class__.__name__} '{self.instance_name}': internal error {err!r}"
        self._model_ready = message is None
        return message

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self._state == _FAILED:
            raise CallRefused(f"cannot step: {self._failure}")  # fmi2Error, as the native twin
        if self._state != "Step Mode":
            self._refuse("fmi2DoStep")
        if not (math.isfinite(step_size) and step_size > 0.0):  # the native layer's check, message, fmi2Error
            raise CallRefused(f"{self.__class__.__name__} '{self.instance_name}': communication step size "
                              f"{step_size:g} s must be finite and > 0")
        try:
            self.step(current_time, step_size)
        except ValueError as err:
            return self.reject_step(f"{self.__class__.__name__} '{self.instance_name}' at t = "
                                    f"{current_time + step_size:.6g} s: {err}")
        except Exception as err:
            return self.reject_step(f"{self.__class__.__name__} '{self.instance_name}' at t = "
                                    f"{current_time + step_size:.6g} s: internal error {err!r}")
        self._time = current_time + step_size
        return True

    # -- helpers -------------------------------------------------------------------------------
    @property
    def failure(self) -> Optional[str]:
        """The message of the failed initialisation, or None."""
        return self._failure

    def reject_step(self, message: str) -> bool:
        """Log ``message`` as fmi2Error; ``do_step`` returns the result (False gives fmi2Discard)."""
        self.log(message, Fmi2Status.error)
        return False

    def safe_output(self, compute: Callable[[], float]) -> Callable[[], float]:
        """Wrap an output getter so that it never raises (NaN and a logged error instead)."""
        def getter() -> float:
            try:
                return compute()
            except Exception as err:
                self.log(f"{self.__class__.__name__} '{self.instance_name}': output failed: {err}",
                         Fmi2Status.error)
                return math.nan
        return getter

    def input_violation(self) -> Optional[str]:
        """Message for the first Real input that is not finite or outside its declared [min, max]
        (the native layer's model_inputs_valid writes the same), or None."""
        for var in self.VARIABLES:
            if var.kind != "input" or var.type != "real":
                continue
            value = getattr(self, var.name)
            unit = f" {var.unit}" if var.unit and var.unit != "1" else ""
            if not math.isfinite(value):
                return f"input {var.name} = {value!r}{unit} must be finite"
            low = -math.inf if var.min is None else var.min
            high = math.inf if var.max is None else var.max
            if not low <= value <= high:
                return (f"input {var.name} = {value!r}{unit} is outside the allowed range "
                        f"[{float(low)!r}, {float(high)!r}]{unit}")
        return None

    def declared_range_violation(self) -> Optional[str]:
        """Message for the first Real/Integer parameter that is not finite or outside [min, max]."""
        for var in self.VARIABLES:
            if var.kind != "parameter" or var.type not in ("real", "integer"):
                continue
            value = getattr(self, var.name)
            unit = f" {var.unit}" if var.unit and var.unit != "1" else ""
            if isinstance(value, float) and not math.isfinite(value):
                return f"parameter {var.name} = {value!r}{unit} must be a finite number"
            low = -math.inf if var.min is None else var.min
            high = math.inf if var.max is None else var.max
            if not low <= value <= high:
                return (f"parameter {var.name} = {value!r}{unit} is outside the allowed range "
                        f"[{low}, {high}]{unit}")
        return None

    def _pythonfmu_variable(self, var: Var, getter, setter=None):
        kwargs = dict(causality=_CAUSALITY[var.kind], description=var.description)
        if var.kind == "parameter":
            kwargs["variability"] = Fmi2Variability.tunable if var.tunable else Fmi2Variability.fixed
        elif var.type in ("integer", "boolean", "string"):
            kwargs["variability"] = Fmi2Variability.discrete
        if getter is not None:
            kwargs["getter"] = getter
        if setter is not None:
            kwargs["setter"] = setter
        return _PYTHONFMU_TYPES[var.type](var.name, **kwargs)

    # -- modelDescription ----------------------------------------------------------------------
    def to_xml(self, model_options: dict = dict()) -> Element:
        self.guid = self.state_token  # deterministic; the build seals the FMU with its content token
        root = super().to_xml(model_options)
        cosimulation = root.find("CoSimulation")
        cosimulation.set("canGetAndSetFMUstate", "true")  # state_access.StateAccess
        cosimulation.set("canSerializeFMUstate", "true")
        info = {v.name: v for v in self.VARIABLES}
        scalar_variables = root.find("ModelVariables").findall("ScalarVariable")
        used_units = []
        index_of = {}
        for index, element in enumerate(scalar_variables, start=1):
            var = info[element.get("name")]
            index_of[var.name] = index
            typed = element[0]
            if var.unit is not None:
                typed.set("unit", var.unit)
                if var.unit not in used_units:
                    used_units.append(var.unit)
            if var.min is not None:
                typed.set("min", repr(float(var.min)) if var.type == "real" else str(int(var.min)))
            if var.max is not None:
                typed.set("max", repr(float(var.max)) if var.type == "real" else str(int(var.max)))
        _insert_unit_definitions(root, used_units)
        _write_model_structure(root, self.VARIABLES, index_of, self.FEEDTHROUGH)
        return root


def _insert_unit_definitions(root: Element, units: list[str]) -> None:
    definitions = Element("UnitDefinitions")
    for name in units:
        unit = SubElement(definitions, "Unit", name=name)
        SubElement(unit, "BaseUnit", {k: str(v) for k, v in UNITS[name].items()})
    position = list(root).index(root.find("CoSimulation")) + 1
    root.insert(position, definitions)


def _write_model_structure(root: Element, variables, index_of: dict, feedthrough: bool) -> None:
    structure = root.find("ModelStructure")
    for child in list(structure):
        structure.remove(child)
    outputs = [v for v in variables if v.kind == "output"]
    inputs = [v for v in variables if v.kind == "input"]
    if not outputs:
        return
    depends = " ".join(str(index_of[v.name]) for v in inputs) if feedthrough else ""
    outputs_node = SubElement(structure, "Outputs")
    initial_node = SubElement(structure, "InitialUnknowns")
    for var in outputs:
        attrib = {"index": str(index_of[var.name]), "dependencies": depends}
        if depends:
            attrib["dependenciesKind"] = " ".join("dependent" for _ in inputs)
        SubElement(outputs_node, "Unknown", attrib)
        SubElement(initial_node, "Unknown", {"index": str(index_of[var.name])})
