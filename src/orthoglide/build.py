"""Build every FMU of the project with pythonfmu and write ``fmus/manifest.json``.

Each FMU bundles the same model packages (``orthoglide_model``, ``orthoglide_control``,
``fmu_support``) and a build-info file with their source hash, so that FMUs of different builds are
refused when mixed in one process. On Linux its binary is pythonfmu's loader compiled from
pythonfmu's sources with our fixes (:mod:`fmu_support.loader`); its ``extra/`` folder holds the
model's reference results (FMI-LS-REF, :mod:`native_fmus.ls_ref`). Each FMU is then sealed
(:func:`native_fmus.reproducible.seal_fmu`): its GUID derived from its content, its date the
build's ``SOURCE_DATE_EPOCH`` or commit time, its zip entries in a fixed order with fixed times and
modes, so that the same commit and toolchain give the same bytes. The build is staged in a temporary
folder and moved into place only when every FMU has passed ``fmpy.validation.validate_fmu``: a
failed build leaves the previous FMUs untouched.
"""

from __future__ import annotations

import hashlib
import json
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from fmpy.validation import validate_fmu
from pythonfmu import FmuBuilder

import fmu_support
from fmu_support.build_info import BUILD_INFO_FILE, BUNDLED_PACKAGES, source_hash
from fmu_support.loader import PATCH, SDIST, LoaderError, cxx_compiler, install_loader, loader_library, supported
from fmu_support.loader.shim import SOURCE as SHIM_SOURCE, c_compiler
from native_fmus.ls_ref import add_ls_ref, references_hash
from native_fmus.reproducible import seal_fmu, source_date_epoch, tool_versions, zlib_version
from .environment import installed_versions, lock_record
from .errors import BuildError

__all__ = ["FmuSource", "FMU_SOURCES", "build_fmus", "build_hash", "BuildError", "SRC_ROOT"]

SRC_ROOT = Path(fmu_support.__file__).resolve().parent.parent


@dataclass(frozen=True)
class FmuSource:
    """One FMU: its model identifier, the pythonfmu script (relative to ``src/``) and, for a
    controller, the name of its offline design (``orthoglide_control.designs``)."""

    model_identifier: str
    script: str
    controller: str | None = None
    variable_step: bool = False  # canHandleVariableCommunicationStepSize


FMU_SOURCES: tuple[FmuSource, ...] = (
    FmuSource("OrthoglidePlant", "plant_fmu/OrthoglidePlant.py", variable_step=True),
    FmuSource("TrajectoryGenerator", "trajectory_fmu/TrajectoryGenerator.py"),
    FmuSource("CtcController", "controller_fmu/CtcController.py", "ctc"),
    FmuSource("GpcController", "controller_fmu/GpcController.py", "gpc"),
    FmuSource("RgpcController", "controller_fmu/RgpcController.py", "rgpc"),
)


def build_hash(src_root: Path = SRC_ROOT) -> str:
    """SHA-256 over everything the pythonfmu build reads under ``src_root``: the bundled packages'
    source hash (which the FMUs check at run time), and the FMU scripts, the packages' other files
    (the loader's patch and C shim) and the build's own code, which that hash leaves out. The
    manifest records it, so that a change to any of them makes the built FMUs stale."""
    digest = hashlib.sha256(source_hash([src_root / name for name in BUNDLED_PACKAGES]).encode())
    for path in _build_inputs(src_root):
        digest.update(f"{path.relative_to(src_root).as_posix()}\n".encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _build_inputs(src_root: Path) -> list[Path]:
    scripts = [src_root / source.script for source in FMU_SOURCES]
    other = [path for name in BUNDLED_PACKAGES for path in (src_root / name).rglob("*")
             if path.is_file() and path.suffix not in (".py", ".pyc") and "__pycache__" not in path.parts]
    code = [src_root / "orthoglide" / "build.py", src_root / "native_fmus" / "ls_ref.py",
            src_root / "native_fmus" / "reproducible.py"]
    return sorted(set(scripts + other + code))


def write_rst_designs(controller: str, folder: Path) -> Path:
    """Write ``rst_designs/<controller>_delay<d>.json`` for every supported loop delay.

    The designs are the committed built-in ones (:mod:`orthoglide_control.builtin`): the build
    never solves a design, so the FMUs do not depend on the CPU or the solver of the build machine.
    """
    from orthoglide_control.builtin import builtin_design
    from orthoglide_control.designs import LOOP_DELAYS

    target = folder / "rst_designs"
    target.mkdir(parents=True, exist_ok=True)
    for delay in LOOP_DELAYS:
        rst = builtin_design(controller, loop_delay_steps=delay)
        (target / f"{controller}_delay{delay}.json").write_text(rst.to_json())
    return target


def _versions() -> dict[str, str]:
    return installed_versions()  # the packages that can move an FMU's numbers or bytes (RECORDED)


def _toolchain(loader: Path | None) -> dict[str, str]:
    """The compilers of the loader and its shim (when ours is built) and the zlib of the archives."""
    commands = {"loader g++": [cxx_compiler(), "--version"], "shim gcc": [c_compiler(), "--version"]} if loader else {}
    return {**tool_versions(commands), "zlib": zlib_version()}


def build_fmus(out_dir: Path | str = "fmus", only: Iterable[str] | None = None,
               progress: Callable[[str], None] = print) -> dict:
    """Build the FMUs into ``out_dir`` and return the manifest written beside them.

    Parameters
    ----------
    out_dir : path
        Destination folder (created).
    only : iterable of str, optional
        Model identifiers to build (default: all of :data:`FMU_SOURCES`).
    progress : callable
        Receives one line per built FMU.
    """
    out_dir = Path(out_dir)
    wanted = [s for s in FMU_SOURCES if only is None or s.model_identifier in set(only)]
    unknown = set(only or ()) - {s.model_identifier for s in FMU_SOURCES}
    if unknown:
        raise BuildError(f"unknown FMU(s) {sorted(unknown)}; available: "
                         f"{[s.model_identifier for s in FMU_SOURCES]}")
    packages = [SRC_ROOT / name for name in BUNDLED_PACKAGES]
    digest = source_hash(packages)
    epoch = source_date_epoch()
    manifest = {"source_hash": digest, "build_hash": build_hash(), "references_hash": references_hash(),
                "source_date_epoch": epoch, "versions": _versions(), "lock": lock_record(), "fmus": {}}
    try:  # pythonfmu's loader compiled from its sources with our fixes, and its shim (fmu_support.loader)
        loader = loader_library(progress) if supported()[0] else None
    except LoaderError as err:
        raise BuildError(str(err)) from None
    manifest["toolchain"] = _toolchain(loader)
    manifest["loader"] = (f"{SDIST} sources + {PATCH.name}, opened through {SHIM_SOURCE.name}" if loader
                          else f"stock: {supported()[1]}")
    with tempfile.TemporaryDirectory(prefix="orthoglide_build_") as tmp:
        tmp = Path(tmp)
        staging, resources = tmp / "fmus", tmp / "resources"
        staging.mkdir()
        resources.mkdir()
        info = resources / BUILD_INFO_FILE
        info.write_text(json.dumps({"source_hash": digest}, indent=2))
        for source in wanted:
            extra = []
            if source.controller:
                extra.append(write_rst_designs(source.controller, tmp / source.model_identifier))
            fmu = FmuBuilder.build_FMU(SRC_ROOT / source.script, dest=staging,
                                       project_files=[*packages, info, *extra],
                                       canHandleVariableCommunicationStepSize=source.variable_step)
            if loader is not None:
                install_loader(fmu, loader)
            add_ls_ref(fmu, source.model_identifier)  # FMI-LS-REF: references/<model>/ in extra/
            seal_fmu(fmu, epoch)  # GUID from the content, date from the commit, a normalised zip
            problems = validate_fmu(str(fmu))
            if problems:
                raise BuildError(f"{fmu.name} does not validate:\n" + "\n".join(problems))
            manifest["fmus"][source.model_identifier] = {"file": fmu.name, "script": source.script}
            progress(f"built {fmu.name}")
        out_dir.mkdir(parents=True, exist_ok=True)
        for fmu in staging.glob("*.fmu"):
            shutil.move(str(fmu), out_dir / fmu.name)
    (out_dir / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest
