"""Gaussian sensor noise from the project's seeded generator (:mod:`orthoglide_model.rng`).

The native plant FMU draws the same numbers for the same seed (``native/common/rng.c``), so both
flavours of the plant measure the same noisy signals.
"""

from __future__ import annotations

import math

from .rng import BoxMuller

__all__ = ["GaussianNoise"]


class GaussianNoise:
    """Stream of independent N(0, variance) draws, reproducible from ``seed``.

    xoshiro256** seeded by SplitMix64 and the Box–Muller transform, cosine member first (defined
    in :mod:`orthoglide_model.rng`). The sequence depends only on the seed and on the number of
    draws.

    Parameters
    ----------
    seed : int
        Seed of the generator (>= 0).

    Examples
    --------
    >>> noise = GaussianNoise(0)
    >>> round(noise.standard(), 12), round(noise.sample(4.0), 12)
    (-0.014106797381, -2.017172945042)
    """

    def __init__(self, seed: int):
        self._draws = BoxMuller(seed)

    def standard(self) -> float:
        """One N(0, 1) draw."""
        return self._draws.next()

    def sample(self, variance: float) -> float:
        """One N(0, variance) draw (variance in the squared unit of the measured quantity).

        Parameters
        ----------
        variance : float
            Variance of the draw, in the squared unit of the measured quantity [per variable].
        """
        return math.sqrt(variance) * self._draws.next()

    def get_state(self) -> tuple:
        """The generator's state (:meth:`orthoglide_model.rng.BoxMuller.get_state`)."""
        return self._draws.get_state()

    def set_state(self, state: tuple) -> None:
        """Continue from a state of :meth:`get_state`.

        Parameters
        ----------
        state : tuple
            (xoshiro256** words, spare draw [1], whether it is pending).
        """
        self._draws.set_state(*state)
