"""Every binary of every built native FMU (FMI 2.0 and 3.0, and the inner FMUs of an
``orthoglide export-fmu`` closed loop) loads wherever FMI runs, read from the files themselves
(pyelftools, macholib, the PE reader of native_helpers):

- linux (.so): the architecture of its folder, no symbol version above GLIBC_2.17, no library
  beyond the C runtime (libc, libm, libdl, libpthread, librt);
- Windows (.dll): x86-64, importing KERNEL32.dll and msvcrt.dll only;
- darwin (.dylib, built, never run): the Mach-O architecture of its folder, a dylib needing
  libSystem only, for macOS >= 11.0, exporting exactly the fmi3* functions;
- every FMU has exactly the platform folders of its FMI version (none missing, none extra).

Also: the sources compile clean with gcc under the project's warning flags (zig and mingw-w64
compile them with the same flags in every build, where a warning fails it)."""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus import NATIVE_MODELS
from native_fmus.compiler import COMMON_FLAGS, MINGW, WARNINGS
from native_fmus.platforms import C_RUNTIME, FMI2_TARGETS, FMI3_TARGETS, GLIBC_FLOOR, MACOS_FLOOR, Target
from native_helpers import fmi3_functions, pe_exports, pe_imports

MODELS = [m.model_identifier for m in NATIVE_MODELS]
ELF_MACHINE = {"linux64": "EM_X86_64", "x86_64-linux": "EM_X86_64", "aarch64-linux": "EM_AARCH64"}
MACHO_CPU = {"x86_64-darwin": 0x01000007, "aarch64-darwin": 0x0100000C}  # CPU_TYPE_X86_64, CPU_TYPE_ARM64
# symbols zig's Mach-O linker adds to every dylib it links (Apple's ld keeps them private)
LINKER_SYMBOLS = {"__mh_dylib_header", "___dso_handle"}


def _version(text: str) -> tuple[int, ...]:
    return tuple(int(part) for part in text.split("."))


def elf_problems(path: Path, folder: str) -> list[str]:
    """What keeps the ELF library ``path`` from loading on any glibc >= 2.17 machine of ``folder``."""
    from elftools.elf.elffile import ELFFile

    problems = []
    with path.open("rb") as stream:
        elf = ELFFile(stream)
        if elf["e_machine"] != ELF_MACHINE[folder]:
            problems.append(f"machine {elf['e_machine']}, expected {ELF_MACHINE[folder]}")
        needed = {tag.needed for tag in elf.get_section_by_name(".dynamic").iter_tags("DT_NEEDED")}
        if needed - C_RUNTIME:
            problems.append(f"needs {sorted(needed - C_RUNTIME)} beyond the C runtime")
        for version in glibc_versions(elf):
            if _version(version) > _version(GLIBC_FLOOR):
                problems.append(f"needs GLIBC_{version} > GLIBC_{GLIBC_FLOOR}")
    return problems


def glibc_versions(elf) -> set[str]:
    """The GLIBC_x.y symbol versions an ELF file needs (its .gnu.version_r section)."""
    section = elf.get_section_by_name(".gnu.version_r")
    if section is None:
        return set()
    return {aux.name.removeprefix("GLIBC_") for _, auxiliaries in section.iter_versions()
            for aux in auxiliaries if aux.name.startswith("GLIBC_")}


def pe_problems(path: Path) -> list[str]:
    machine, _ = pe_exports(path)
    imports = {name.lower() for name in pe_imports(path)}
    problems = [] if machine == 0x8664 else [f"PE machine {machine:#x}, expected x86-64"]
    if imports - {"kernel32.dll", "msvcrt.dll"}:
        problems.append(f"imports {sorted(imports)}, beyond KERNEL32.dll and msvcrt.dll")
    return problems


def macho_facts(path: Path) -> dict:
    """cputype, filetype, the dylibs it loads, minimum macOS and exported names of a Mach-O file."""
    from macholib import mach_o
    from macholib.MachO import MachO
    from macholib.SymbolTable import SymbolTable

    binary = MachO(str(path))
    header = binary.headers[0]
    loads = [data.rstrip(b"\0").decode() for command, _, data in header.commands
             if command.cmd in (mach_o.LC_LOAD_DYLIB, mach_o.LC_LOAD_WEAK_DYLIB)]
    minos = [cmd.minos for command, cmd, _ in header.commands if command.cmd == mach_o.LC_BUILD_VERSION]
    return {"cputype": header.header.cputype, "filetype": header.header.filetype, "loads": loads,
            "minos": f"{minos[0] >> 16}.{(minos[0] >> 8) & 0xFF}" if minos else None,
            "exports": {name.decode() for _, name in SymbolTable(binary).extdefsyms}}


def macho_problems(path: Path, folder: str) -> list[str]:
    facts = macho_facts(path)
    problems = []
    if facts["cputype"] != MACHO_CPU[folder] or facts["filetype"] != 6:  # MH_DYLIB
        problems.append(f"cputype {facts['cputype']:#x} filetype {facts['filetype']}, expected a {folder} dylib")
    if facts["loads"] != ["/usr/lib/libSystem.B.dylib"]:
        problems.append(f"loads {facts['loads']}, expected libSystem only")
    if facts["minos"] != MACOS_FLOOR:
        problems.append(f"minimum macOS {facts['minos']}, expected {MACOS_FLOOR}")
    expected = {f"_{name}" for name in fmi3_functions()}
    if facts["exports"] - LINKER_SYMBOLS != expected:
        problems.append(f"exports {sorted(facts['exports'] ^ expected)[:6]}... differ from the fmi3 functions")
    return problems


def binary_problems(folder: Path, identifier: str, targets: tuple[Target, ...]) -> list[str]:
    """Every problem of the unzipped FMU ``folder``'s binaries: a missing or extra platform folder
    (the Windows ones only when mingw-w64 is installed), a binary that needs too much."""
    win64 = shutil.which(MINGW) is not None
    expected = {t.folder for t in targets if win64 or not t.windows}
    present = {p.name for p in (folder / "binaries").iterdir()}
    problems = [f"platform folders {sorted(present)}, expected {sorted(expected)}"] if present != expected else []
    for target in (t for t in targets if t.folder in present):
        files = sorted(p.name for p in (folder / "binaries" / target.folder).iterdir())
        if files != [f"{identifier}{target.suffix}"]:
            problems.append(f"{target.folder} holds {files}")
            continue
        binary = folder / "binaries" / target.folder / files[0]
        found = (pe_problems(binary) if target.windows else
                 macho_problems(binary, target.folder) if target.suffix == ".dylib" else
                 elf_problems(binary, target.folder))
        problems += [f"{target.folder}: {problem}" for problem in found]
    return problems


def _unzipped(fmu: Path, tmp_path: Path) -> Path:
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(tmp_path / fmu.stem)
    return tmp_path / fmu.stem


@pytest.mark.parametrize("model", MODELS)
def test_fmi2_binaries_load_everywhere(native_fmu_dir, tmp_path, model):
    assert binary_problems(_unzipped(native_fmu_dir / f"{model}.fmu", tmp_path), model, FMI2_TARGETS) == []


@pytest.mark.parametrize("model", MODELS)
def test_fmi3_binaries_load_everywhere(native_fmi3_fmu_dir, tmp_path, model):
    assert binary_problems(_unzipped(native_fmi3_fmu_dir / f"{model}.fmu", tmp_path), model, FMI3_TARGETS) == []


def test_inner_fmus_of_the_closed_loop_fmu_load_everywhere(native_fmi3_fmu_dir, tmp_path):
    from orthoglide.interop.container import export_fmu
    from orthoglide.simulation.scenarios import Scenario

    fmu = export_fmu(Scenario(controller="rgpc", fmu_dir=str(native_fmi3_fmu_dir)), tmp_path / "loop.fmu")
    resources = _unzipped(fmu, tmp_path) / "resources"
    inner = sorted(p.name for p in resources.iterdir() if (p / "binaries").is_dir())
    assert inner == ["OrthoglidePlant", "RgpcController", "TrajectoryGenerator"]
    assert {name: binary_problems(resources / name, name, FMI3_TARGETS) for name in inner} == \
        {name: [] for name in inner}


def test_the_checks_see_a_too_new_glibc_and_a_foreign_library(tmp_path):
    """The checker itself: a library built by the system gcc against this machine's glibc, calling
    a function whose symbol version is newer than 2.17 and linking libgcc_s, is refused."""
    source = tmp_path / "new.c"
    source.write_text("#include <math.h>\ndouble f(double x) { return log(x) + exp(x); }\n")
    library = tmp_path / "new.so"
    subprocess.run(["gcc", "-O2", "-fPIC", "-shared", "-o", str(library), str(source), "-lm", "-Wl,--no-as-needed", "-lgcc_s"],
                   check=True)
    problems = elf_problems(library, "linux64")
    assert any("needs GLIBC_2.29 > GLIBC_2.17" in p for p in problems), problems  # log, exp of glibc 2.29
    assert any("libgcc_s.so.1" in p for p in problems), problems


def _gcc_warnings(sources: Path, c_files: list[str]) -> str:
    """gcc's complaints (exit code and output) over ``c_files`` of ``sources``, compiled to objects."""
    done = subprocess.run(["gcc", *COMMON_FLAGS, *WARNINGS, "-fPIC", "-c", "-I.", *c_files], cwd=sources,
                          capture_output=True, text=True)
    for obj in sources.glob("*.o"):
        obj.unlink()
    return "" if done.returncode == 0 and "warning:" not in done.stderr else f"{sources}: {done.stderr}"


def test_sources_compile_clean_with_gcc_under_the_project_warnings(native_fmu_dir, native_fmi3_fmu_dir, tmp_path):
    """gcc -Wall -Wextra -Wpedantic -Werror over each FMU's own sources/: every file of the FMI 2.0
    builds, and the FMI 3.0 layer of each FMI 3.0 build (its other files are the same)."""
    from concurrent.futures import ThreadPoolExecutor

    assert shutil.which("gcc"), "gcc is missing: apt-get install gcc (scripts/install-system-deps.sh)"
    assert "-Wpedantic" in WARNINGS and "-Werror" in WARNINGS
    jobs = []
    for folder, only in ((native_fmu_dir, None), (native_fmi3_fmu_dir, "fmi3_layer.c")):
        for model in MODELS:
            sources = _unzipped(folder / f"{model}.fmu", tmp_path / folder.name) / "sources"
            jobs.append((sources, [only] if only else sorted(p.name for p in sources.glob("*.c"))))
    with ThreadPoolExecutor(max_workers=2) as pool:
        complaints = list(pool.map(lambda job: _gcc_warnings(*job), jobs))
    assert [c for c in complaints if c] == []
