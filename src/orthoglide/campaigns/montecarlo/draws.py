"""The draws of a Monte Carlo campaign: sample i's plant parameters, uniform within
:data:`PARAMETER_RANGES`, and the seed of its sensor noise, from its own generator
``default_rng(SeedSequence(seed, spawn_key=(i,)))`` (independent of the number of samples)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

__all__ = ["PARAMETER_RANGES", "PARAMETER_MEANINGS", "NOISE_SEED_LIMIT", "Sample", "draw_sample"]


#: Uniform ranges of the drawn plant parameters: relative errors [1] of the masses (±20 %) and
#: frictions (±40 %) against the controllers' nominal model, absolute leg-length errors [m] (±0.3 mm).
PARAMETER_RANGES: Mapping[str, tuple[float, float]] = {
    "platform_mass_error": (-0.2, 0.2),      # [1]
    "carriage_mass_error": (-0.2, 0.2),      # [1]
    "rotor_mass_error": (-0.2, 0.2),         # [1]
    "leg_mass_error": (-0.2, 0.2),           # [1]
    "viscous_friction_error": (-0.4, 0.4),   # [1]
    "coulomb_friction_error": (-0.4, 0.4),   # [1]
    "leg_length_error_1": (-3e-4, 3e-4),     # [m]
    "leg_length_error_2": (-3e-4, 3e-4),     # [m]
    "leg_length_error_3": (-3e-4, 3e-4),     # [m]
}

#: What each drawn parameter is, and its unit (``[1]``: relative to the controllers' nominal value).
PARAMETER_MEANINGS: Mapping[str, tuple[str, str]] = {
    "platform_mass_error": ("platform + tool mass, relative error", "1"),
    "carriage_mass_error": ("carriage mass of each axis, relative error", "1"),
    "rotor_mass_error": ("reflected rotor + screw mass (inertia), relative error", "1"),
    "leg_mass_error": ("mass of each leg, relative error", "1"),
    "viscous_friction_error": ("viscous friction of each actuator, relative error", "1"),
    "coulomb_friction_error": ("Coulomb friction of each actuator, relative error", "1"),
    "leg_length_error_1": ("length error of leg 1 (x axis)", "m"),
    "leg_length_error_2": ("length error of leg 2 (y axis)", "m"),
    "leg_length_error_3": ("length error of leg 3 (z axis)", "m"),
}

NOISE_SEED_LIMIT = 2**31 - 1  # the plant's seed parameter range [0, 2^31 - 1]


@dataclass(frozen=True)
class Sample:
    """One drawn plant: its index, the plant parameter values and the seed of its sensor noise."""

    index: int
    parameters: Mapping[str, float]
    noise_seed: int


def draw_sample(seed: int, index: int,
                ranges: Mapping[str, tuple[float, float]] = PARAMETER_RANGES) -> Sample:
    """The plant of sample ``index`` of a campaign seeded with ``seed`` (independent of N).

    Examples
    --------
    >>> a, b = draw_sample(0, 3), draw_sample(0, 3)
    >>> a == b and abs(a.parameters["platform_mass_error"]) <= 0.2
    True
    """
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(index,)))
    values = {name: float(rng.uniform(low, high)) for name, (low, high) in ranges.items()}
    return Sample(index, values, int(rng.integers(0, NOISE_SEED_LIMIT, endpoint=True)))
