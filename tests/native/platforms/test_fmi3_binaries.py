"""The binaries of the FMI 3.0 native FMUs: self-contained (C runtime only), exporting exactly the
FMI 3.0 functions (.so and DLL); the x86_64-windows DLL, stepped under wine64 by a win64 console
host (hosts/fmi3_host.c), gives the samples of the x86_64-linux binary."""

from __future__ import annotations

import os
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus import NATIVE_MODELS
from native_fmus.compiler import MINGW
from native_helpers import (HOSTS, compile_host, compile_win64_host, find_wine, fmi3_functions, host_rows, pe_exports,
                            pe_imports, row_difference, run_under_wine, unzip, windows_path)

HOST = HOSTS / "fmi3_host.c"

MODELS = [m.model_identifier for m in NATIVE_MODELS]


def _binary(fmu: Path, member: str, folder: Path) -> Path:
    with zipfile.ZipFile(fmu) as archive:
        if member not in archive.namelist():
            assert shutil.which(MINGW) is None, f"{member} is missing although {MINGW} is installed"
            pytest.skip(f"{MINGW} missing, so the FMUs carry no Windows DLL: scripts/install-system-deps.sh installs it")
        (folder / Path(member).name).write_bytes(archive.read(member))
    return folder / Path(member).name


def test_the_header_lists_the_whole_api():
    assert len(fmi3_functions()) == 75 and {"fmi3DoStep", "fmi3InstantiateCoSimulation"} <= fmi3_functions()


@pytest.mark.parametrize("model", MODELS)
def test_shared_library_exports_exactly_the_fmi3_functions(native_fmi3_fmu_dir, tmp_path, model):
    so = _binary(native_fmi3_fmu_dir / f"{model}.fmu", f"binaries/x86_64-linux/{model}.so", tmp_path)
    symbols = subprocess.run(["nm", "-D", "--defined-only", str(so)], capture_output=True, text=True,
                             check=True).stdout
    assert {line.split()[-1] for line in symbols.splitlines() if line.split()[1] in "TDB"} == fmi3_functions()
    dynamic = subprocess.run(["readelf", "-d", str(so)], capture_output=True, text=True, check=True).stdout
    assert {line.split("[", 1)[1].rstrip("]") for line in dynamic.splitlines() if "(NEEDED)" in line} <= \
        {"libc.so.6", "libm.so.6"}


@pytest.mark.parametrize("model", MODELS)
def test_dll_exports_exactly_the_fmi3_functions(native_fmi3_fmu_dir, tmp_path, model):
    dll = _binary(native_fmi3_fmu_dir / f"{model}.fmu", f"binaries/x86_64-windows/{model}.dll", tmp_path)
    machine, names = pe_exports(dll)
    assert machine == 0x8664 and names == fmi3_functions()
    assert {n.lower() for n in pe_imports(dll)} <= {"kernel32.dll", "msvcrt.dll"}


def test_dll_steps_under_wine64_like_the_linux_binary(native_fmi3_fmu_dir, tmp_path):
    wine = find_wine()
    if wine is None or shutil.which(MINGW) is None:
        pytest.skip("wine64 or mingw-w64 missing: scripts/install-system-deps.sh installs them "
                    "(the DLL's exports are still checked above)")
    folder = unzip(native_fmi3_fmu_dir / "OrthoglidePlant.fmu", tmp_path / "fmu")
    md = read_model_description(str(folder))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    exe = compile_win64_host(HOST, tmp_path / "fmi3_host.exe")
    args = ["200", "2.5e-3", f"p:{vr['velocity_noise_variance']}=1e-6", f"p:{vr['platform_mass_error']}=0.2",
            f"i:{vr['force_1']}=12.0", f"i:{vr['force_2']}=90.0", f"i:{vr['force_3']}=-8.0",
            *(f"o:{vr[n]}" for n in ("q_1", "q_2", "q_3", "qd_2", "q_meas_1", "qd_meas_3", "x", "y", "z", "time"))]
    linux = subprocess.run([str(compile_host(HOST, tmp_path / "fmi3_host")), "run",
                            folder / "binaries" / "x86_64-linux" / "OrthoglidePlant.so", md.guid,
                            str(folder / "resources") + os.sep, *args], capture_output=True, text=True,
                           check=True).stdout
    dll = windows_path(folder / "binaries" / "x86_64-windows" / "OrthoglidePlant.dll")
    resources = windows_path(folder / "resources") + "\\"
    windows = run_under_wine(wine, exe, "run", dll, md.guid, resources, *args)
    assert windows.returncode == 0, windows.stderr
    rows_linux, rows_windows = host_rows(linux), host_rows(windows.stdout)
    assert len(rows_windows) == len(rows_linux) == 201
    worst = row_difference(rows_linux, rows_windows)
    print(f"x86_64-windows vs x86_64-linux: largest relative difference {worst:.3g}")
    assert worst <= 1e-12, worst
    assert rows_windows[-1][1] > rows_windows[0][1] + 1e-3  # the y carriage rose [m]
    assert rows_windows[-1][-1] == pytest.approx(0.5)  # time [s] after 200 steps
