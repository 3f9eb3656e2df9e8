"""OrthoglidePlant: the Orthoglide parallel robot as an FMI 2.0 co-simulation FMU.

Thin wrapper over :class:`orthoglide_model.PlantSimulator`: inputs are the actuator forces, outputs
the true and measured joint positions/velocities and the platform position. The outputs depend on
the state only (no direct feedthrough).
"""

from __future__ import annotations

from fmu_support import DescribedSlave, Var
from fmu_support.robot_parameters import model_parameter_vars, robot_parameters
from fmu_support.workarounds import hold_script_namespace
from orthoglide_model import PlantSimulator, RobotParameters, gravity_compensation

hold_script_namespace(globals())  # runs at every instantiation: see fmu_support.workarounds

_REL = dict(unit="1", min=-0.9, max=1.0)
_WITH_ERRORS = ("platform_mass", "carriage_mass", "rotor_mass", "leg_mass", "viscous_friction",
                "coulomb_friction")


def _vector(prefix: str, kind: str, what: str, unit: str, **extra) -> tuple[Var, ...]:
    return tuple(Var(f"{prefix}_{i}", kind, f"{what}, axis {a} [{unit}]", unit, **extra)
                 for i, a in zip((1, 2, 3), "xyz"))


# Start values of the forces: the static forces that hold the platform at rest at its start pose
# (the isotropic point) with the default parameters, g times the carriage, leg and platform masses
# each actuator carries: (0, 72.594, 0) N. A connected input never sees its start value (the
# controller sets it before every step); an FMU run alone on its DefaultExperiment (`fmpy simulate
# OrthoglidePlant.fmu`) then rests at the isotropic point for the whole run instead of falling out
# of the workspace at t = 0.29 s. Computed from the model, not typed in.
HOLDING_FORCES = gravity_compensation((0.0, 0.0, 0.0), RobotParameters.nominal())
_HOLDS = "; start: holds the platform at rest at the isotropic point with the default parameters"

VARIABLES = (
    *(Var(f"force_{i}", "input", f"Actuator force Γ_i, axis {a} [N]{_HOLDS} ({start:.6g} N)", "N", start,
          min=-1e4, max=1e4) for i, a, start in zip((1, 2, 3), "xyz", HOLDING_FORCES)),
    *_vector("q", "output", "True actuator position q_i", "m"),
    *_vector("qd", "output", "True actuator velocity q̇_i", "m/s"),
    *_vector("q_meas", "output", "Measured actuator position (true + Gaussian noise)", "m"),
    *_vector("qd_meas", "output", "Measured actuator velocity (true + Gaussian noise)", "m/s"),
    Var("x", "output", "Platform position x [m]", "m"),
    Var("y", "output", "Platform position y (up) [m]", "m"),
    Var("z", "output", "Platform position z [m]", "m"),
    Var("initial_x", "parameter", "Initial platform position x (at rest) [m]", "m", 0.0, min=-0.2, max=0.2),
    Var("initial_y", "parameter", "Initial platform position y (at rest) [m]", "m", 0.0, min=-0.2, max=0.2),
    Var("initial_z", "parameter", "Initial platform position z (at rest) [m]", "m", 0.0, min=-0.2, max=0.2),
    *model_parameter_vars("Nominal"),
    *(Var(f"leg_length_error_{i}", "parameter", f"Absolute error of leg {i}'s length (true = L + error) [m]",
          "m", 0.0, min=-0.01, max=0.01) for i in (1, 2, 3)),
    *(Var(f"{name}_error", "parameter", f"Relative error of {name} (true = nominal (1 + error)) [1]", **_REL,
          start=0.0) for name in _WITH_ERRORS),
    Var("position_noise_variance", "parameter", "Variance of the position sensor noise [m2]", "m2", 1e-9,
        min=0.0, max=1e-2),
    Var("velocity_noise_variance", "parameter", "Variance of the velocity sensor noise [m2/s2]", "m2/s2",
        0.0, min=0.0, max=1.0),
    Var("seed", "parameter", "Seed of the sensor-noise generator", None, 0, type="integer", min=0,
        max=2**31 - 1),
    Var("load_mass", "parameter", "Mass added to the platform at load_time (0: no load) [kg]", "kg", 0.0,
        min=0.0, max=50.0),
    Var("load_time", "parameter", "Time of the load step; the load acts on steps starting at or after "
        "it [s]", "s", 0.0, min=0.0),
    Var("max_substep", "parameter", "Largest RK4 sub-step; a communication step h is split into "
        "ceil(h/max_substep) sub-steps [s]", "s", 1.25e-3, min=1e-6, max=0.1),
)


class OrthoglidePlant(DescribedSlave):
    """Orthoglide plant: direct dynamic model (eq. 20), friction, uncertainty, noise and load."""

    VARIABLES = VARIABLES
    FEEDTHROUGH = False
    STATE_LAYOUT = "plant"
    DESCRIPTION = ("Orthoglide parallel robot (3 orthogonal prismatic actuators, parallelogram legs): "
                   "direct dynamics integrated by RK4, actuator friction, parameter and leg-length errors, "
                   "Gaussian sensor noise, step load on the platform. SI units. The force inputs start at the "
                   "static forces that hold the platform at rest at the isotropic point (default parameters), "
                   "so that the FMU run alone on its default experiment rests there.")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._plant = None

    def true_parameters(self) -> RobotParameters:
        """The robot simulated: nominal parameters with the relative and absolute errors applied."""
        errors = {f"{name}_error": getattr(self, f"{name}_error") for name in _WITH_ERRORS}
        errors.update({f"leg_length_error_{i}": getattr(self, f"leg_length_error_{i}") for i in (1, 2, 3)})
        return robot_parameters(self).with_errors(errors)

    def initialize_model(self) -> None:
        self._plant = PlantSimulator(
            self.true_parameters(),
            initial_position=(self.initial_x, self.initial_y, self.initial_z),
            position_noise_variance=self.position_noise_variance,
            velocity_noise_variance=self.velocity_noise_variance,
            seed=int(self.seed),
            load_mass=self.load_mass,
            load_time=self.load_time,
            max_substep=self.max_substep,
        )
        self._publish()

    def step(self, current_time: float, step_size: float) -> None:
        self._plant.step(current_time, step_size, (self.force_1, self.force_2, self.force_3))
        self._publish()

    # -- FMU state (fmu_support.state_access) ---------------------------------------------------
    def model_state(self) -> dict:
        state = self._plant.get_state()
        words, spare, has_spare = state["noise"]
        return {"p": state["p"], "pd": state["pd"], "q": state["q"], "qd": state["qd"], "noise_state": words,
                "noise_spare": (spare,), "noise_has_spare": (int(has_spare),)}

    def restore_model_state(self, fields: dict) -> None:
        # the measured outputs were restored with the other outputs
        self._plant.set_state({"p": fields["p"], "pd": fields["pd"], "q": fields["q"], "qd": fields["qd"],
                               "q_meas": (self.q_meas_1, self.q_meas_2, self.q_meas_3),
                               "qd_meas": (self.qd_meas_1, self.qd_meas_2, self.qd_meas_3),
                               "noise": (fields["noise_state"], fields["noise_spare"][0],
                                         bool(fields["noise_has_spare"][0]))})

    def discard_model(self) -> None:
        self._plant = None

    def _publish(self) -> None:
        plant = self._plant
        self.q_1, self.q_2, self.q_3 = plant.q
        self.qd_1, self.qd_2, self.qd_3 = plant.qd
        self.q_meas_1, self.q_meas_2, self.q_meas_3 = plant.q_meas
        self.qd_meas_1, self.qd_meas_2, self.qd_meas_3 = plant.qd_meas
        self.x, self.y, self.z = plant.p
