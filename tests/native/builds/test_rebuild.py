"""A native FMU rebuilt from its sources/ alone (binaries removed) gives the same results: once with
the user's cc line documented in sources/README.txt (this machine's gcc against the zig-built
shipped binary: the same samples), once with FMPy's own build utility (CMake over the FMI 2.0
modelDescription's <SourceFiles>, and over the FMI 3.0 sources/buildDescription.xml); and the zig
and mingw-w64 lines documented there rebuild the shipped linux, darwin and win64 binaries byte for
byte."""

from __future__ import annotations

import math
import shutil
import subprocess
from pathlib import Path

import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_loop import run_plant
from native_helpers import row_difference, unzip, zip_folder

HOLD_Y = 72.594  # [N]


def _forces(k: int):
    return (25.0 * math.sin(0.04 * k), HOLD_Y + 30.0 * math.cos(0.05 * k), 15.0 * math.sin(0.06 * k))


PARAMETERS = dict(seed=9, velocity_noise_variance=1e-6, leg_mass_error=0.2, load_mass=1.0, load_time=0.1)


@pytest.fixture
def stripped(native_fmu_dir, tmp_path) -> Path:
    """The unzipped plant FMU without its binaries/."""
    folder = unzip(native_fmu_dir / "OrthoglidePlant.fmu", tmp_path / "OrthoglidePlant")
    shutil.rmtree(folder / "binaries")
    return folder


def _documented_line(sources: Path) -> str:
    lines = [line.strip() for line in (sources / "README.txt").read_text().splitlines()]
    return next(line for line in lines if line.startswith("cc "))


def test_rebuilt_with_the_documented_compiler_line(native_fmu_dir, stripped, tmp_path):
    sources = stripped / "sources"
    subprocess.run(_documented_line(sources), shell=True, cwd=sources, check=True, capture_output=True)
    (stripped / "binaries" / "linux64").mkdir(parents=True)
    shutil.move(sources / "OrthoglidePlant.so", stripped / "binaries" / "linux64" / "OrthoglidePlant.so")
    rebuilt = zip_folder(stripped, tmp_path / "OrthoglidePlant.fmu")
    assert validate_fmu(str(rebuilt)) == []
    original = run_plant(native_fmu_dir / "OrthoglidePlant.fmu", PARAMETERS, _forces, 120)
    assert run_plant(rebuilt, PARAMETERS, _forces, 120) == original


def test_rebuilt_with_fmpy_build_platform_binary(native_fmu_dir, stripped, tmp_path):
    from fmpy.build import build_platform_binary

    assert shutil.which("cmake"), "cmake is needed by fmpy.build (scripts/install-system-deps.sh installs it)"
    (tmp_path / "cmake-build").mkdir()
    build_platform_binary(stripped, build_dir=tmp_path / "cmake-build")
    assert (stripped / "binaries" / "linux64" / "OrthoglidePlant.so").is_file()
    rebuilt = zip_folder(stripped, tmp_path / "OrthoglidePlant.fmu")
    original = run_plant(native_fmu_dir / "OrthoglidePlant.fmu", PARAMETERS, _forces, 120)
    again = run_plant(rebuilt, PARAMETERS, _forces, 120)
    # CMake compiles without -ffp-contract=off; on x86-64 without FMA the doubles are the same
    worst = row_difference(original, again)
    assert worst <= 1e-12


def test_every_documented_zig_line_rebuilds_the_shipped_binary_byte_for_byte(native_fmi3_fmu_dir, tmp_path):
    """sources/README.txt gives the zig line of each shipped linux and darwin binary: run from
    sources/ (``python3`` being this interpreter, which has the pinned ziglang), it writes the very
    file the FMU ships."""
    import sys

    folder = unzip(native_fmi3_fmu_dir / "GpcController.fmu", tmp_path / "GpcController")
    lines = (folder / "sources" / "README.txt").read_text().splitlines()
    rebuilt = []
    for place, line in zip(lines, lines[1:]):
        if not line.strip().startswith("python3 -m ziglang cc "):
            continue
        shipped = folder / place.split()[0]
        subprocess.run(line.strip().replace("python3", sys.executable, 1), shell=True, cwd=folder / "sources",
                       check=True, capture_output=True)
        assert (folder / "sources" / shipped.name).read_bytes() == shipped.read_bytes(), place
        rebuilt.append(shipped.parent.name)
    assert rebuilt == ["x86_64-linux", "aarch64-linux", "x86_64-darwin", "aarch64-darwin"]


def test_rebuilt_from_the_build_description_with_fmpy(native_fmi3_fmu_dir, tmp_path):
    from fmpy.build import build_platform_binary

    assert shutil.which("cmake"), "cmake is needed by fmpy.build (scripts/install-system-deps.sh installs it)"
    shipped = native_fmi3_fmu_dir / "TrajectoryGenerator.fmu"
    folder = unzip(shipped, tmp_path / "TrajectoryGenerator")
    shutil.rmtree(folder / "binaries")
    (tmp_path / "cmake-build").mkdir()
    build_platform_binary(folder, build_dir=tmp_path / "cmake-build")
    assert (folder / "binaries" / "x86_64-linux" / "TrajectoryGenerator.so").is_file()
    rebuilt = simulate_fmu(str(zip_folder(folder, tmp_path / "TrajectoryGenerator.fmu")))
    original = simulate_fmu(str(shipped))
    # CMake compiles without -ffp-contract=off; on x86-64 without FMA the doubles are the same
    for name in original.dtype.names:
        assert max(abs(a - b) for a, b in zip(original[name], rebuilt[name])) <= 1e-12 * max(1.0, abs(original[name]).max())


def test_the_documented_mingw_line_rebuilds_the_shipped_dll_byte_for_byte(native_fmu_dir, tmp_path):
    """No time stamp and no build folder in the DLL (native_fmus.platforms): the mingw-w64 line of
    sources/README.txt, run from sources/, writes the very DLL the FMU ships."""
    from native_fmus.compiler import MINGW

    if shutil.which(MINGW) is None:
        pytest.skip(f"{MINGW} missing, so the FMUs carry no win64 DLL: scripts/install-system-deps.sh installs it")
    folder = unzip(native_fmu_dir / "CtcController.fmu", tmp_path / "CtcController")
    line = next(line.strip() for line in (folder / "sources" / "README.txt").read_text().splitlines()
                if line.strip().startswith(f"{MINGW} "))
    subprocess.run(line, shell=True, cwd=folder / "sources", check=True, capture_output=True)
    shipped = folder / "binaries" / "win64" / "CtcController.dll"
    assert (folder / "sources" / "CtcController.dll").read_bytes() == shipped.read_bytes()
