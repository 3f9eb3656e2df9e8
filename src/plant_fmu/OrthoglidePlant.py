"""OrthoglidePlant: the Orthoglide parallel robot as an FMI 2.0 co-simulation FMU.

Thin wrapper over :class:`orthoglide_model.PlantSimulator`: inputs are the actuator forces, outputs
the true and measured joint positions/velocities and the platform position. The outputs depend on
the state only (no direct feedthrough).
"""

from __future__ import annotations

from fmu_support import DescribedSlave, Var
from fmu_support.workarounds import hold_script_namespace
from orthoglide_model import PlantSimulator, RobotParameters
from orthoglide_model.parameters import NOMINAL_LEG_LENGTH

hold_script_namespace(globals())  # runs at every instantiation: see fmu_support.workarounds

_NOMINAL = RobotParameters.nominal()
_REL = dict(unit="1", min=-0.9, max=1.0)


def _vector(prefix: str, kind: str, what: str, unit: str, **extra) -> tuple[Var, ...]:
    return tuple(Var(f"{prefix}_{i}", kind, f"{what}, axis {a} [{unit}]", unit, **extra)
                 for i, a in zip((1, 2, 3), "xyz"))


VARIABLES = (
    *_vector("force", "input", "Actuator force Γ_i", "N", min=-1e4, max=1e4),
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
    Var("leg_length", "parameter", "Nominal parallelogram leg length L [m]", "m", NOMINAL_LEG_LENGTH,
        min=0.0, max=2.0),
    *(Var(f"leg_length_error_{i}", "parameter", f"Absolute error of leg {i}'s length (true = L + error) [m]",
          "m", 0.0, min=-0.01, max=0.01) for i in (1, 2, 3)),
    Var("platform_mass", "parameter", "Nominal platform + tool mass m_p [kg]", "kg", _NOMINAL.platform_mass,
        min=0.0, max=100.0),
    Var("carriage_mass", "parameter", "Nominal carriage mass per axis [kg]", "kg", _NOMINAL.carriage_mass,
        min=0.0, max=100.0),
    Var("rotor_mass", "parameter", "Nominal rotor + screw inertia reflected to the axis [kg]", "kg",
        _NOMINAL.rotor_mass, min=0.0, max=100.0),
    Var("leg_mass", "parameter", "Nominal mass of one leg m_l [kg]", "kg", _NOMINAL.leg_mass, min=0.0, max=100.0),
    Var("viscous_friction", "parameter", "Nominal viscous actuator friction f_v [N.s/m]", "N.s/m",
        _NOMINAL.viscous_friction, min=0.0, max=1e4),
    Var("coulomb_friction", "parameter", "Nominal Coulomb actuator friction f_c [N]", "N",
        _NOMINAL.coulomb_friction, min=0.0, max=1e3),
    Var("friction_velocity", "parameter", "Smoothing velocity v_eps of f_c tanh(qd/v_eps) [m/s]", "m/s",
        _NOMINAL.friction_velocity, min=1e-6, max=1.0),
    *(Var(f"{name}_error", "parameter", f"Relative error of {name} (true = nominal (1 + error)) [1]", **_REL,
          start=0.0)
      for name in ("platform_mass", "carriage_mass", "rotor_mass", "leg_mass", "viscous_friction",
                   "coulomb_friction")),
    Var("gravity", "parameter", "Gravitational acceleration g, along -y [m/s2]", "m/s2", _NOMINAL.gravity,
        min=0.0, max=20.0),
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
    DESCRIPTION = ("Orthoglide parallel robot (3 orthogonal prismatic actuators, parallelogram legs): "
                   "direct dynamics integrated by RK4, actuator friction, parameter and leg-length errors, "
                   "Gaussian sensor noise, step load on the platform. SI units.")

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._plant = None

    def true_parameters(self) -> RobotParameters:
        """The robot simulated: nominal parameters with the relative and absolute errors applied."""
        nominal = RobotParameters(
            leg_length_1=self.leg_length, leg_length_2=self.leg_length, leg_length_3=self.leg_length,
            platform_mass=self.platform_mass, carriage_mass=self.carriage_mass, rotor_mass=self.rotor_mass,
            leg_mass=self.leg_mass, viscous_friction=self.viscous_friction,
            coulomb_friction=self.coulomb_friction, friction_velocity=self.friction_velocity,
            gravity=self.gravity)
        relative = {name: getattr(self, f"{name}_error") for name in
                    ("platform_mass", "carriage_mass", "rotor_mass", "leg_mass", "viscous_friction",
                     "coulomb_friction")}
        absolute = {f"leg_length_{i}": getattr(self, f"leg_length_error_{i}") for i in (1, 2, 3)}
        return nominal.perturbed(relative=relative, absolute=absolute)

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

    def _publish(self) -> None:
        plant = self._plant
        self.q_1, self.q_2, self.q_3 = plant.q
        self.qd_1, self.qd_2, self.qd_3 = plant.qd
        self.q_meas_1, self.q_meas_2, self.q_meas_3 = plant.q_meas
        self.qd_meas_1, self.qd_meas_2, self.qd_meas_3 = plant.qd_meas
        self.x, self.y, self.z = plant.p
