"""The tolerance within which a result may differ between C runtimes.

Bit for bit is the rule wherever the FMU binary and the C runtime are the same, and it is what the
tests assert for every runtime we can run here (glibc on x86-64, msvcrt under wine, glibc on
aarch64 under qemu). Not every libm function is correctly rounded, though: C99 asks nothing of
``sin``, ``cos``, ``tanh``, ``hypot``, ``log`` or ``pow`` (the native models call these), and another
C library (musl, macOS's libSystem, a future glibc) may return a result one unit in the last place
(ulp) away. Such a difference then travels through the closed loop. Measured: one ulp added to every
such call of the native FMUs moves the paper's default closed loop (RGPC, triangle, 5 m/s², load)
by up to 8.3e-14 m on q and 7.1e-9 N on the forces (``tests/native/platforms/test_libm_tolerance.py``
re-measures it). The tolerance below covers that with a margin of more than ten, and still sees any
change of a model or a design (the RGPC design's last-digit change of 1.3e-7 relative moved the
forces by 1.0e-5 N).

Use it as ``orthoglide compare RESULT REFERENCE --rtol 1e-9 --atol 1e-7``.
"""

__all__ = ["PLATFORM_RTOL", "PLATFORM_ATOL"]

#: Relative tolerance between C runtimes [-].
PLATFORM_RTOL = 1e-9
#: Absolute tolerance between C runtimes, in each column's SI unit (m, N, ...).
PLATFORM_ATOL = 1e-7
