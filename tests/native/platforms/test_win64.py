"""The binaries of the native FMUs: self-contained (C runtime only); the win64 DLL (cross-compiled
with mingw-w64) exports exactly the FMI 2.0 functions, and a win64 console host (fmu_host.c) that
loads it under wine64 and steps it gives the samples of the linux64 binary."""

from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest
from fmpy import read_model_description

from native_fmus import NATIVE_MODELS
from native_fmus.compiler import MINGW
from native_helpers import (HOSTS, compile_host, compile_win64_host, find_wine, host_rows, pe_exports, pe_imports,
                            row_difference, run_under_wine, unzip, windows_path)

HOST = HOSTS / "fmu_host.c"

FMI2_FUNCTIONS = {
    "fmi2GetTypesPlatform", "fmi2GetVersion", "fmi2SetDebugLogging", "fmi2Instantiate", "fmi2FreeInstance",
    "fmi2SetupExperiment", "fmi2EnterInitializationMode", "fmi2ExitInitializationMode", "fmi2Terminate",
    "fmi2Reset", "fmi2GetReal", "fmi2GetInteger", "fmi2GetBoolean", "fmi2GetString", "fmi2SetReal",
    "fmi2SetInteger", "fmi2SetBoolean", "fmi2SetString", "fmi2GetFMUstate", "fmi2SetFMUstate",
    "fmi2FreeFMUstate", "fmi2SerializedFMUstateSize", "fmi2SerializeFMUstate", "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative", "fmi2SetRealInputDerivatives", "fmi2GetRealOutputDerivatives",
    "fmi2DoStep", "fmi2CancelStep", "fmi2GetStatus", "fmi2GetRealStatus", "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus", "fmi2GetStringStatus",
}


def _win64_dll(native_fmu_dir: Path, model: str, folder: Path) -> Path:
    """The model's DLL copied into ``folder``; skips (saying why) when it was built without mingw-w64."""
    import zipfile

    with zipfile.ZipFile(native_fmu_dir / f"{model}.fmu") as archive:
        name = f"binaries/win64/{model}.dll"
        if name not in archive.namelist():
            assert shutil.which(MINGW) is None, f"{name} is missing although {MINGW} is installed"
            pytest.skip(f"{MINGW} missing, so the FMUs carry no win64 DLL: scripts/install-system-deps.sh installs it")
        (folder / f"{model}.dll").write_bytes(archive.read(name))
    return folder / f"{model}.dll"


@pytest.mark.parametrize("model", [m.model_identifier for m in NATIVE_MODELS])
def test_binaries_need_only_the_c_runtime(native_fmu_dir, tmp_path, model):
    """Self-contained: the .so needs libc and libm only, the DLL KERNEL32 and msvcrt (no Python)."""
    import zipfile

    with zipfile.ZipFile(native_fmu_dir / f"{model}.fmu") as archive:
        (tmp_path / f"{model}.so").write_bytes(archive.read(f"binaries/linux64/{model}.so"))
    dynamic = subprocess.run(["readelf", "-d", str(tmp_path / f"{model}.so")], capture_output=True, text=True,
                             check=True).stdout
    needed = {line.split("[", 1)[1].rstrip("]") for line in dynamic.splitlines() if "(NEEDED)" in line}
    assert needed <= {"libc.so.6", "libm.so.6"}
    dll = _win64_dll(native_fmu_dir, model, tmp_path)
    assert {n.lower() for n in pe_imports(dll)} <= {"kernel32.dll", "msvcrt.dll"}


@pytest.mark.parametrize("model", [m.model_identifier for m in NATIVE_MODELS])
def test_shared_library_exports_exactly_the_fmi2_functions(native_fmu_dir, tmp_path, model):
    """-fvisibility=hidden: the robot model, the layer's helpers and the model functions stay inside."""
    import zipfile

    with zipfile.ZipFile(native_fmu_dir / f"{model}.fmu") as archive:
        (tmp_path / f"{model}.so").write_bytes(archive.read(f"binaries/linux64/{model}.so"))
    symbols = subprocess.run(["nm", "-D", "--defined-only", str(tmp_path / f"{model}.so")], capture_output=True,
                             text=True, check=True).stdout
    assert {line.split()[-1] for line in symbols.splitlines() if line.split()[1] in "TDB"} == FMI2_FUNCTIONS


@pytest.fixture(scope="module")
def plant(native_fmu_dir, tmp_path_factory):
    folder = unzip(native_fmu_dir / "OrthoglidePlant.fmu", tmp_path_factory.mktemp("win64") / "fmu")
    return folder, read_model_description(str(folder))


@pytest.mark.parametrize("model", [m.model_identifier for m in NATIVE_MODELS])
def test_dll_exports_exactly_the_fmi2_functions(native_fmu_dir, tmp_path, model):
    machine, names = pe_exports(_win64_dll(native_fmu_dir, model, tmp_path))
    assert machine == 0x8664  # x86-64
    assert names == FMI2_FUNCTIONS


def test_dll_steps_under_wine64_like_the_linux64_binary(plant, tmp_path):
    wine = find_wine()
    if wine is None or shutil.which(MINGW) is None:
        pytest.skip("wine64 or mingw-w64 missing: scripts/install-system-deps.sh installs them "
                    "(the DLL's exports are still checked above)")
    folder, md = plant
    vr = {v.name: v.valueReference for v in md.modelVariables}
    exe = compile_win64_host(HOST, tmp_path / "fmu_host.exe")
    args = ["200", "2.5e-3", f"p:{vr['velocity_noise_variance']}=1e-6",
            f"p:{vr['platform_mass_error']}=0.2", f"i:{vr['force_1']}=12.0", f"i:{vr['force_2']}=90.0",
            f"i:{vr['force_3']}=-8.0",
            *(f"o:{vr[n]}" for n in ("q_1", "q_2", "q_3", "qd_2", "q_meas_1", "qd_meas_3", "x", "y", "z"))]
    uri = (folder / "resources").as_uri()
    linux = subprocess.run([str(compile_host(HOST, tmp_path / "fmu_host")), "run",
                            folder / "binaries" / "linux64" / "OrthoglidePlant.so", md.guid, uri, *args],
                           capture_output=True, text=True, check=True).stdout
    dll = windows_path(folder / "binaries" / "win64" / "OrthoglidePlant.dll")
    windows = run_under_wine(wine, exe, "run", dll, md.guid, uri, *args)
    assert windows.returncode == 0, windows.stderr
    rows_linux, rows_windows = host_rows(linux), host_rows(windows.stdout)
    assert len(rows_windows) == len(rows_linux) == 201
    worst = row_difference(rows_linux, rows_windows)
    print(f"win64 vs linux64: largest relative difference {worst:.3g}")
    assert worst <= 1e-12, worst
    assert rows_windows[-1][1] > rows_windows[0][1] + 1e-3  # the y carriage rose (m)
