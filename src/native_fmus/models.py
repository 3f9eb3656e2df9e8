"""The native models: one entry per FMU (data-driven; adding a model is one entry here).

Each entry names the pythonfmu twin (its model identifier, also the native FMU's) and the folder
under ``native/`` that holds the model's ``model_state.h`` and ``model.c`` (native/include/model.h
is the contract). ``resources`` optionally writes extra files into the FMU's ``resources/``
folder (e.g. a controller's built-in designs).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

from .controller_designs import design_sources

__all__ = ["NativeModel", "NATIVE_MODELS", "NATIVE_ROOT", "native_model"]

NATIVE_ROOT = Path(__file__).resolve().parent.parent.parent / "native"


@dataclass(frozen=True)
class NativeModel:
    """One native FMU.

    Attributes
    ----------
    model_identifier : str
        Identifier of the pythonfmu twin and of the native FMU (``fmus/<id>.fmu`` and
        ``fmus/native/<id>.fmu``).
    folder : str
        Model folder under ``native/`` (``model_state.h``, ``model.c`` and any other ``*.c``/``*.h``).
    resources : callable, optional
        ``resources(folder: Path)`` writes extra files into the FMU's ``resources/`` folder.
    sources : callable, optional
        ``sources(python_fmu: Path, folder: Path)`` writes generated C files into ``sources/``
        before compilation (a controller's ``designs.h``, from its twin's designs).
    """

    model_identifier: str
    folder: str
    resources: Optional[Callable[[Path], None]] = None
    sources: Optional[Callable[[Path, Path], None]] = None


NATIVE_MODELS: tuple[NativeModel, ...] = (
    NativeModel("OrthoglidePlant", "plant"),
    NativeModel("TrajectoryGenerator", "trajectory"),
    NativeModel("CtcController", "controller", sources=design_sources("ctc")),
    NativeModel("GpcController", "controller", sources=design_sources("gpc")),
    NativeModel("RgpcController", "controller", sources=design_sources("rgpc")),
)


def native_model(model_identifier: str) -> NativeModel:
    """The entry of ``model_identifier``; KeyError lists the known ones."""
    for model in NATIVE_MODELS:
        if model.model_identifier == model_identifier:
            return model
    raise KeyError(f"no native model {model_identifier!r}; known: {[m.model_identifier for m in NATIVE_MODELS]}")
