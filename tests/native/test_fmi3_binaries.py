"""The binaries of the FMI 3.0 native FMUs: self-contained (C runtime only), exporting exactly the
FMI 3.0 functions (.so and DLL); the x86_64-windows DLL, stepped under wine64 by a win64 console
host (fmi3_host.c), gives the samples of the x86_64-linux binary; and an FMU rebuilt from its
sources/ alone with FMPy's build utility (CMake over sources/buildDescription.xml) runs like the
shipped one."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description, simulate_fmu

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus import NATIVE_MODELS
from native_fmus.compiler import MINGW
from native_helpers import find_wine, unzip, zip_folder
from test_fmi3_layer import HOST, compile_host
from test_win64 import pe_exports, pe_imports

MODELS = [m.model_identifier for m in NATIVE_MODELS]


def _fmi3_functions() -> set[str]:
    """Every function fmi3Functions.h declares (FMPy's copy of the standard header)."""
    import fmpy

    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h").read_text()
    return set(re.findall(r"^FMI3_Export fmi3\w+TYPE\s+(fmi3\w+);", header, flags=re.M))


def _binary(fmu: Path, member: str, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as archive:
        if member not in archive.namelist():
            assert shutil.which(MINGW) is None, f"{member} is missing although {MINGW} is installed"
            pytest.skip(f"{MINGW} missing, so the FMUs carry no Windows DLL: scripts/install-system-deps.sh installs it")
        (folder / Path(member).name).write_bytes(archive.read(member))
    return folder / Path(member).name


def test_the_header_lists_the_whole_api():
    assert len(_fmi3_functions()) == 75 and {"fmi3DoStep", "fmi3InstantiateCoSimulation"} <= _fmi3_functions()


@pytest.mark.parametrize("model", MODELS)
def test_shared_library_exports_exactly_the_fmi3_functions(native_fmi3_fmu_dir, tmp_path, model):
    so = _binary(native_fmi3_fmu_dir / f"{model}.fmu", f"binaries/x86_64-linux/{model}.so", tmp_path)
    symbols = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True,
                             check=True).stdout
    assert {line.split()[-1] for line in symbols.splitlines() if line.split()[1] in "TDB"} == _fmi3_functions()
    dynamic = subprocess.run(["readelf", "-d", str(so)], capture_output=True, text=True, check=True).stdout
    assert {line.split("[", 1)[1].rstrip("]") for line in dynamic.splitlines() if "(NEEDED)" in line} <= \
        {"libc.so.6", "libm.so.6"}


@pytest.mark.parametrize("model", MODELS)
def test_dll_exports_exactly_the_fmi3_functions(native_fmi3_fmu_dir, tmp_path, model):
    dll = _binary(native_fmi3_fmu_dir / f"{model}.fmu", f"binaries/x86_64-windows/{model}.dll", tmp_path)
    machine, names = pe_exports(dll)
    assert machine == 0x8664 and names == _fmi3_functions()
    assert {n.lower() for n in pe_imports(dll)} <= {"kernel32.dll", "msvcrt.dll"}


def test_dll_steps_under_wine64_like_the_linux_binary(native_fmi3_fmu_dir, tmp_path):
    wine = find_wine()
    if wine is None or shutil.which(MINGW) is None:
        pytest.skip("wine64 or mingw-w64 missing: scripts/install-system-deps.sh installs them "
                    "(the DLL's exports are still checked above)")
    import fmpy

    folder = unzip(native_fmi3_fmu_dir / "OrthoglidePlant.fmu", tmp_path / "fmu")
    md = read_model_description(str(folder))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    exe = tmp_path / "fmi3_host.exe"
    subprocess.run([MINGW, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror",
                    f"-I{Path(fmpy.__file__).parent / 'c-code'}", "-o", str(exe), str(HOST)],
                   check=True, capture_output=True, text=True)
    args = ["200", "2.5e-3", f"p:{vr['velocity_noise_variance']}=1e-6", f"p:{vr['platform_mass_error']}=0.2",
            f"i:{vr['force_1']}=12.0", f"i:{vr['force_2']}=90.0", f"i:{vr['force_3']}=-8.0",
            *(f"o:{vr[n]}" for n in ("q_1", "q_2", "q_3", "qd_2", "q_meas_1", "qd_meas_3", "x", "y", "z", "time"))]
    linux = subprocess.run([str(compile_host(tmp_path / "fmi3_host")), "run",
                            folder / "binaries" / "x86_64-linux" / "OrthoglidePlant.so", md.guid,
                            str(folder / "resources") + os.sep, *args], capture_output=True, text=True,
                           check=True).stdout
    dll = "Z:" + str(folder / "binaries" / "x86_64-windows" / "OrthoglidePlant.dll").replace("/", "\\")
    resources = "Z:" + str(folder / "resources").replace("/", "\\") + "\\"
    prefix = Path(tempfile.gettempdir()) / f"orthoglide-wine-{os.getuid()}"
    env = dict(os.environ, WINEPREFIX=str(prefix), WINEDEBUG="-all")
    windows = subprocess.run([wine, str(exe), "run", dll, md.guid, resources, *args], capture_output=True,
                             text=True, env=env, timeout=300)
    assert windows.returncode == 0, windows.stderr
    rows_linux = [list(map(float, line.split())) for line in linux.splitlines()]
    rows_windows = [list(map(float, line.split())) for line in windows.stdout.replace("\r", "").splitlines()]
    assert len(rows_windows) == len(rows_linux) == 201
    worst = max(abs(a - b) / max(abs(a), abs(b), 1e-300) for ra, rb in zip(rows_linux, rows_windows)
                for a, b in zip(ra, rb))
    print(f"x86_64-windows vs x86_64-linux: largest relative difference {worst:.3g}")
    assert worst <= 1e-12, worst
    assert rows_windows[-1][1] > rows_windows[0][1] + 1e-3  # the y carriage rose [m]
    assert rows_windows[-1][-1] == pytest.approx(0.5)  # time [s] after 200 steps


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
