"""The references hold on a CPU without AVX2: every FMU of every build, alone and in the closed
loops, reproduces them bit for bit with numpy's SIMD dispatch cut to the x86-64-v2 baseline and
OpenBLAS on its Nehalem kernels, as `orthoglide references` reports in a fresh process (numpy reads
its dispatch settings at import)."""

from __future__ import annotations

import os
import subprocess
import sys

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture: builds native-fmi3)

#: numpy as on a CPU without AVX2 (X86_V3) or AVX-512 (X86_V4); OpenBLAS on its SSE4 kernels.
BASELINE_CPU = {"NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4", "OPENBLAS_CORETYPE": "Nehalem"}


def _baseline_run(*argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *argv], env={**os.environ, **BASELINE_CPU},
                          capture_output=True, text=True, timeout=600, check=False)


def test_numpy_honours_the_restricted_dispatch():
    probe = _baseline_run("-c", "from numpy._core._multiarray_umath import __cpu_features__ as f; "
                                "print(f['X86_V2'], f['X86_V3'], f.get('X86_V4', False))")
    assert probe.returncode == 0, probe.stderr
    assert probe.stdout.split() == ["True", "False", "False"]  # numpy's groups of dispatched kernels


def test_every_build_reproduces_the_references_on_a_baseline_cpu(fmu_dir, native_fmu_dir, native_fmi3_fmu_dir):
    run = _baseline_run("-m", "orthoglide.cli", "references", "--fmus", str(fmu_dir))
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]
    assert "0 difference(s) from the references" in run.stdout
