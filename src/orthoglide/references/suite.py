"""All the references at once: regenerate them (``orthoglide references --update``) or check a build
against them (``orthoglide references``).

The references are made with the pythonfmu FMUs (the readable flavour) and checked with every
flavour that is built: ``<fmus>/`` (pythonfmu, FMI 2.0), ``<fmus>/native`` (FMI 2.0) and
``<fmus>/native-fmi3`` (FMI 3.0), plus the ``export-fmu`` closed-loop FMU made from the FMI 3.0 ones.
An update writes the new files only once all of them were made (a failed run leaves references/ as
it was) and reports, file by file, how much each moved: that difference is what a reviewer reads.
It also writes ``environment.json``: the environment the update ran in (the lock's SHA-256, the
versions of :data:`orthoglide.environment.RECORDED`, numpy's SIMD dispatch, the machine) and the
references it remade.
"""

from __future__ import annotations

import json
import platform
import shutil
import tempfile
from pathlib import Path
from typing import Callable, Iterable

from ..environment import installed_versions, lock_record, numpy_simd
from .alone import Difference, check_model, compare_csv, write_model_references
from .closed_loop import CLOSED_LOOP_FOLDER, check_closed_loop, check_container, write_closed_loop_reference
from .experiments import CLOSED_LOOP, MODEL_REFERENCES

__all__ = ["FLAVOURS", "ENVIRONMENT_FILE", "reference_names", "environment_sidecar", "update_references",
           "check_references"]

FLAVOURS = {"python": ".", "native": "native", "native-fmi3": "native-fmi3"}  # flavour -> folder under <fmus>
ENVIRONMENT_FILE = "environment.json"  # under references/: what the last update ran in


def reference_names() -> list[str]:
    """Every name ``--only`` accepts: the model identifiers and the closed-loop references."""
    return [m.model_identifier for m in MODEL_REFERENCES] + [c.name for c in CLOSED_LOOP]


def _selected(only: Iterable[str] | None):
    wanted = set(only) if only else None
    unknown = sorted((wanted or set()) - set(reference_names()))
    if unknown:
        raise ValueError(f"--only: unknown reference(s) {unknown}; known: {', '.join(reference_names())}")
    models = [m for m in MODEL_REFERENCES if wanted is None or m.model_identifier in wanted]
    loops = [c for c in CLOSED_LOOP if wanted is None or c.name in wanted]
    return models, loops


def environment_sidecar(names: list[str]) -> dict:
    """What an update of the references ``names`` ran in: the lock, the recorded package versions,
    numpy's SIMD dispatch and the machine."""
    return {"made_with": "orthoglide references --update (the pythonfmu FMUs)", "references": names,
            "lock": lock_record(), "versions": installed_versions(), "numpy_simd": numpy_simd(),
            "machine": f"{platform.machine()} {platform.system()}"}


def _require(path: Path) -> Path:
    if not path.is_file():
        raise FileNotFoundError(f"{path} not found: build the FMUs first (orthoglide build, or make fmus)")
    return path


def _review(new: Path, old: Path) -> str:
    """One line saying how ``new`` differs from the ``old`` file it replaces."""
    if not old.exists():
        return f"new        {old}"
    if new.read_bytes() == old.read_bytes():
        return f"unchanged  {old}"
    if new.suffix != ".csv":
        return f"changed    {old}"
    moved = compare_csv(old.name, new, old)
    return f"changed    {old}" + "".join(f"\n    {d}" for d in moved)


def update_references(fmu_dir: Path, root: Path, only: Iterable[str] | None = None,
                      progress: Callable[[str], None] = print) -> list[Path]:
    """Remake the references of ``only`` (default all) with the pythonfmu FMUs of ``fmu_dir`` into
    ``root``; print one review line per file; the files written."""
    models, loops = _selected(only)
    fmu_dir, root = Path(fmu_dir), Path(root)
    with tempfile.TemporaryDirectory(prefix="orthoglide_references_") as tmp:
        staged = []
        for entry in models:
            fmu = _require(fmu_dir / f"{entry.model_identifier}.fmu")
            staged += [(p, root / entry.model_identifier / p.name)
                       for p in write_model_references(fmu, entry, Path(tmp) / entry.model_identifier)]
        for entry in loops:
            staged += [(p, root / CLOSED_LOOP_FOLDER / p.name)
                       for p in write_closed_loop_reference(entry, fmu_dir, Path(tmp) / CLOSED_LOOP_FOLDER)]
        names = [m.model_identifier for m in models] + [c.name for c in loops]
        meta = Path(tmp) / ENVIRONMENT_FILE
        meta.write_text(json.dumps(environment_sidecar(names), indent=2, sort_keys=True) + "\n")
        staged.append((meta, root / ENVIRONMENT_FILE))
        for new, old in staged:
            progress(_review(new, old))
        for new, old in staged:
            old.parent.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(new, old)
    return [old for _, old in staged]


def check_references(fmu_dir: Path, root: Path, only: Iterable[str] | None = None,
                     progress: Callable[[str], None] = print) -> list[Difference]:
    """Check every built flavour in ``fmu_dir`` against the references in ``root``; the differences
    (one line per check printed: ``ok`` or the differences)."""
    models, loops = _selected(only)
    fmu_dir, root = Path(fmu_dir), Path(root)
    folders = {f: (fmu_dir / sub).resolve() for f, sub in FLAVOURS.items() if (fmu_dir / sub / "manifest.json").exists()}
    if not folders:
        raise FileNotFoundError(f"{fmu_dir} holds no build: build the FMUs first (orthoglide build, or make fmus)")
    found = []

    def report(label: str, differences: list[Difference]) -> None:
        progress(f"{'ok' if not differences else 'DIFFERS'}  {label}")
        for d in differences:
            progress(f"    {d}")
        found.extend(differences)

    for flavour, folder in folders.items():
        for entry in models:
            fmu = _require(folder / f"{entry.model_identifier}.fmu")
            report(f"{entry.model_identifier} ({flavour})", check_model(fmu, entry, root / entry.model_identifier))
        for entry in loops:
            report(f"closed loop {entry.name} ({flavour})", check_closed_loop(entry, folder, root))
    if "native-fmi3" in folders:
        for entry in (e for e in loops if e.scenario.exchange == "ordered"):
            report(f"closed loop {entry.name} (export-fmu container)",
                   check_container(entry, folders["native-fmi3"], root))
    return found
