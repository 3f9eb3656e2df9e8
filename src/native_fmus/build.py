"""Build the native (C99) twin of each pythonfmu FMU: ``fmus/native/<id>.fmu``.

For each entry of :data:`native_fmus.models.NATIVE_MODELS`:

1. read the twin's ``modelDescription.xml`` and recorded source hash (:mod:`native_fmus.interface`);
2. stage ``sources/``: the shared FMI 2 layer, the common C, the model's folder, the generated
   ``variables.h`` and ``robot_parameters.h`` (:mod:`native_fmus.robot_constants`), FMPy's FMI 2
   headers and a README with the compiler line;
3. write the modelDescription (the twin's, with its own GUID and ``<SourceFiles>``) and
   ``resources/orthoglide_build.json`` (the twin's source hash, plus the hash of the C sources);
4. add the model's reference results (FMI-LS-REF, :mod:`native_fmus.ls_ref`) in ``extra/``;
5. derive the GUID from all of that and the compilers' versions
   (:func:`native_fmus.reproducible.content_token`) and write it into ``variables.h`` and the
   modelDescription;
6. compile the binary of every target of the variant (:mod:`native_fmus.platforms`: linux64
   with zig for glibc >= 2.17 and, when mingw-w64 is installed, win64); a failed compile fails the
   build;
7. zip (:func:`native_fmus.reproducible.write_zip`: the same bytes for the same commit and
   toolchain), and require ``fmpy.validation.validate_fmu`` to report nothing.

A failed build leaves the previous native FMUs untouched (staged in a temporary folder).
"""

from __future__ import annotations

import hashlib
import json
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

from .compiler import CompileError, compiler_line
from .interface import native_model_description, read_interface, variables_header
from .ls_ref import references_hash, write_ls_ref
from .models import NATIVE_MODELS, NATIVE_ROOT, NativeModel
from .platforms import FMI2_TARGETS, Target, binaries_section, compile_target, toolchain_versions
from .reproducible import (PLACEHOLDER_TOKEN, content_token, folder_entries, generation_date_and_time,
                           source_date_epoch, write_zip)
from .robot_constants import HEADER as ROBOT_HEADER, robot_header
from .errors import NativeBuildError
from fmu_support.state_format import c_header as state_c_header

__all__ = ["NativeBuildError", "build_native_fmus", "build_native_fmu", "native_source_hash", "stage_sources",
           "BUILD_INFO_FILE", "FMI2_HEADERS", "FmiVariant", "FMI2"]

BUILD_INFO_FILE = "orthoglide_build.json"  # same name as fmu_support.build_info.BUILD_INFO_FILE
FMI2_HEADERS = ("fmi2Functions.h", "fmi2FunctionTypes.h", "fmi2TypesPlatform.h")
_SHARED_FOLDERS = ("include", "fmi2", "common")
STATE_HEADER = "state_layout.h"


def _fmi_header_dir() -> Path:
    import fmpy

    return Path(fmpy.__file__).parent / "c-code"


def _twins_build_hash(python_fmu_dir: Path) -> str | None:
    """The ``build_hash`` of the pythonfmu build the twins come from (their interface is read from
    those FMUs, so a rebuilt twin makes these stale), or None without its manifest."""
    manifest = python_fmu_dir / "manifest.json"
    return json.loads(manifest.read_text()).get("build_hash") if manifest.is_file() else None


def native_source_hash(root: Path = NATIVE_ROOT) -> str:
    """SHA-256 over the relative paths and contents of every C file under ``native/`` and of the
    builder's own Python files (a change of either makes the native FMUs stale)."""
    digest = hashlib.sha256()
    builder = Path(__file__).parent
    files = [(p, p.relative_to(root)) for p in sorted(root.rglob("*")) if p.suffix in (".c", ".h")]
    files += [(p, Path("native_fmus") / p.name) for p in sorted(builder.glob("*.py"))]
    for path, name in files:  # the relative path: a file moved to another model's folder counts
        digest.update(f"{name.as_posix()}\n".encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()


def _model_files(model: NativeModel, shared: tuple[str, ...] = _SHARED_FOLDERS) -> list[Path]:
    """The C files of ``model``: the ``shared`` folders (the FMI 2 layer's by default) and its own."""
    folders = [NATIVE_ROOT / name for name in shared] + [NATIVE_ROOT / model.folder]
    if not (NATIVE_ROOT / model.folder / "model.c").is_file():
        raise NativeBuildError(f"{model.model_identifier}: {NATIVE_ROOT / model.folder / 'model.c'} is missing")
    files = [p for folder in folders for p in sorted(folder.glob("*")) if p.suffix in (".c", ".h")]
    names = [p.name for p in files]
    clashes = sorted({n for n in names if names.count(n) > 1})
    if clashes:
        raise NativeBuildError(f"{model.model_identifier}: file names {clashes} occur in several of {folders}; "
                               "sources/ is flat, so every C file name must be unique")
    return files


def _readme(model_identifier: str, c_files: list[str]) -> str:
    return f"""C99 sources of the native FMU {model_identifier} (orthoglide-fmi).

Rebuild the linux64 binary from this folder with your own C compiler (no other file is needed;
it then needs the glibc of your machine):

    {compiler_line(model_identifier)}
    mkdir -p ../binaries/linux64 && mv {model_identifier}.so ../binaries/linux64/

{binaries_section(FMI2_TARGETS, model_identifier)}
FMI 2.0 names no folder for aarch64: on such a machine take the FMI 3.0 build of this FMU
(binaries/aarch64-linux), or rebuild linux64 from this folder with the line above.

Or with FMPy from the unzipped FMU: fmpy.build.build_platform_binary(<unzipped folder>)
(CMake; it compiles the <SourceFiles> of modelDescription.xml).

Files: variables.h is generated from the pythonfmu twin's modelDescription.xml, robot_parameters.h
from the robot's parameter declaration (orthoglide_model.parameters); model.h is the
contract between the model (model.c, model_state.h) and the FMI 2 layer (fmi2_layer.c, over
the version-independent instance of fmi_instance.c); the
fmi2*.h headers are the FMI 2.0 standard headers (Modelica Association, 2-clause BSD) as shipped
with FMPy. C files: {', '.join(c_files)}.
"""


@dataclass(frozen=True)
class FmiVariant:
    """What differs between the FMI 2.0 and the FMI 3.0 build of a native FMU: the layer's C
    folder and headers, the binary folders, what else ``sources/`` holds, the modelDescription,
    and the names in messages, manifest and output folder."""

    name: str  # in messages and temporary folders: "FMI 2", "FMI 3"
    folder: str  # default output folder in the pythonfmu FMU folder
    shared_folders: tuple[str, ...]  # C folders of native/ besides the model's own
    headers: tuple[str, ...]  # FMPy's standard headers copied into sources/
    targets: tuple[Target, ...]  # binary folders and their compilers (native_fmus.platforms)
    readme: Callable[[str, list[str]], str]  # README.txt of sources/ (model identifier, C files)
    model_description: Callable[..., bytes]  # (interface, token, C files, date) -> modelDescription.xml
    extra_sources: Callable[[str, list[str], Path], None] | None = None  # more files in sources/
    build_info: tuple[tuple[str, str], ...] = ()  # more keys of resources/orthoglide_build.json and the manifest


def _fmi2_description(interface, token: str, c_files: list[str], date: str) -> bytes:
    return native_model_description(interface, token, c_files, "orthoglide-fmi native_fmus (C99)", date)


FMI2 = FmiVariant("FMI 2", "native", _SHARED_FOLDERS, FMI2_HEADERS, FMI2_TARGETS, _readme, _fmi2_description)


def stage_sources(model: NativeModel, interface, token: str, sources: Path, python_fmu: Path,
                  variant: FmiVariant = FMI2) -> list[str]:
    """Fill ``sources`` with everything needed to compile the model; the C file names."""
    sources.mkdir(parents=True, exist_ok=True)
    for path in _model_files(model, variant.shared_folders):
        shutil.copy2(path, sources / path.name)
    for name in variant.headers:
        shutil.copy2(_fmi_header_dir() / name, sources / name)
    (sources / "variables.h").write_text(variables_header(interface, token))
    (sources / ROBOT_HEADER).write_text(robot_header())  # the robot's constants (native/common/robot.h)
    (sources / STATE_HEADER).write_text(state_c_header(model.folder))  # its FMU state's fields (docs/fmu-state.md)
    if model.sources is not None:  # generated headers (a controller's designs.h)
        model.sources(python_fmu, sources)
    c_files = sorted(p.name for p in sources.glob("*.c"))
    (sources / "README.txt").write_text(variant.readme(model.model_identifier, c_files))
    if variant.extra_sources is not None:
        variant.extra_sources(model.model_identifier, c_files, sources)
    return c_files


def build_native_fmu(model: NativeModel, python_fmu: Path, dest: Path, native_hash: str,
                     win64: bool = True, variant: FmiVariant = FMI2, epoch: int | None = None,
                     toolchain: dict[str, str] | None = None) -> Path:
    """Build ``dest/<id>.fmu`` (FMI 2.0, or ``variant``) from the twin ``python_fmu``, dated ``epoch``
    [s] (default :func:`native_fmus.reproducible.source_date_epoch`), its GUID derived from its
    content and ``toolchain`` (default :func:`native_fmus.platforms.toolchain_versions`); returns its path."""
    interface = read_interface(python_fmu)
    if interface.model_identifier != model.model_identifier:
        raise NativeBuildError(f"{python_fmu} is {interface.model_identifier}, expected {model.model_identifier}")
    identifier = model.model_identifier
    epoch = source_date_epoch() if epoch is None else epoch
    toolchain = toolchain_versions(win64) if toolchain is None else toolchain
    date = generation_date_and_time(epoch)
    with tempfile.TemporaryDirectory(prefix=f"native_{identifier}_") as tmp:
        root = Path(tmp) / identifier
        c_files = stage_sources(model, interface, PLACEHOLDER_TOKEN, root / "sources", Path(python_fmu), variant)
        resources = root / "resources"
        resources.mkdir()
        (resources / BUILD_INFO_FILE).write_text(json.dumps(
            {"source_hash": interface.source_hash, "flavour": "native", **dict(variant.build_info),
             "native_source_hash": native_hash}, indent=2) + "\n")
        if model.resources is not None:
            model.resources(resources)
        description = root / "modelDescription.xml"
        description.write_bytes(variant.model_description(interface, PLACEHOLDER_TOKEN, c_files, date))
        write_ls_ref(root, identifier)  # FMI-LS-REF: references/<model>/ in extra/
        # the GUID from everything the FMU holds but its binaries, and what makes those: the compilers
        token = content_token(folder_entries(root), [f"{name}: {version}" for name, version in sorted(toolchain.items())])
        (root / "sources" / "variables.h").write_text(variables_header(interface, token))
        description.write_bytes(variant.model_description(interface, token, c_files, date))
        compile_binaries(variant.targets, root, identifier, win64)
        dest.mkdir(parents=True, exist_ok=True)
        fmu = dest / f"{identifier}.fmu"
        pack_validated(root, fmu, "" if variant is FMI2 else f" ({variant.name})", epoch)
    return fmu


def compile_binaries(targets: tuple[Target, ...], root: Path, identifier: str, win64: bool) -> None:
    """``root/binaries/<folder>/<identifier><suffix>`` for every target (Windows ones only when
    ``win64``) from ``root/sources``, two compilers at a time (each is one process over all the C
    files); NativeBuildError naming the target and the fix when any fails."""
    from concurrent.futures import ThreadPoolExecutor

    def build(target: Target) -> str | None:
        try:
            compile_target(target, root / "sources", root / "binaries" / target.folder / f"{identifier}{target.suffix}")
        except CompileError as err:
            hint = " or build with win64=False" if target.windows else ""
            return f"{identifier} ({target.folder}): {err}{hint}"
        return None

    wanted = [t for t in targets if win64 or not t.windows]
    with ThreadPoolExecutor(max_workers=2) as pool:
        failures = [f for f in pool.map(build, wanted) if f is not None]
    if failures:
        raise NativeBuildError("\n".join(failures))


def pack_validated(root: Path, fmu: Path, what: str = "", epoch: int | None = None) -> None:
    """Zip the staged FMU folder ``root`` into ``fmu`` (:func:`native_fmus.reproducible.write_zip`,
    dated ``epoch`` [s], default :func:`native_fmus.reproducible.source_date_epoch`), which is
    replaced only once fmpy's validation reports nothing (a failed build leaves the previous FMU in
    place); ``what`` names the variant in the error (e.g. " (FMI 3)")."""
    from fmpy.validation import validate_fmu

    partial = fmu.with_name(f".{fmu.name}.partial")
    write_zip(partial, folder_entries(root), source_date_epoch() if epoch is None else epoch)
    problems = validate_fmu(str(partial))
    if problems:
        partial.unlink()
        raise NativeBuildError(f"{fmu.name}{what} does not validate:\n" + "\n".join(problems))
    partial.replace(fmu)


def build_native_fmus(python_fmu_dir: Path | str = "fmus", out_dir: Path | str | None = None,
                      only: Iterable[str] | None = None, win64: bool = True,
                      progress: Callable[[str], None] = print, variant: FmiVariant = FMI2) -> dict:
    """Build the native twins of the pythonfmu FMUs in ``python_fmu_dir`` into ``out_dir``
    (default ``<python_fmu_dir>/native``, or ``variant``'s folder) and write ``manifest.json`` there.

    A model whose twin is missing is an error; ``only`` restricts the build to some identifiers.
    """
    python_fmu_dir = Path(python_fmu_dir)
    out_dir = Path(out_dir) if out_dir is not None else python_fmu_dir / variant.folder
    unknown = set(only or ()) - {m.model_identifier for m in NATIVE_MODELS}
    if unknown:
        raise NativeBuildError(f"unknown native FMU(s) {sorted(unknown)}; available: "
                               f"{[m.model_identifier for m in NATIVE_MODELS]}")
    wanted = [m for m in NATIVE_MODELS if only is None or m.model_identifier in set(only)]
    native_hash = native_source_hash()
    epoch, toolchain = source_date_epoch(), toolchain_versions(win64)
    manifest = {**dict(variant.build_info), "native_source_hash": native_hash,
                "twins_build_hash": _twins_build_hash(python_fmu_dir), "references_hash": references_hash(),
                "source_date_epoch": epoch, "toolchain": toolchain, "fmus": {}}
    with tempfile.TemporaryDirectory(prefix="native_build_") as tmp:
        staging = Path(tmp)
        for model in wanted:
            twin = python_fmu_dir / f"{model.model_identifier}.fmu"
            if not twin.is_file():
                raise NativeBuildError(f"{twin} is missing: build the pythonfmu FMUs first (orthoglide build)")
            fmu = build_native_fmu(model, twin, staging, native_hash, win64=win64, variant=variant, epoch=epoch,
                                   toolchain=toolchain)
            manifest["source_hash"] = read_interface(twin).source_hash
            manifest["fmus"][model.model_identifier] = {"file": fmu.name, "folder": model.folder, "win64": win64}
            progress(f"built {variant.folder}/{fmu.name}")
        out_dir.mkdir(parents=True, exist_ok=True)
        for fmu in staging.glob("*.fmu"):
            shutil.move(str(fmu), out_dir / fmu.name)
    (out_dir / "manifest.json").write_text(json.dumps(manifest, indent=2) + "\n")
    return manifest
