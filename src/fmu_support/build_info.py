"""Build identity of the FMUs: one source hash over the packages every FMU bundles.

All Python FMUs in a process share one interpreter and ``sys.modules``; the first FMU that imports
``orthoglide_model`` decides which copy every other FMU runs. Each FMU therefore records the hash
of the sources it was built from and refuses to run on a loaded copy with another hash.
"""

from __future__ import annotations

import hashlib
import importlib
import json
from pathlib import Path
from typing import Iterable

__all__ = ["BUILD_INFO_FILE", "BUNDLED_PACKAGES", "source_hash", "loaded_source_hash", "check_same_build"]

BUILD_INFO_FILE = "orthoglide_build.json"
BUNDLED_PACKAGES = ("orthoglide_errors", "orthoglide_model", "orthoglide_control", "fmu_support")

_cache: dict[str, str] = {}


def source_hash(package_dirs: Iterable[Path]) -> str:
    """SHA-256 over the relative paths and contents of every ``*.py`` file of the packages."""
    digest = hashlib.sha256()
    for root in sorted((Path(d) for d in package_dirs), key=lambda d: d.name):
        for path in sorted(root.rglob("*.py")):
            if "__pycache__" in path.parts:
                continue
            digest.update(f"{root.name}/{path.relative_to(root).as_posix()}\n".encode())
            digest.update(path.read_bytes())
    return digest.hexdigest()


def loaded_source_hash() -> str:
    """Source hash of the bundled packages as loaded in this interpreter (cached)."""
    dirs = [Path(importlib.import_module(name).__file__).parent for name in BUNDLED_PACKAGES]
    key = "|".join(str(d) for d in dirs)
    if key not in _cache:
        _cache[key] = source_hash(dirs)
    return _cache[key]


def check_same_build(resources: str | None) -> str | None:
    """Return an error message if this FMU's build differs from the packages loaded in-process."""
    if resources is None:
        return None
    info_path = Path(resources) / BUILD_INFO_FILE
    if not info_path.exists():
        return f"{info_path} is missing: this FMU was not built by `orthoglide build`"
    expected = json.loads(info_path.read_text())["source_hash"]
    actual = loaded_source_hash()
    if actual != expected:
        return (
            f"mixed builds: this FMU was built from sources {expected[:12]}, but the process already "
            f"runs orthoglide packages {actual[:12]} (another FMU build or a source tree); load FMUs of "
            "one build only (`orthoglide build` rebuilds them all)"
        )
    return None
