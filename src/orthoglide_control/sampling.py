"""The outer loop's sample period and reference preview: the values the controller and trajectory
FMUs declare (default and allowed range), the built-in designs use and the applications (the CLI,
the scenarios) take as defaults. One place, since the FMUs, the designs and the hosts must agree.
"""

from __future__ import annotations

__all__ = ["SAMPLE_TIME", "SAMPLE_TIME_RANGE", "PREVIEW_STEPS", "PREVIEW_STEPS_RANGE"]

#: The paper's sample period Te [s]: the default ``sample_time`` of the FMUs and the built-in designs'.
SAMPLE_TIME = 2.5e-3
#: The ``sample_time`` range [s] the controller and trajectory FMUs accept, bounds included.
SAMPLE_TIME_RANGE = (1e-5, 1.0)
#: Default reference preview P [samples] for a dependency-ordered master (``preview_steps``).
PREVIEW_STEPS = 10
#: The ``preview_steps`` range [samples] the controller and trajectory FMUs accept.
PREVIEW_STEPS_RANGE = (0, 100)
