"""The project's random-number generator, defined here so that C and Python draw the same numbers.

Both flavours of the plant FMU (pythonfmu and native C, ``native/common/rng.c``) implement exactly
this definition; ``tests/native/twins/test_noise.py`` compares their draws bit for bit.

Definition
----------
- **Seeding: SplitMix64** (Steele, Lea & Flood 2014). State ``x`` (64 bit, starts at the seed);
  each call: ``x += 0x9E3779B97F4A7C15``, then ``z = x``,
  ``z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9``, ``z = (z ^ (z >> 27)) * 0x94D049BB133111EB``,
  return ``z ^ (z >> 31)`` (all arithmetic modulo 2⁶⁴).
- **Generator: xoshiro256\\*\\*** (Blackman & Vigna 2018). State ``s[0..3]`` = the first four
  SplitMix64 outputs of the seed. Each call returns ``rotl(s1 * 5, 7) * 9`` and then updates
  ``t = s1 << 17; s2 ^= s0; s3 ^= s1; s1 ^= s2; s0 ^= s3; s2 ^= t; s3 = rotl(s3, 45)``.
- **Uniforms.** ``u = ((x >> 11) + 1) · 2⁻⁵³`` lies in (0, 1] (never 0, so its logarithm is finite);
  ``v = (x >> 11) · 2⁻⁵³`` lies in [0, 1).
- **Normal transform: Box–Muller.** From one u (first 64-bit draw) and one v (second draw):
  ``r = sqrt(-2 ln u)``, ``θ = 2π v``; the pair is ``(r cos θ, r sin θ)``. The cosine member is
  handed out first, the sine member second, then a new pair is drawn.

The functions are plain IEEE double arithmetic (sqrt, log, cos, sin of the C library); on one
platform the C and the Python implementation give identical doubles.
"""

from __future__ import annotations

import math

__all__ = ["SplitMix64", "Xoshiro256StarStar", "BoxMuller", "MASK64"]

MASK64 = (1 << 64) - 1
_GOLDEN = 0x9E3779B97F4A7C15
_TWO_PI = 2.0 * math.pi
_TWO_M53 = 2.0 ** -53


class SplitMix64:
    """SplitMix64: a 64-bit generator used to seed :class:`Xoshiro256StarStar`.

    Parameters
    ----------
    seed : int
        Seed (its low 64 bits are used).

    Examples
    --------
    >>> hex(SplitMix64(0).next())  # first output for seed 0 (published reference value)
    '0xe220a8397b1dcdaf'
    """

    def __init__(self, seed: int):
        self.state = seed & MASK64

    def next(self) -> int:
        """Next 64-bit output (an int in [0, 2⁶⁴))."""
        self.state = (self.state + _GOLDEN) & MASK64
        z = self.state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK64
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK64
        return z ^ (z >> 31)


class Xoshiro256StarStar:
    """xoshiro256** seeded by four SplitMix64 outputs of ``seed`` (see the module docstring).

    Parameters
    ----------
    seed : int
        Seed of the SplitMix64 that fills the state.
    """

    __slots__ = ("s0", "s1", "s2", "s3")

    def __init__(self, seed: int):
        if not (isinstance(seed, int) and seed >= 0):
            raise ValueError(f"seed = {seed!r} must be an integer >= 0")
        mix = SplitMix64(seed)
        self.s0, self.s1, self.s2, self.s3 = mix.next(), mix.next(), mix.next(), mix.next()

    def next(self) -> int:
        """Next 64-bit output (an int in [0, 2⁶⁴))."""
        s0, s1, s2, s3 = self.s0, self.s1, self.s2, self.s3
        x = (s1 * 5) & MASK64
        result = ((((x << 7) | (x >> 57)) & MASK64) * 9) & MASK64
        t = (s1 << 17) & MASK64
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= t
        s3 = ((s3 << 45) | (s3 >> 19)) & MASK64
        self.s0, self.s1, self.s2, self.s3 = s0, s1, s2, s3
        return result

    def uniform_open0(self) -> float:
        """u in (0, 1]: ``((x >> 11) + 1) · 2⁻⁵³``."""
        return ((self.next() >> 11) + 1) * _TWO_M53

    def uniform(self) -> float:
        """v in [0, 1): ``(x >> 11) · 2⁻⁵³``."""
        return (self.next() >> 11) * _TWO_M53


class BoxMuller:
    """Standard normal draws by Box–Muller from :class:`Xoshiro256StarStar` (cosine member first).

    Parameters
    ----------
    seed : int
        Seed of the uniform generator.

    Examples
    --------
    >>> draws = BoxMuller(0)
    >>> round(draws.next(), 12), round(draws.next(), 12)
    (-0.014106797381, -1.008586472521)
    """

    __slots__ = ("_rng", "_spare", "_has_spare")

    def __init__(self, seed: int):
        self._rng = Xoshiro256StarStar(seed)
        self._spare = 0.0
        self._has_spare = False

    def next(self) -> float:
        """One N(0, 1) draw."""
        if self._has_spare:
            self._has_spare = False
            return self._spare
        u = self._rng.uniform_open0()
        v = self._rng.uniform()
        r = math.sqrt(-2.0 * math.log(u))
        theta = _TWO_PI * v
        self._spare = r * math.sin(theta)
        self._has_spare = True
        return r * math.cos(theta)

    def get_state(self) -> tuple[tuple[int, int, int, int], float, bool]:
        """The generator's state: the xoshiro256** words, the spare draw [1] and whether it is pending."""
        g = self._rng
        return (g.s0, g.s1, g.s2, g.s3), self._spare, self._has_spare

    def set_state(self, words, spare: float, has_spare: bool) -> None:
        """Continue from a state of :meth:`get_state`.

        Parameters
        ----------
        words : sequence of 4 int
            The xoshiro256** state, each in [0, 2⁶⁴).
        spare : float
            The sine member of the last pair [1].
        has_spare : bool
            Whether the next draw is ``spare``.
        """
        if len(words) != 4 or not all(0 <= int(w) <= MASK64 for w in words):
            raise ValueError(f"the generator's state needs 4 words in [0, 2**64), got {words!r}")
        g = self._rng
        g.s0, g.s1, g.s2, g.s3 = (int(w) for w in words)
        self._spare, self._has_spare = float(spare), bool(has_spare)
