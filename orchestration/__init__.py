"""FMPy master algorithm for orthoglide-fmi.

Every FMU is a black box here: this package imports FMPy (and numpy/pandas for results), never the
model or controller packages, so a foreign FMU is driven exactly like ours.
"""

from .component import FmuComponent, FmuError
from .master import EXCHANGES, Master, simulate
from .pool import ComponentPool
from .results import SimulationResult, write_result
from .system import ComponentSpec, Connection, SpecError, SystemSpec

__all__ = ["FmuComponent", "FmuError", "ComponentPool", "Master", "SimulationResult", "simulate", "EXCHANGES",
           "write_result", "ComponentSpec", "Connection", "SpecError", "SystemSpec"]
