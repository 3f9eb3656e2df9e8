"""Gaussian sensor noise from a seeded generator."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["GaussianNoise"]


class GaussianNoise:
    """Stream of independent N(0, variance) draws, reproducible from ``seed``.

    Draws are generated in blocks (numpy's PCG64) and handed out one by one as floats, so the
    sequence depends only on the seed and on the number of draws, not on the block size.

    Parameters
    ----------
    seed : int
        Seed of the generator (>= 0).
    block : int
        Number of standard normal draws generated at once.
    """

    def __init__(self, seed: int, block: int = 6144):
        self._rng = np.random.default_rng(seed)
        self._block = block
        self._buffer: list[float] = []
        self._next = 0

    def standard(self) -> float:
        """One N(0, 1) draw."""
        if self._next >= len(self._buffer):
            self._buffer = self._rng.standard_normal(self._block).tolist()
            self._next = 0
        value = self._buffer[self._next]
        self._next += 1
        return value

    def sample(self, variance: float) -> float:
        """One N(0, variance) draw (variance in the squared unit of the measured quantity)."""
        return math.sqrt(variance) * self.standard()
