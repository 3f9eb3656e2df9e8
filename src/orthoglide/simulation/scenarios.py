"""Scenarios: from a few user-level settings to the :class:`orchestration.SystemSpec` of one run.

The system is always trajectory -> controller -> plant with the standard controller I/O; the
controller is one of ours by name (``ctc``, ``gpc``, ``rgpc``) or any FMU given by path.

The paper's simulation conditions (§5.1) have no published numbers; :data:`PAPER_UNCERTAINTY` is
our proposed set: the plant ("true" robot) differs from the controllers' nominal model by these
relative mass and friction errors and leg-length errors. The friction errors make the controllers'
identified friction estimate 80 % of the true friction (docs/design.md §5).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Mapping

from orchestration import ComponentSpec, Connection, SystemSpec
from orchestration.model_descriptions import model_description
from orchestration.parameter_types import convert_parameter
from orthoglide_control.sampling import PREVIEW_STEPS, SAMPLE_TIME  # Te [s], as the FMUs declare it
from ..errors import ScenarioError

__all__ = ["Scenario", "PAPER_UNCERTAINTY", "CONTROLLER_FMUS", "TRAJECTORIES", "build_system",
           "parse_param", "ScenarioError", "STANDARD_INPUTS", "STANDARD_OUTPUTS"]

BASE_PREVIEW = PREVIEW_STEPS  # samples of reference preview for a dependency-ordered master
CONTROLLER_FMUS = {"ctc": "CtcController.fmu", "gpc": "GpcController.fmu", "rgpc": "RgpcController.fmu"}
TRAJECTORIES = ("triangle", "circle", "hold")
STANDARD_INPUTS = tuple(f"{p}_{i}" for p in ("q_ref_preview", "q_meas", "qd_meas") for i in (1, 2, 3))
STANDARD_OUTPUTS = tuple(f"force_{i}" for i in (1, 2, 3))

PAPER_UNCERTAINTY: Mapping[str, float] = {
    "platform_mass_error": 0.10,     # [1]
    "carriage_mass_error": 0.05,     # [1]
    "rotor_mass_error": -0.05,       # [1]
    "leg_mass_error": 0.10,          # [1]
    "viscous_friction_error": 0.25,  # [1]: the estimate is 1/1.25 = 80 % of the true value
    "coulomb_friction_error": 0.25,  # [1]
    "leg_length_error_1": 2.0e-4,    # [m]
    "leg_length_error_2": -1.5e-4,   # [m]
    "leg_length_error_3": 1.0e-4,    # [m]
}


@dataclass(frozen=True)
class Scenario:
    """One closed-loop run.

    Attributes
    ----------
    controller : str
        ``ctc``, ``gpc``, ``rgpc`` or the path of an FMU with the standard controller I/O.
    trajectory : str
        ``triangle``, ``circle`` or ``hold``.
    max_acceleration : float
        Peak platform acceleration of the figure [m/s²].
    size : float
        Triangle edge / circle diameter [m].
    noise_variance : float
        Position-sensor noise variance [m²] (paper: 1e-9).
    seed : int
        Seed of the plant's sensor noise.
    load_mass, load_time : float
        Step load on the platform [kg] applied at [s] (0 kg: none).
    uncertainty : bool
        Apply :data:`PAPER_UNCERTAINTY` to the plant.
    start_delay : float
        Rest before the figure starts [s].
    settle_time : float
        Time simulated after the figure ends [s] (ignored when ``stop_time`` is given).
    stop_time : float, optional
        End of the run [s]; default: end of the figure + ``settle_time``.
    exchange : str
        ``ordered`` (our master) or ``jacobi`` (reproduces a Jacobi host); ``jacobi`` selects the
        controllers' one-sample-delay designs and one more sample of reference preview.
    params : mapping
        Extra ``"component.name" -> value`` start values (override everything else).
    fmu_dir : path
        Folder of the built FMUs.
    """

    controller: str = "gpc"
    trajectory: str = "triangle"
    max_acceleration: float = 1.0
    size: float = 0.05
    noise_variance: float = 1e-9
    seed: int = 0
    load_mass: float = 0.0
    load_time: float = 0.0
    uncertainty: bool = True
    start_delay: float = 0.05
    settle_time: float = 0.1
    stop_time: float | None = None
    exchange: str = "ordered"
    params: Mapping[str, object] = field(default_factory=dict)
    fmu_dir: str = "fmus"

    @property
    def loop_delay_steps(self) -> int:
        return 1 if self.exchange == "jacobi" else 0

    @property
    def preview_steps(self) -> int:
        return BASE_PREVIEW + self.loop_delay_steps

    def replace(self, **changes) -> "Scenario":
        return replace(self, **changes)


def _check(scenario: Scenario) -> None:
    if scenario.trajectory not in TRAJECTORIES:
        raise ScenarioError(f"trajectory = {scenario.trajectory!r}; allowed: {', '.join(TRAJECTORIES)}")
    if scenario.exchange not in ("ordered", "jacobi"):
        raise ScenarioError(f"exchange = {scenario.exchange!r}; allowed: ordered, jacobi")
    for name, low in (("max_acceleration", 0.0), ("size", 0.0)):
        value = getattr(scenario, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value > low):
            raise ScenarioError(f"{name} = {value!r} must be a finite number > {low}")
    for name in ("noise_variance", "load_mass", "load_time", "start_delay", "settle_time"):
        value = getattr(scenario, name)
        if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
            raise ScenarioError(f"{name} = {value!r} must be a finite number >= 0")
    if not (isinstance(scenario.seed, int) and 0 <= scenario.seed < 2**31):
        raise ScenarioError(f"seed = {scenario.seed!r} must be an integer in [0, 2^31 - 1]")


def controller_path(scenario: Scenario) -> Path:
    """The controller FMU: ours by name, or a user FMU checked for the standard I/O."""
    name = scenario.controller
    if name in CONTROLLER_FMUS:
        path = Path(scenario.fmu_dir) / CONTROLLER_FMUS[name]
        if not path.exists():
            raise ScenarioError(f"{path} not found: run `orthoglide build` (or `make fmus`) first")
        return path
    path = Path(name)
    if not path.exists():
        raise ScenarioError(f"controller = {name!r} is neither one of {', '.join(CONTROLLER_FMUS)} nor an "
                            "existing FMU file")
    check_standard_io(path)
    return path


def check_standard_io(path: Path) -> None:
    """Raise ScenarioError if the FMU at ``path`` lacks the standard controller inputs/outputs."""
    try:
        md = model_description(path)
    except Exception as err:
        raise ScenarioError(f"controller {path} is not a valid FMU: {err}") from None
    variables = {v.name: v for v in md.modelVariables}
    missing_in = [n for n in STANDARD_INPUTS if getattr(variables.get(n), "causality", None) != "input"]
    missing_out = [n for n in STANDARD_OUTPUTS if getattr(variables.get(n), "causality", None) != "output"]
    if missing_in or missing_out:
        raise ScenarioError(f"controller {path} lacks the standard controller I/O: missing inputs "
                            f"{missing_in}, missing outputs {missing_out}")
    if md.coSimulation is None:
        raise ScenarioError(f"controller {path} does not support co-simulation")


def reference_trajectory(scenario: Scenario):
    """The platform reference of ``scenario`` (orthoglide_model.trajectories.PlatformTrajectory)."""
    from orthoglide_model.trajectories import make_trajectory

    return make_trajectory(scenario.trajectory, scenario.max_acceleration, size=scenario.size,
                           start_delay=scenario.start_delay)


def trajectory_end_time(scenario: Scenario) -> float:
    """Time [s] at which the reference figure ends (start delay + motion)."""
    return reference_trajectory(scenario).end_time


def stop_time(scenario: Scenario) -> float:
    """End of the run [s], a whole number of samples."""
    end = scenario.stop_time
    if end is None:
        end = max(trajectory_end_time(scenario), scenario.load_time) + scenario.settle_time
    if not (math.isfinite(end) and end > 0):
        raise ScenarioError(f"stop_time = {end!r} s must be > 0")
    return math.ceil(round(end / SAMPLE_TIME, 6)) * SAMPLE_TIME


def parse_param(text: str) -> tuple[str, str]:
    """``"plant.seed=3"`` -> ``("plant.seed", "3")``: the value stays text until it is converted to the
    FMI type the FMU declares for the parameter (:func:`orchestration.parameter_types.convert_parameter`)."""
    key, sep, raw = text.partition("=")
    if not sep or key.count(".") < 1 or not key.split(".", 1)[0].strip() or not key.split(".", 1)[1].strip():
        raise ScenarioError(f"--param {text!r} must read COMPONENT.NAME=VALUE")
    return key.strip(), raw.strip()


def _component_parameters(scenario: Scenario, paths: dict[str, Path]) -> dict[str, dict]:
    start = reference_trajectory(scenario).start_point  # the robot starts at rest on the figure
    plant = {"position_noise_variance": scenario.noise_variance, "seed": scenario.seed,
             "load_mass": scenario.load_mass, "load_time": scenario.load_time,
             "initial_x": start[0], "initial_y": start[1], "initial_z": start[2]}
    if scenario.uncertainty:
        plant.update(PAPER_UNCERTAINTY)
    trajectory = {"shape": scenario.trajectory, "max_acceleration": float(scenario.max_acceleration),
                  "size": float(scenario.size), "start_delay": float(scenario.start_delay),
                  "preview_steps": scenario.preview_steps, "sample_time": SAMPLE_TIME}
    controller = {"loop_delay_steps": scenario.loop_delay_steps, "preview_steps": scenario.preview_steps,
                  "sample_time": SAMPLE_TIME}
    values = {"trajectory": trajectory, "controller": controller, "plant": plant}
    known = {name: {v.name: v for v in model_description(path).modelVariables}
             for name, path in paths.items()}
    # a foreign controller gets only the parameters it declares
    values["controller"] = {k: v for k, v in controller.items() if k in known["controller"]}
    for key, value in scenario.params.items():
        component, dot, name = str(key).partition(".")
        if not dot or not component or not name:
            raise ScenarioError(f"parameter {key!r} must read 'COMPONENT.NAME' (components: {', '.join(values)})")
        if component not in values:
            raise ScenarioError(f"--param {key}: unknown component {component!r}; known: {', '.join(values)}")
        var = known[component].get(name)
        if var is None or var.causality != "parameter":
            names = sorted(v for v, d in known[component].items() if d.causality == "parameter")
            raise ScenarioError(f"--param {key}: {paths[component].name} has no parameter {name!r}; "
                                f"parameters: {', '.join(names)}")
        values[component][name] = convert_parameter(key, value, var.type)  # before any FMU is instantiated
    return values


def build_system(scenario: Scenario) -> tuple[SystemSpec, float]:
    """The system description and the stop time [s] of ``scenario``."""
    _check(scenario)
    paths = {"trajectory": Path(scenario.fmu_dir) / "TrajectoryGenerator.fmu",
             "controller": controller_path(scenario),
             "plant": Path(scenario.fmu_dir) / "OrthoglidePlant.fmu"}
    for name in ("trajectory", "plant"):
        if not paths[name].exists():
            raise ScenarioError(f"{paths[name]} not found: run `orthoglide build` (or `make fmus`) first")
    parameters = _component_parameters(scenario, paths)
    connections = []
    for i in (1, 2, 3):
        connections += [
            Connection("trajectory", f"q_ref_preview_{i}", "controller", f"q_ref_preview_{i}"),
            Connection("plant", f"q_meas_{i}", "controller", f"q_meas_{i}"),
            Connection("plant", f"qd_meas_{i}", "controller", f"qd_meas_{i}"),
            Connection("controller", f"force_{i}", "plant", f"force_{i}"),
        ]
    components = tuple(ComponentSpec(name, str(paths[name]), parameters[name])
                       for name in ("trajectory", "controller", "plant"))
    return SystemSpec(components, tuple(connections)), stop_time(scenario)
