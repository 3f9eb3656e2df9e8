"""The FMI 3.0 native FMUs built from the current sources, for tests/native/test_fmi3_*.py and the
container tests (imported by them: ``from fmi3_support import native_fmi3_fmu_dir``)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest


def fmi3_build_is_current(fmu_dir: Path) -> bool:
    """Whether ``<fmu_dir>/native-fmi3`` holds every model, built from the current C sources and
    pythonfmu twins, with a win64 DLL exactly when mingw-w64 is installed."""
    from native_fmus import NATIVE_MODELS, native_source_hash
    from native_fmus.compiler import MINGW
    from native_fmus.fmi3 import FMI3_FOLDER

    manifest = fmu_dir / FMI3_FOLDER / "manifest.json"
    python_manifest = fmu_dir / "manifest.json"
    if not manifest.exists() or not python_manifest.exists():
        return False
    data = json.loads(manifest.read_text())
    if data.get("native_source_hash") != native_source_hash():
        return False
    if data.get("source_hash") != json.loads(python_manifest.read_text()).get("source_hash"):
        return False
    win64 = shutil.which(MINGW) is not None
    fmus = data.get("fmus", {})
    return all(m.model_identifier in fmus and fmus[m.model_identifier].get("win64") == win64
               and (fmu_dir / FMI3_FOLDER / f"{m.model_identifier}.fmu").exists() for m in NATIVE_MODELS)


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
