"""The FMI 3.0 native FMUs built from the current sources, for the FMI 3.0 tests of tests/native and
the container tests (imported by them: ``from fmi3_support import native_fmi3_fmu_dir``)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest


def fmi3_build_is_current(fmu_dir: Path) -> bool:
    """Whether ``<fmu_dir>/native-fmi3`` is current (:func:`native_builds.native_build_is_current`)."""
    from native_fmus.fmi3 import FMI3_FOLDER
    from native_builds import native_build_is_current

    return native_build_is_current(fmu_dir, FMI3_FOLDER)


@pytest.fixture(scope="session")
def native_fmi3_fmu_dir(fmu_dir) -> Path:
    """Folder of the FMI 3.0 native FMUs (``fmus/native-fmi3``), rebuilt when stale."""
    from native_fmus.fmi3 import FMI3_FOLDER

    if not fmi3_build_is_current(fmu_dir):
        from filelock_free import exclusive

        with exclusive(fmu_dir / ".native-fmi3-build.lock"):
            if not fmi3_build_is_current(fmu_dir):
                from native_fmus.compiler import MINGW
                from native_fmus.fmi3 import build_native_fmi3_fmus

                build_native_fmi3_fmus(fmu_dir, fmu_dir / FMI3_FOLDER, win64=shutil.which(MINGW) is not None,
                                       progress=lambda line: None)
    return fmu_dir / FMI3_FOLDER
