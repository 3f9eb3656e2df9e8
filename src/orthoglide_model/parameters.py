"""Geometric and dynamic parameters of the Orthoglide, nominal values and perturbed "true" sets.

Geometry: Chablat & Wenger (2003), Pashkevich et al. (2005): leg length L = 0.31058 m, a Cartesian
workspace cube of 200 mm edge and the joint range [0.1268, 0.3838] m. The cube is not centred on
the isotropic point p = 0: with corner coordinates c ± 0.1 m, c = -0.02678 m, the IGM maps the cube
exactly onto that joint range (q_max = c + 0.1 + L, q_min = c - 0.1 + sqrt(L² - 2 (c - 0.1)²)).

Dynamics: the identified parameters of Guegan, Khalil & Lemoine (2003) are not public in a form we
could read; the masses and frictions below are PROPOSED values sized to fit the prototype's 400 N
nominal force, 20 m/s² and 1.2 m/s (see docs/design.md §4).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Mapping

from .errors import ParameterError

__all__ = ["RobotParameters", "Workspace", "NOMINAL_LEG_LENGTH", "NOMINAL_FORCE", "Declared",
           "declared_parameters"]

NOMINAL_LEG_LENGTH = 0.31058  # L [m]
#: The prototype's nominal actuator force [N], which the paper measures GPC's noisy forces against (Fig. 13).
NOMINAL_FORCE = 400.0


@dataclass(frozen=True)
class Declared:
    """What the FMUs of both flavours declare of one robot parameter, beside its default.

    This is the one declaration a robot parameter has: the pythonfmu FMUs' variables
    (``fmu_support.robot_parameters``), the native FMUs' C constants and checks (the generated
    ``robot_parameters.h`` of ``native_fmus.robot_constants``) and the validation below all
    read it from the field's metadata.

    Attributes
    ----------
    unit : str
        FMU unit name (``fmu_support.variables.UNITS``).
    text : str
        Description of the FMU variable, with the paper's symbol.
    low, high : float
        Range the FMUs declare and enforce, in ``unit`` [per variable].
    positive : bool
        The model needs the value > 0 (else >= 0).
    """

    unit: str
    text: str
    low: float
    high: float
    positive: bool = False


def _parameter(default: float, declared: Declared):
    return field(default=default, metadata={"declared": declared})


# the three legs share one FMU variable, leg_length
_LEG_LENGTH = Declared("m", "leg length L, same for the three parallelograms", 0.0, 2.0, positive=True)


@dataclass(frozen=True)
class Workspace:
    """Cartesian cube and joint range in which the model is valid.

    Attributes
    ----------
    cube_min, cube_max : float
        Bounds of the platform coordinates x, y, z [m] (same on every axis).
    joint_min, joint_max : float
        Actuator position range [m].
    """

    cube_min: float = -0.12678
    cube_max: float = 0.07322
    joint_min: float = 0.1268
    joint_max: float = 0.3838

    def __post_init__(self):
        _require_finite("cube_min", self.cube_min)
        _require_finite("cube_max", self.cube_max)
        _require_finite("joint_min", self.joint_min)
        _require_finite("joint_max", self.joint_max)
        if not self.cube_min < 0.0 < self.cube_max:
            raise ParameterError(
                f"workspace cube [{self.cube_min}, {self.cube_max}] m must contain the isotropic point 0"
            )
        if not 0.0 < self.joint_min < self.joint_max:
            raise ParameterError(
                f"joint range [{self.joint_min}, {self.joint_max}] m must satisfy 0 < joint_min < joint_max"
            )

    @property
    def largest_radial_offset(self) -> float:
        """Largest sqrt(p_j² + p_k²) over the cube [m]: a leg must be longer than this."""
        a = max(abs(self.cube_min), abs(self.cube_max))
        return math.sqrt(2.0) * a


@dataclass(frozen=True)
class RobotParameters:
    """Parameters of one Orthoglide (nominal or "true").

    Attributes
    ----------
    leg_length_1, leg_length_2, leg_length_3 : float
        Parallelogram leg lengths L_i [m]; unequal values model assembly errors.
    platform_mass : float
        Moving platform with tool m_p [kg].
    carriage_mass : float
        Linear-actuator carriage, per axis [kg].
    rotor_mass : float
        Rotor and ball-screw inertia reflected to the actuator axis, per axis [kg]: inertia along
        the axis only, no weight (rotor and screw do not rise with the carriage).
    leg_mass : float
        One leg m_l [kg], modelled as a slender bar between carriage and platform
        (kinetic energy m_l/6 (v_B² + v_B·v_C + v_C²)).
    viscous_friction : float
        Viscous actuator friction f_v [N·s/m], per axis.
    coulomb_friction : float
        Coulomb actuator friction f_c [N], per axis.
    friction_velocity : float
        Smoothing velocity v_ε [m/s] of the Coulomb term f_c·tanh(q̇/v_ε).
    gravity : float
        Gravitational acceleration g [m/s²], acting along -y.
    workspace : Workspace
        Validity domain of the model.
    """

    leg_length_1: float = _parameter(NOMINAL_LEG_LENGTH, _LEG_LENGTH)
    leg_length_2: float = _parameter(NOMINAL_LEG_LENGTH, _LEG_LENGTH)
    leg_length_3: float = _parameter(NOMINAL_LEG_LENGTH, _LEG_LENGTH)
    platform_mass: float = _parameter(3.0, Declared("kg", "platform + tool mass m_p", 0.0, 100.0, positive=True))
    carriage_mass: float = _parameter(2.0, Declared("kg", "carriage mass per axis", 0.0, 100.0))
    rotor_mass: float = _parameter(6.0, Declared("kg", "rotor + screw inertia reflected to the axis, per axis",
                                                 0.0, 100.0))
    leg_mass: float = _parameter(1.2, Declared("kg", "mass of one leg m_l", 0.0, 100.0))
    viscous_friction: float = _parameter(40.0, Declared("N.s/m", "viscous actuator friction f_v", 0.0, 1e4))
    coulomb_friction: float = _parameter(20.0, Declared("N", "Coulomb actuator friction f_c", 0.0, 1e3))
    friction_velocity: float = _parameter(1e-2, Declared("m/s", "smoothing velocity v_eps of f_c tanh(qd/v_eps)",
                                                         1e-6, 1.0, positive=True))
    gravity: float = _parameter(9.81, Declared("m/s2", "gravitational acceleration g, along -y", 0.0, 20.0))
    workspace: Workspace = field(default_factory=Workspace)

    def __post_init__(self):
        for name in _POSITIVE_FIELDS:
            _require_positive(name, getattr(self, name))
        for name in _NON_NEGATIVE_FIELDS:
            _require_non_negative(name, getattr(self, name))
        needed = self.workspace.largest_radial_offset
        for i, L in enumerate(self.leg_lengths, start=1):
            if L <= needed:
                raise ParameterError(
                    f"leg_length_{i} = {L} m is too short for the workspace: it must exceed "
                    f"{needed:.6g} m (the largest sqrt(p_j² + p_k²) over the cube)"
                )

    @property
    def leg_lengths(self) -> tuple[float, float, float]:
        """(L_1, L_2, L_3) [m]."""
        return (self.leg_length_1, self.leg_length_2, self.leg_length_3)

    @property
    def actuator_mass(self) -> float:
        """Carriage plus reflected rotor mass per axis m_a [kg]."""
        return self.carriage_mass + self.rotor_mass

    @classmethod
    def nominal(cls) -> "RobotParameters":
        """The nominal (proposed) parameter set."""
        return cls()

    def replace(self, **changes) -> "RobotParameters":
        """Copy with some fields changed (validated).

        Parameters
        ----------
        **changes : float or Workspace
            Field name -> new value, in the field's unit [per variable].
        """
        return dataclasses.replace(self, **changes)

    def perturbed(
        self,
        relative: Mapping[str, float] | None = None,
        absolute: Mapping[str, float] | None = None,
    ) -> "RobotParameters":
        """Derive a "true" parameter set from errors with respect to this one.

        Parameters
        ----------
        relative : mapping, optional
            Field name -> relative error [1]; the field becomes ``value * (1 + error)``.
        absolute : mapping, optional
            Field name -> absolute error in the field's unit; added after the relative error.

        Examples
        --------
        >>> true = RobotParameters.nominal().perturbed(
        ...     relative={"platform_mass": 0.1}, absolute={"leg_length_1": 2e-4})
        >>> round(true.platform_mass, 6), round(true.leg_length_1, 6)
        (3.3, 0.31078)
        """
        values = {}
        for name, error in (relative or {}).items():
            _check_field_name(name)
            _require_finite(f"relative error of {name}", error)
            values[name] = getattr(self, name) * (1.0 + error)
        for name, error in (absolute or {}).items():
            _check_field_name(name)
            _require_finite(f"absolute error of {name}", error)
            values[name] = values.get(name, getattr(self, name)) + error
        return dataclasses.replace(self, **values)

    def with_errors(self, errors: Mapping[str, float]) -> "RobotParameters":
        """:meth:`perturbed` with errors named like the plant FMU's parameters.

        ``<field>_error`` is a relative error [1] of ``<field>``; ``leg_length_error_i`` is an
        absolute error [m] of leg i's length.

        Parameters
        ----------
        errors : mapping of str to float
            Error name -> value: ``<field>_error`` relative [1], ``leg_length_error_i`` absolute [m].

        Examples
        --------
        >>> true = RobotParameters.nominal().with_errors({"leg_mass_error": 0.5, "leg_length_error_2": -1e-4})
        >>> round(true.leg_mass, 6), round(true.leg_length_2, 6)
        (1.8, 0.31048)
        """
        relative, absolute = {}, {}
        for key, value in errors.items():
            if key.startswith("leg_length_error_"):
                absolute[f"leg_length_{key[len('leg_length_error_'):]}"] = value
            elif key.endswith("_error"):
                relative[key[: -len("_error")]] = value
            else:
                raise ParameterError(f"error name {key!r} must read '<parameter>_error' or 'leg_length_error_<i>'")
        return self.perturbed(relative=relative, absolute=absolute)


def declared_parameters() -> tuple[tuple[str, float, Declared], ...]:
    """(field name, nominal value, :class:`Declared`) of every scalar parameter, in field order."""
    return tuple((f.name, f.default, f.metadata["declared"]) for f in dataclasses.fields(RobotParameters)
                 if "declared" in f.metadata)


# checked in this order (the first failure is the message): the positive fields, then the others
_POSITIVE_FIELDS = tuple(name for name, _, d in declared_parameters() if d.positive)
_NON_NEGATIVE_FIELDS = tuple(name for name, _, d in declared_parameters() if not d.positive)
SCALAR_FIELDS = _POSITIVE_FIELDS + _NON_NEGATIVE_FIELDS


def _check_field_name(name: str) -> None:
    if name not in SCALAR_FIELDS:
        raise ParameterError(f"unknown parameter {name!r}; allowed: {', '.join(SCALAR_FIELDS)}")


def _require_finite(name: str, value: float) -> None:
    if not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"{name} = {value!r} must be a finite number")


def _require_positive(name: str, value: float) -> None:
    _require_finite(name, value)
    if value <= 0.0:
        raise ParameterError(f"{name} = {value!r} must be > 0")


def _require_non_negative(name: str, value: float) -> None:
    _require_finite(name, value)
    if value < 0.0:
        raise ParameterError(f"{name} = {value!r} must be >= 0")
