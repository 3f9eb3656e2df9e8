"""TrajectoryGenerator: the platform reference trajectories of the paper (§5.2) as an FMI 2.0 FMU.

Thin wrapper over :mod:`orthoglide_model.trajectories`. No inputs; the outputs at the
communication point t_k = t0 + k Te (k counted from the experiment start t0, never accumulated)
are the platform reference p(k Te) [m], its IGM q_ref = IGM(p(k Te)) [m] and the preview
q_ref_preview = IGM(p((k + preview_steps) Te)) [m] that the controllers' reference FIFO takes
(docs/design.md §5, reference preview). The trajectory clock starts at t0: the platform rests at the start point for
start_delay, which must cover the preview so that the FIFO is filled at rest. Outputs are valid
after fmi2ExitInitializationMode (k = 0) and after every fmi2DoStep (k + 1).
"""

from __future__ import annotations

from fmu_support import DescribedSlave, Var
from fmu_support.robot_parameters import declared
from orthoglide_control.sampling import PREVIEW_STEPS, PREVIEW_STEPS_RANGE, SAMPLE_TIME, SAMPLE_TIME_RANGE
from fmu_support.workarounds import hold_script_namespace
from orthoglide_model import RobotParameters, igm
from orthoglide_model.parameters import NOMINAL_FORCE, NOMINAL_LEG_LENGTH
from orthoglide_model.trajectories import PLANES, SHAPES, check_feasible, make_trajectory

hold_script_namespace(globals())  # runs at every instantiation: see fmu_support.workarounds

L0 = NOMINAL_LEG_LENGTH
_LEG = declared("leg_length")  # the range of the robot's leg_length, as the other FMUs declare it


def _vector(prefix: str, what: str, start: float) -> tuple[Var, ...]:
    return tuple(Var(f"{prefix}_{i}", "output", f"{what}, axis {a} [m]", "m", start)
                 for i, a in zip((1, 2, 3), "xyz"))


VARIABLES = (
    *_vector("q_ref_preview", "Reference actuator position preview_steps samples ahead, "
             "IGM(p(t + preview_steps Te))", L0),
    *_vector("q_ref", "Reference actuator position at the communication point, IGM(p(t))", L0),
    Var("x_ref", "output", "Reference platform position x at the communication point [m]", "m", 0.0),
    Var("y_ref", "output", "Reference platform position y (up) at the communication point [m]", "m", 0.0),
    Var("z_ref", "output", "Reference platform position z at the communication point [m]", "m", 0.0),
    Var("shape", "parameter", f"Figure: {', '.join(SHAPES)}", None, "triangle", type="string"),
    Var("max_acceleration", "parameter", "Peak platform acceleration magnitude (sets the duration; "
        "ignored by hold) [m/s2]", "m/s2", 1.0, min=1e-3, max=100.0),
    Var("size", "parameter", "Triangle edge or circle diameter (ignored by hold) [m]", "m", 0.05,
        min=1e-4, max=0.2),
    Var("center_x", "parameter", "Triangle centroid / circle centre / held point x [m]", "m", 0.0,
        min=-0.2, max=0.2),
    Var("center_y", "parameter", "Triangle centroid / circle centre / held point y [m]", "m", 0.0,
        min=-0.2, max=0.2),
    Var("center_z", "parameter", "Triangle centroid / circle centre / held point z [m]", "m", 0.0,
        min=-0.2, max=0.2),
    Var("plane", "parameter", f"Plane of the figure: {', '.join(PLANES)}", None, "xy", type="string"),
    Var("start_delay", "parameter", "Rest at the start point before the motion, >= preview_steps "
        "sample_time [s]", "s", 0.05, min=0.0, max=100.0),
    Var("preview_steps", "parameter", "Reference preview P in samples (q_ref_preview = r(t + P Te)); "
        "equal to the controller's", None, PREVIEW_STEPS, type="integer", min=PREVIEW_STEPS_RANGE[0],
        max=PREVIEW_STEPS_RANGE[1]),
    Var("sample_time", "parameter", "Sample time Te; do_step must use it [s]", "s", SAMPLE_TIME,
        min=SAMPLE_TIME_RANGE[0], max=SAMPLE_TIME_RANGE[1]),
    Var("leg_length", "parameter", "Nominal leg length L of the IGM [m]", "m", L0, min=_LEG.low, max=_LEG.high),
    Var("force_limit", "parameter", "Refuse a figure whose nominal inverse-dynamics forces exceed "
        "this, 0 = no check [N]", "N", NOMINAL_FORCE, min=0.0, max=1e5),
)

_OUTPUT_NAMES = tuple(v.name for v in VARIABLES if v.kind == "output")


class TrajectoryGenerator(DescribedSlave):
    """Triangle / circle / hold platform reference, its IGM and the IGM previewed preview_steps ahead."""

    VARIABLES = VARIABLES
    FEEDTHROUGH = False
    STATE_LAYOUT = "trajectory"
    DESCRIPTION = ("Orthoglide platform reference trajectories (paper §5.2): equilateral triangle with a "
                   "quintic rest-to-rest polynomial per edge, circle with a quintic angle profile, or hold; "
                   "duration set by the peak platform acceleration. Outputs p(t), IGM(p(t)) and "
                   "IGM(p(t + preview_steps Te)). SI units.")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._trajectory = None
        self._params = None
        self._index = 0  # k: the outputs are those of t0 + k Te (t0: the base's _start_time)

    def initialize_model(self) -> None:
        Te, P = self.sample_time, int(self.preview_steps)
        if self.start_delay < P * Te * (1.0 - 1e-9):
            raise ValueError(f"start_delay = {self.start_delay!r} s is too short: it must be >= "
                             f"preview_steps * sample_time = {P} * {Te} s = {P * Te:.6g} s, so that the "
                             "controller's reference FIFO is filled at rest")
        self._params = RobotParameters(leg_length_1=self.leg_length, leg_length_2=self.leg_length,
                                       leg_length_3=self.leg_length)
        self._trajectory = make_trajectory(
            shape=self.shape, max_acceleration=self.max_acceleration, size=self.size,
            center=(self.center_x, self.center_y, self.center_z), plane=self.plane,
            start_delay=self.start_delay)
        # checked at the samples the FMU outputs: the reference exists only there
        check_feasible(self._trajectory, self._params, self.force_limit, sample_time=self.sample_time)
        self._index = 0
        self._publish(0)

    def step(self, current_time: float, step_size: float) -> None:
        Te = self.sample_time
        if abs(step_size - Te) > 1e-9 * Te:
            raise ValueError(f"communication step {step_size!r} s differs from sample_time = {Te} s: "
                             "the reference is sampled at a fixed sample time")
        expected = self._start_time + self._index * Te
        if abs(current_time - expected) > 0.01 * Te:
            raise ValueError(f"current time {current_time!r} s differs from the expected communication "
                             f"point t0 + k Te = {expected:.9g} s (k = {self._index}): steps must follow "
                             "each other without gaps")
        self._publish(self._index + 1)  # a failed IGM refuses the sample with the state kept
        self._index += 1

    # -- FMU state (fmu_support.state_access) ---------------------------------------------------
    def model_state(self) -> dict:
        return {"index": (self._index,)}

    def restore_model_state(self, fields: dict) -> None:
        self._index = int(fields["index"][0])

    def discard_model(self) -> None:
        self._trajectory = None

    def _publish(self, index: int) -> None:
        Te, traj, params = self.sample_time, self._trajectory, self._params
        p = traj.position(index * Te)
        ahead = traj.position((index + int(self.preview_steps)) * Te)
        q, qa = igm(p, params), igm(ahead, params)  # both before any output changes
        self.x_ref, self.y_ref, self.z_ref = p
        self.q_ref_1, self.q_ref_2, self.q_ref_3 = q
        self.q_ref_preview_1, self.q_ref_preview_2, self.q_ref_preview_3 = qa
