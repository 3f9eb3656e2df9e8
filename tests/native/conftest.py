"""Fixtures of the native-FMU tests: the native twins built from the current sources."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest


def _native_is_current(fmu_dir: Path) -> bool:
    from native_fmus import NATIVE_MODELS, native_source_hash

    manifest = fmu_dir / "native" / "manifest.json"
    python_manifest = fmu_dir / "manifest.json"
    if not manifest.exists() or not python_manifest.exists():
        return False
    data = json.loads(manifest.read_text())
    if data.get("native_source_hash") != native_source_hash():
        return False
    if data.get("source_hash") != json.loads(python_manifest.read_text()).get("source_hash"):
        return False
    from native_fmus.compiler import MINGW

    win64 = shutil.which(MINGW) is not None  # a build without the DLL is stale once mingw-w64 is there
    fmus = data.get("fmus", {})
    return all(m.model_identifier in fmus and fmus[m.model_identifier].get("win64") == win64
               and (fmu_dir / "native" / f"{m.model_identifier}.fmu").exists() for m in NATIVE_MODELS)


@pytest.fixture(scope="session")
def native_fmu_dir(fmu_dir) -> Path:
    """Folder of the native FMUs (``fmus/native``) built from the current C and Python sources."""
    if not _native_is_current(fmu_dir):
        from filelock_free import exclusive

        with exclusive(fmu_dir / ".native-build.lock"):
            if not _native_is_current(fmu_dir):
                from native_fmus import build_native_fmus
                from native_fmus.compiler import MINGW

                build_native_fmus(fmu_dir, fmu_dir / "native", win64=shutil.which(MINGW) is not None,
                                  progress=lambda line: None)
    return fmu_dir / "native"
