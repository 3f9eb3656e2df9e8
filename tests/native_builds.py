"""Whether a folder of native FMUs is current (imported by tests/conftest.py and fmi3_support.py)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path


def native_build_is_current(fmu_dir: Path, folder: str) -> bool:
    """Whether ``<fmu_dir>/<folder>`` (``native``, ``native-fmi3``) holds every model, built from the
    current C sources, pythonfmu twins and references/, with a win64 DLL exactly when mingw-w64 is installed (a
    build without the DLL is stale once mingw-w64 is there)."""
    from native_fmus import NATIVE_MODELS, native_source_hash
    from native_fmus.compiler import MINGW
    from native_fmus.ls_ref import references_hash
    from native_fmus.reproducible import source_date_epoch

    manifest = fmu_dir / folder / "manifest.json"
    python_manifest = fmu_dir / "manifest.json"
    if not manifest.exists() or not python_manifest.exists():
        return False
    data = json.loads(manifest.read_text())
    if data.get("native_source_hash") != native_source_hash():
        return False
    if data.get("references_hash") != references_hash():  # the FMUs ship references/ (FMI-LS-REF)
        return False
    if data.get("source_date_epoch") != source_date_epoch():  # their date: a new commit dates them anew
        return False
    twins = json.loads(python_manifest.read_text())
    if data.get("source_hash") != twins.get("source_hash") or data.get("twins_build_hash") != twins.get("build_hash"):
        return False
    win64 = shutil.which(MINGW) is not None
    fmus = data.get("fmus", {})
    return all(m.model_identifier in fmus and fmus[m.model_identifier].get("win64") == win64
               and (fmu_dir / folder / f"{m.model_identifier}.fmu").exists() for m in NATIVE_MODELS)
