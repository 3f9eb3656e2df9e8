"""The same commit and toolchain give the same FMU bytes (native_fmus.reproducible): a second
``orthoglide build`` in another folder, later, in another time zone, locale, umask and temporary
folder, with numpy's SIMD dispatch cut to X86_V2 (as on a CPU without AVX2) and OpenBLAS's kernels
to Nehalem's, writes all 15 FMUs byte for byte as the session's build did, and ``orthoglide
export-fmu`` of one scenario from each build writes the same closed-loop FMU. A difference names
the FMU, the members that differ and, when Debian's diffoscope is installed, what differs in them."""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import sys
import time
import zipfile
from pathlib import Path

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from orthoglide.build import FMU_SOURCES

FOLDERS = ("", "native", "native-fmi3")  # fmus/, fmus/native (FMI 2.0), fmus/native-fmi3 (FMI 3.0)
EXPORT = ("export-fmu", "--controller", "rgpc", "--trajectory", "circle", "--max-acceleration", "2.0")
# UTC+14 as a POSIX rule (no time zone database needed), another locale than this session's
VARIED = {"TZ": "<+14>-14", "LC_ALL": "POSIX" if os.environ.get("LC_ALL") == "C.UTF-8" else "C.UTF-8",
          "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR", "OPENBLAS_CORETYPE": "Nehalem"}
UMASK = 0o077


def _orthoglide(*args: str, cwd: Path, env: dict | None = None, umask: int = -1) -> None:
    done = subprocess.run([sys.executable, "-m", "orthoglide.cli", *args], cwd=cwd, env=env, umask=umask,
                          capture_output=True, text=True)
    assert done.returncode == 0, f"orthoglide {' '.join(args)} failed:\n{done.stdout}{done.stderr}"


def _members(fmu: Path) -> dict[str, str]:
    with zipfile.ZipFile(fmu) as archive:
        return {info.filename: f"{hashlib.sha256(archive.read(info)).hexdigest()} {info.date_time} "
                               f"{info.external_attr >> 16:o}" for info in archive.infolist()}


def _difference(first: Path, second: Path) -> str | None:
    """None when the files are equal, else what differs: the members (order, content, time, mode)
    and diffoscope's report when it is installed."""
    if first.read_bytes() == second.read_bytes():
        return None
    a, b = _members(first), _members(second)
    changed = sorted(n for n in a.keys() | b.keys() if a.get(n) != b.get(n))
    what = f"{first.name}: members {changed}" if changed else f"{first.name}: the member order or zip headers"
    if shutil.which("diffoscope"):  # Debian's diffoscope-minimal (scripts/install-system-deps.sh)
        try:
            report = subprocess.run(["diffoscope", "--no-progress", "--text", "-", str(first), str(second)],
                                    capture_output=True, text=True, timeout=300)
            what += "\n" + (report.stdout or report.stderr)[:6000]
        except subprocess.TimeoutExpired:
            what += "\n(diffoscope took over 300 s)"
    return what


def test_a_second_build_elsewhere_later_in_another_environment_writes_the_same_bytes(
        fmu_dir, native_fmu_dir, native_fmi3_fmu_dir, tmp_path):
    root = Path(__file__).resolve().parents[3]
    first_loop = tmp_path / "first" / "loop.fmu"
    first_loop.parent.mkdir()
    _orthoglide(*EXPORT, "--fmus", str(fmu_dir), "--out", str(first_loop), cwd=root)
    time.sleep(3)  # the second build a few seconds later: no clock reaches the bytes
    work, scratch = tmp_path / "elsewhere" / "work", tmp_path / "elsewhere" / "tmp"
    work.mkdir(parents=True)
    scratch.mkdir()
    env = {**os.environ, **VARIED, "TMPDIR": str(scratch)}
    _orthoglide("build", "--out", "second", cwd=work, env=env, umask=UMASK)
    _orthoglide(*EXPORT, "--fmus", "second", "--out", "loop.fmu", cwd=work, env=env, umask=UMASK)
    names = [f"{s.model_identifier}.fmu" for s in FMU_SOURCES]
    pairs = [(fmu_dir / folder / name, work / "second" / folder / name) for folder in FOLDERS for name in names]
    assert len(pairs) == 15 and all(second.is_file() for _, second in pairs)
    differences = [d for d in (_difference(*pair) for pair in [*pairs, (first_loop, work / "loop.fmu")]) if d]
    assert not differences, "two builds of one commit differ:\n" + "\n\n".join(differences)
