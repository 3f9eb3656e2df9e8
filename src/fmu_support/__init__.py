"""FMI plumbing shared by the orthoglide FMUs (pythonfmu): declarative variables, a standard-
conforming modelDescription, parameter validation through the FMU logger and the build check.

No physics here: the FMU classes are thin wrappers over ``orthoglide_model`` and
``orthoglide_control``.
"""

from .variables import Var, UNITS
from .slave import DescribedSlave
from .build_info import BUILD_INFO_FILE, BUNDLED_PACKAGES, source_hash, check_same_build

__all__ = [
    "Var",
    "UNITS",
    "DescribedSlave",
    "BUILD_INFO_FILE",
    "BUNDLED_PACKAGES",
    "source_hash",
    "check_same_build",
]
