"""Common FMU wrapper of the CTC, GPC and RGPC controllers: one standard I/O for all three.

Thin layer over :class:`orthoglide_control.computed_torque.ComputedTorqueController`; the RST
polynomials come from the FMU's resources (``rst_designs/<controller>_delay<d>.json``, written by
``orthoglide build`` from the offline design library) or from a user file (``rst_file``).

Direct feedthrough (docs/design.md §6): an output read after inputs were set at a communication point
is the control law evaluated on those inputs (pure); ``do_step`` commits that sample. An output
read after ``do_step`` and before any new input (what a Jacobi host does) is the last committed
sample, so such a host sees the same control sequence one sample later.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Callable, ClassVar, Optional

from pythonfmu.enums import Fmi2Status

from orthoglide_model import RobotParameters
from orthoglide_control.sampling import PREVIEW_STEPS, PREVIEW_STEPS_RANGE, SAMPLE_TIME, SAMPLE_TIME_RANGE
from orthoglide_model.parameters import NOMINAL_LEG_LENGTH

from .robot_parameters import model_parameter_vars, robot_parameters
from .slave import DescribedSlave
from .variables import Var

__all__ = ["ControllerSlave", "CONTROLLER_INPUTS", "CONTROLLER_OUTPUTS"]

L0 = NOMINAL_LEG_LENGTH


def _vector(prefix, kind, what, unit, start=0.0, **bounds):
    return tuple(Var(f"{prefix}_{i}", kind, f"{what}, axis {a} [{unit}]", unit, start, **bounds)
                 for i, a in zip((1, 2, 3), "xyz"))


# Sanity bounds of the inputs, far beyond anything the robot gives (actuator positions stay
# within 0..2.2 m for every allowed leg length, the prototype moves at 1.2 m/s): an input outside
# them, or not finite, is refused where the law uses it (fmi2GetReal: Error; fmi2DoStep: Discard)
# instead of coming out as a NaN or a full-scale force of arbitrary sign.
POSITION_BOUND = 10.0  # [m]
VELOCITY_BOUND = 100.0  # [m/s]
_POSITIONS = dict(min=-POSITION_BOUND, max=POSITION_BOUND)
INPUTS = (
    *_vector("q_ref_preview", "input", "Reference actuator position preview_steps samples ahead, "
             "r(t + P)", "m", L0, **_POSITIONS),
    *_vector("q_meas", "input", "Measured actuator position", "m", L0, **_POSITIONS),
    *_vector("qd_meas", "input", "Measured actuator velocity (used by the inner loop)", "m/s",
             min=-VELOCITY_BOUND, max=VELOCITY_BOUND),
)
_INPUT_BOUNDS = tuple((v.min, v.max) for v in INPUTS)
_NAN3 = (math.nan, math.nan, math.nan)
MAX_RST_FILE = 4 << 20  # [bytes] largest rst_file read
OUTPUTS = _vector("force", "output", "Actuator force command Γ_i", "N")
CONTROLLER_INPUTS = tuple(v.name for v in INPUTS)
CONTROLLER_OUTPUTS = tuple(v.name for v in OUTPUTS)

PARAMETERS = (
    Var("sample_time", "parameter", "Sample time Te of the RST law; do_step must use it [s]", "s", SAMPLE_TIME,
        min=SAMPLE_TIME_RANGE[0], max=SAMPLE_TIME_RANGE[1]),
    Var("preview_steps", "parameter", "Reference preview P in samples (the q_ref_preview inputs are "
        "r(t+P)); >= the design's T anticipation", None, PREVIEW_STEPS, type="integer",
        min=PREVIEW_STEPS_RANGE[0], max=PREVIEW_STEPS_RANGE[1]),
    Var("loop_delay_steps", "parameter", "Extra loop delay of the host in samples: 0 for a "
        "dependency-ordered master, 1 for a Jacobi host (selects the matching design)", None, 0,
        type="integer", min=0, max=1),
    Var("force_limit", "parameter", "Saturation of each actuator force, 0 = none [N]", "N", 0.0, min=0.0,
        max=1e5),
    Var("rst_file", "parameter", "Optional JSON file of an RST design (orthoglide design --json); empty: "
        "the built-in design for loop_delay_steps", None, "", type="string"),
    *model_parameter_vars("Inner-loop model (nominal; frictions: the identified estimate):"),
)


class ControllerSlave(DescribedSlave):
    """Computed-torque inner loop + RST outer loop; subclasses set ``CONTROLLER``."""

    CONTROLLER: ClassVar[str] = ""
    VARIABLES = INPUTS + OUTPUTS + PARAMETERS
    FEEDTHROUGH = True
    STATE_LAYOUT = "controller"

    def __init__(self, **kwargs):
        self._ctrl = None
        self._fresh = False
        self._committed: Optional[tuple] = None
        self._cache: Optional[tuple] = None  # forces for the current inputs and state, once computed
        super().__init__(**kwargs)

    # -- variables -----------------------------------------------------------------------------
    def output_getter(self, name: str) -> Optional[Callable[[], Any]]:
        index = CONTROLLER_OUTPUTS.index(name)
        return lambda: self.current_forces()[index]

    def input_setter(self, name: str):
        def setter(value):
            setattr(self, name, value)
            self._fresh = True
            self._cache = None
        return setter

    def _inputs(self) -> tuple:
        """The inputs; ValueError naming the first one that is not finite or out of its bounds."""
        values = tuple(getattr(self, n) for n in CONTROLLER_INPUTS)
        for value, (low, high) in zip(values, _INPUT_BOUNDS):
            if not low <= value <= high:  # false for a NaN as well
                raise ValueError(self.input_violation())
        return values

    # -- model ---------------------------------------------------------------------------------
    def nominal_model(self) -> RobotParameters:
        return robot_parameters(self)

    def load_rst(self):
        from orthoglide_control.designs import load_design

        if self.rst_file:
            path = Path(self.rst_file)
            if not path.is_file():
                raise ValueError(f"rst_file = {self.rst_file!r} is not a file")
            size = path.stat().st_size
            if size > MAX_RST_FILE:  # the native twin's limit (native/controller/rst_json.c)
                raise ValueError(f"rst_file = {self.rst_file!r} is not a valid RST design: file of {size} bytes "
                                 f"is larger than the {MAX_RST_FILE} accepted")
            try:
                rst = load_design(path)
            except (ValueError, KeyError, TypeError) as err:
                raise ValueError(f"rst_file = {self.rst_file!r} is not a valid RST design: {err}") from err
            except RecursionError:  # json's parser recurses: a hostile nesting depth
                raise ValueError(f"rst_file = {self.rst_file!r} is not a valid RST design: Nesting too deep") from None
            from orthoglide_control.analysis import closed_loop_poles

            worst = max(abs(complex(z)) for z in closed_loop_poles(rst, delay=int(self.loop_delay_steps)))
            if worst >= 1.0:
                raise ValueError(f"rst_file = {self.rst_file!r}: the closed loop on the double integrator "
                                 f"with loop_delay_steps = {self.loop_delay_steps} is unstable "
                                 f"(largest pole |z| = {worst:.4f}, must be < 1)")
        else:
            path = Path(self.resources) / "rst_designs" / f"{self.CONTROLLER}_delay{self.loop_delay_steps}.json"
            rst = load_design(path)
        if abs(rst.Te - self.sample_time) > 1e-12 * self.sample_time:
            raise ValueError(f"the RST design's Te = {rst.Te} s differs from sample_time = "
                             f"{self.sample_time} s")
        return rst

    def initialize_model(self) -> None:
        from orthoglide_control.computed_torque import ComputedTorqueController

        rst = self.load_rst()
        if rst.T_lead > self.preview_steps:
            raise ValueError(f"preview_steps = {self.preview_steps} is too small for this design: its T "
                             f"uses r(t + {rst.T_lead}), so preview_steps must be >= {rst.T_lead} (and the "
                             "trajectory's preview_steps equal to it)")
        self._ctrl = ComputedTorqueController(rst, self.nominal_model(), int(self.preview_steps),
                                              force_limit=self.force_limit)
        self._cache = self._committed = None  # built again at exit_initialization_mode: nothing stale

    # -- law -----------------------------------------------------------------------------------
    def current_forces(self) -> tuple:
        """Forces for the current inputs (see the module docstring for the Jacobi case); NaN when
        the law cannot give them (bad inputs, an overflow), the reason logged once per inputs as
        the native twin's model_evaluate does: the read is then refused, never answered with a
        NaN or a clamp."""
        ctrl = self._ctrl
        if ctrl is None or self.failure is not None:
            return (0.0, 0.0, 0.0)  # the outputs' initial values (as the native twin); no step follows
        if not self._fresh and self._committed is not None:
            return self._committed
        if self._cache is None:
            try:
                self._cache = self._law(self._inputs())
            except ValueError as err:
                self._cache = _NAN3
                self.log(f"{self.__class__.__name__} '{self.instance_name}': output failed: {err}",
                         Fmi2Status.error)
        return self._cache

    def _law(self, inputs: tuple) -> tuple:
        return self._ctrl.forces(inputs[3:6], inputs[6:9], inputs[0:3])

    def step(self, current_time: float, step_size: float) -> None:
        if abs(step_size - self.sample_time) > 1e-9 * self.sample_time:
            raise ValueError(f"communication step {step_size!r} s differs from sample_time = "
                             f"{self.sample_time} s: the RST law runs at a fixed sample time")
        inputs = self._inputs()
        r, q = inputs[0:3], inputs[3:6]
        if not self._fresh:  # no input set since the last step: the cached law is not this sample's
            self._fresh, self._cache = True, None
        forces = self._cache
        if forces is None or forces is _NAN3:
            forces = self._law(inputs)  # a ValueError refuses the step (fmi2Discard), state kept
        self._committed = forces
        self._ctrl.commit(q, r)
        self._fresh = False
        self._cache = None

    # -- FMU state (fmu_support.state_access) ---------------------------------------------------
    def model_state(self) -> dict:
        started, axes = self._ctrl.get_state()
        fields = {"started": (int(started),)}
        for axis, (y, du, r, u) in enumerate(axes, start=1):
            fields.update({f"y_hist_{axis}": y, f"du_hist_{axis}": du, f"r_hist_{axis}": r, f"u_{axis}": (u,)})
        return fields

    def restore_model_state(self, fields: dict) -> None:
        self._ctrl.set_state(bool(fields["started"][0]), [
            (fields[f"y_hist_{a}"], fields[f"du_hist_{a}"], fields[f"r_hist_{a}"], fields[f"u_{a}"][0])
            for a in (1, 2, 3)])

    def discard_model(self) -> None:
        self._ctrl, self._cache, self._committed, self._fresh = None, None, None, False

    def held_outputs(self) -> Optional[tuple]:
        if self._state == "Step Mode" and not self._fresh and self._committed is None and self._cache is None:
            self.current_forces()  # the native layer evaluates the law when initialisation ends
        if self._state in ("Initialization Mode", "Step Mode") and self._cache is None \
                and (self._fresh or self._committed is None):
            return None  # the next read evaluates the law on the inputs
        return self.current_forces()

    def restore_outputs(self, values: Optional[tuple]) -> None:
        # held values are read back as the committed sample; a step evaluates the law again
        self._cache = None
        self._fresh, self._committed = (True, None) if values is None else (False, tuple(values))
