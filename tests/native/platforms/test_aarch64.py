"""The aarch64-linux binaries of the FMI 3.0 FMUs, run: a small C master (hosts/fmi3_loop_host.c),
built by zig for aarch64-linux and run under qemu-aarch64 in an empty environment (``env -i``),
steps the closed loop of trajectory, controller and plant on their ``binaries/aarch64-linux``
libraries; the same master built for x86_64-linux steps it on ``binaries/x86_64-linux``. Every
printed sample (``%.17g``) of the two runs must be the same text: bit for bit equal doubles.

An FMU state saved on one architecture continues on the other (hosts/state_host.c, both ways): the
serialized bytes are little-endian by construction, not a copy of the host's memory.

Needs qemu-user and an aarch64 glibc (libc6-arm64-cross): scripts/install-system-deps.sh installs
both; without them the test says which command installs them."""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus.platforms import GLIBC_FLOOR, zig_cc
from native_helpers import HOSTS, fmi_headers
from orthoglide.simulation.scenarios import Scenario, build_system

HOST_SOURCE = HOSTS / "fmi3_loop_host.c"
AARCH64_SYSROOT = Path("/usr/aarch64-linux-gnu")  # Debian's libc6-arm64-cross
PRINTED = (("plant", "q_1"), ("plant", "q_2"), ("plant", "q_3"), ("plant", "x"), ("plant", "y"), ("plant", "z"),
           ("controller", "force_1"), ("controller", "force_2"), ("controller", "force_3"),
           ("trajectory", "q_ref_preview_1"))
STEPS = 700  # 1.75 s at 2.5 ms: the whole triangle of the default scenario


def _qemu() -> str:
    qemu = shutil.which("qemu-aarch64")
    if qemu is None or not (AARCH64_SYSROOT / "lib" / "ld-linux-aarch64.so.1").is_file():
        pytest.skip("qemu-aarch64 or the aarch64 glibc is missing: apt-get install qemu-user libc6-arm64-cross "
                    "(scripts/install-system-deps.sh installs both)")
    return qemu


def build_host(triple: str, out: Path, source: Path = HOST_SOURCE) -> Path:
    """A C host (fmi3_loop_host.c) compiled by zig for ``triple`` (FMPy's FMI 3 headers as system
    headers: they are not ours, and clang's -Wpedantic flags their () prototypes)."""
    subprocess.run([*zig_cc(), "-target", triple, "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                    "-isystem", str(fmi_headers()), "-o", str(out), str(source), "-ldl"], check=True,
                   capture_output=True, text=True)
    return out


def _arguments(fmu_dir: Path, platform: str, tmp_path: Path) -> list[str]:
    """The host's arguments for the default GPC scenario (Jacobi designs) on ``platform``'s binaries."""
    spec, _ = build_system(Scenario(controller="gpc", exchange="jacobi", fmu_dir=str(fmu_dir)))
    index = {c.name: k for k, c in enumerate(spec.components)}
    arguments, references = [], {}
    for component in spec.components:
        folder = tmp_path / platform / component.name
        with zipfile.ZipFile(component.path) as archive:
            archive.extractall(folder)
        md = read_model_description(str(folder))
        references[component.name] = {v.name: v for v in md.modelVariables}
        library = folder / "binaries" / platform / f"{md.coSimulation.modelIdentifier}.so"
        arguments.append(f"fmu:{library}:{md.instantiationToken}:{folder / 'resources'}/")
    for component in spec.components:
        for name, value in component.parameters.items():
            variable = references[component.name][name]
            kind = {"Float64": "f", "Int32": "i", "String": "s"}[variable.type]
            text = repr(float(value)) if kind == "f" else str(int(value)) if kind == "i" else str(value)
            arguments.append(f"{kind}{index[component.name]}:{variable.valueReference}={text}")
    for c in spec.connections:
        arguments.append(f"c:{index[c.src_component]}:{references[c.src_component][c.src_variable].valueReference}:"
                         f"{index[c.dst_component]}:{references[c.dst_component][c.dst_variable].valueReference}")
    arguments += [f"o:{index[c]}:{references[c][name].valueReference}" for c, name in PRINTED]
    return arguments


def _run(command: list[str]) -> list[str]:
    done = subprocess.run(["env", "-i", *command], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout.splitlines()


def test_the_closed_loop_on_aarch64_equals_x86_64_bit_for_bit(native_fmi3_fmu_dir, tmp_path):
    qemu = _qemu()
    x86 = build_host(f"x86_64-linux-gnu.{GLIBC_FLOOR}", tmp_path / "loop_x86_64")
    arm = build_host(f"aarch64-linux-gnu.{GLIBC_FLOOR}", tmp_path / "loop_aarch64")
    h = "0.0025"
    native = _run([str(x86), str(STEPS), h, *_arguments(native_fmi3_fmu_dir, "x86_64-linux", tmp_path)])
    emulated = _run([qemu, "-L", str(AARCH64_SYSROOT), str(arm), str(STEPS), h,
                     *_arguments(native_fmi3_fmu_dir, "aarch64-linux", tmp_path)])
    assert len(native) == STEPS + 1 and all(len(line.split()) == len(PRINTED) for line in native)
    q1 = [float(line.split()[0]) for line in native]
    assert max(q1) - min(q1) > 1e-3  # the loop moved: not two rests compared
    different = [n for n, (a, b) in enumerate(zip(native, emulated)) if a != b]
    assert emulated == native, f"{len(different)} of {len(native)} samples differ, first at step {different[:1]}"


STATE_IO = {  # inputs held and outputs printed by hosts/state_host.c
    "OrthoglidePlant": ({"force_1": 1.5, "force_2": 75.0, "force_3": -2.0}, ("q_1", "q_meas_1", "qd_meas_2", "y")),
    "RgpcController": ({"q_ref_preview_1": 0.3107, "q_meas_1": 0.3105, "qd_meas_1": 0.01}, ("force_1", "force_2")),
}


@pytest.mark.parametrize("model", sorted(STATE_IO))
def test_a_state_moves_between_x86_64_and_aarch64(native_fmi3_fmu_dir, tmp_path, model):
    qemu = _qemu()
    source = HOSTS / "state_host.c"
    hosts = {"x86_64-linux": [str(build_host(f"x86_64-linux-gnu.{GLIBC_FLOOR}", tmp_path / "state_x86_64", source))],
             "aarch64-linux": [qemu, "-L", str(AARCH64_SYSROOT),
                               str(build_host(f"aarch64-linux-gnu.{GLIBC_FLOOR}", tmp_path / "state_aarch64", source))]}
    folder = tmp_path / "fmu"
    with zipfile.ZipFile(native_fmi3_fmu_dir / f"{model}.fmu") as archive:
        archive.extractall(folder)
    md = read_model_description(str(folder))
    vrs = {v.name: v.valueReference for v in md.modelVariables}
    inputs, outputs = STATE_IO[model]
    io = [f"i:{vrs[n]}={v!r}" for n, v in inputs.items()] + [f"o:{vrs[n]}" for n in outputs]

    def args(platform):
        return [str(folder / "binaries" / platform / f"{model}.so"), md.instantiationToken, f"{folder / 'resources'}/"]

    steps, save_at = "12", "5"
    for source_platform, target_platform in (("x86_64-linux", "aarch64-linux"), ("aarch64-linux", "x86_64-linux")):
        blob = tmp_path / f"{source_platform}.state"
        saved = _run([*hosts[source_platform], "save", *args(source_platform), steps, save_at, str(blob), *io])
        restored = _run([*hosts[target_platform], "restore", *args(target_platform), steps, save_at, str(blob), "0",
                         *io])
        assert len(saved) == 7 and saved[0] != saved[-1]  # it moved
        assert restored == saved, (source_platform, target_platform)
