"""Native (C99) FMI 2.0 co-simulation twins of the pythonfmu FMUs.

The C code lives in ``native/`` (see native/README.md and native/include/model.h); this package
generates each model's ``variables.h`` from its pythonfmu twin, compiles the linux64 and win64
binaries and packs FMUs that carry their sources. No physics here.
"""

from .build import NativeBuildError, build_native_fmu, build_native_fmus, native_source_hash
from .models import NATIVE_MODELS, NativeModel, native_model

__all__ = ["NativeBuildError", "build_native_fmu", "build_native_fmus", "native_source_hash", "NATIVE_MODELS",
           "NativeModel", "native_model"]
