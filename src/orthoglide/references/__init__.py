"""Reference results: each model alone (its DefaultExperiment, and driven by an input file) and the
paper's default closed loop, committed in ``references/`` and shipped in every FMU (FMI-LS-REF,
:mod:`native_fmus.ls_ref`). :mod:`.experiments` says what is recorded, :mod:`.alone` runs an FMU
alone in FMPy, :mod:`.closed_loop` runs the closed loop, :mod:`.suite` regenerates or checks them all
(``orthoglide references [--update]``)."""

from native_fmus.ls_ref import REFERENCES_ROOT

from .alone import Difference, ReferenceRunError, check_model, embedded_references
from .experiments import CLOSED_LOOP, CLOSED_LOOP_COLUMNS, MODEL_REFERENCES, model_reference
from .suite import FLAVOURS, check_references, reference_names, update_references

__all__ = ["REFERENCES_ROOT", "Difference", "ReferenceRunError", "check_model", "embedded_references", "CLOSED_LOOP",
           "CLOSED_LOOP_COLUMNS", "MODEL_REFERENCES", "model_reference", "FLAVOURS", "check_references",
           "reference_names", "update_references"]
