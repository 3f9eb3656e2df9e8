"""FMPy master algorithm for orthoglide-fmi.

Every FMU is a black box here: this package imports FMPy (and numpy/pandas for results), never the
model or controller packages, so a foreign FMU is driven exactly like ours.
"""

from .component import FmuComponent, FmuError

__all__ = ["FmuComponent", "FmuError"]
