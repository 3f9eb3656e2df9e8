"""Shared fixtures: the built FMUs of both flavours (rebuilt when the sources changed since the last
build): the pythonfmu ones in ``fmus/`` and their native twins in ``fmus/native/``."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "fmus"


def _build_is_current() -> bool:
    from orthoglide.build import FMU_SOURCES, build_hash
    from native_fmus.ls_ref import references_hash
    from orthoglide.environment import lock_sha256
    from native_fmus.reproducible import source_date_epoch

    manifest = FMU_DIR / "manifest.json"
    if not manifest.exists():
        return False
    data = json.loads(manifest.read_text())
    if data.get("build_hash") != build_hash():  # packages, FMU scripts, loader patch and shim, build code
        return False
    if data.get("references_hash") != references_hash():  # the FMUs ship references/ (FMI-LS-REF)
        return False
    if data.get("lock", {}).get("sha256") != lock_sha256():  # made in another environment than the lock's
        return False
    if data.get("source_date_epoch") != source_date_epoch():  # their date: a new commit dates them anew
        return False
    return all((FMU_DIR / f"{s.model_identifier}.fmu").exists() for s in FMU_SOURCES)


@pytest.fixture(scope="session")
def fmu_dir() -> Path:
    """Folder of the FMUs built from the current sources (``make test`` builds them first)."""
    if not _build_is_current():
        from filelock_free import exclusive

        with exclusive(FMU_DIR / ".build.lock"):
            if not _build_is_current():
                from orthoglide.build import build_fmus

                build_fmus(FMU_DIR, progress=lambda line: None)
    return FMU_DIR


def _native_is_current(fmu_dir: Path) -> bool:
    from native_builds import native_build_is_current

    return native_build_is_current(fmu_dir, "native")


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
