"""The locked environment: requirements/lock.txt pins, with hashes, every package that
pyproject.toml asks for; the running environment is that lock; the builds record it; and the
variables of ``make test-baseline-cpu`` really cut numpy's and OpenBLAS's kernels to a CPU without
AVX2."""

from __future__ import annotations

import ctypes
import json
import re
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement

from orthoglide.environment import (LOCK_FILE, RECORDED, installed_versions, lock_record, lock_sha256,
                                    locked_versions, moved)

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
LOCKED = locked_versions()


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def _requested() -> list[Requirement]:
    project = PYPROJECT["project"]
    extras = project["optional-dependencies"]
    lines = [*project["dependencies"], *extras["test"], *extras["hosts"], *PYPROJECT["build-system"]["requires"]]
    return [Requirement(line) for line in lines]


def test_the_lock_pins_every_requested_package_within_its_range():
    wrong = [f"{r}: locked {LOCKED.get(_canonical(r.name), 'not at all')}" for r in _requested()
             if not r.specifier.contains(LOCKED.get(_canonical(r.name), "0.dev0"), prereleases=True)
             or _canonical(r.name) not in LOCKED]
    assert not wrong, "re-resolve the lock (make lock):\n" + "\n".join(wrong)
    assert {"pip", "setuptools", "wheel", "distributed"} <= set(LOCKED)  # installer, build backend, an extra's


def test_every_pin_is_exact_and_carries_sha256_hashes():
    text = LOCK_FILE.read_text()
    blocks = re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 6)[-1])  # one block per pin, after the header
    pins = [b for b in blocks if not b.startswith("#") and b.strip()]
    assert len(pins) == len(LOCKED) > 50
    for block in pins:
        assert re.match(r"^[a-z0-9-]+==[^\s]+ \\\n", block), block.splitlines()[0]
        assert re.search(r"--hash=sha256:[0-9a-f]{64}", block), block.splitlines()[0]


def test_the_running_environment_is_the_lock():
    off = {}
    for name, version in LOCKED.items():
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            installed = "not installed"
        if installed != version:
            off[name] = (installed, version)
    assert not off, f"(installed, locked) differ: {off}; reinstall with make venv"


def test_the_build_records_the_lock_and_the_versions_that_matter(fmu_dir):
    manifest = json.loads((fmu_dir / "manifest.json").read_text())
    assert manifest["lock"] == {"file": "requirements/lock.txt", "sha256": lock_sha256(), "off_lock": {}}
    assert manifest["versions"] == installed_versions()
    assert {name: manifest["versions"][name] for name in RECORDED} == {name: LOCKED[name] for name in RECORDED}


def test_a_package_off_the_lock_is_named(tmp_path):
    lock = tmp_path / "lock.txt"
    lock.write_text(LOCK_FILE.read_text().replace(f"\nnumpy=={LOCKED['numpy']} ", "\nnumpy==0.1 "))
    record = lock_record(path=lock)
    assert record["off_lock"] == {"numpy": {"installed": LOCKED["numpy"], "locked": "0.1"}}
    assert record["sha256"] == lock_sha256(lock) != lock_sha256()


def test_moved_names_each_changed_added_and_removed_pin():
    old = {"numpy": "2.4.6", "scipy": "1.17.1", "gone": "1.0"}
    new = {"numpy": "2.4.7", "scipy": "1.17.1", "fresh": "0.3"}
    assert moved(old, new) == ["fresh 0.3 (added)", "gone 1.0 (removed)", "numpy 2.4.6 -> 2.4.7"]
    assert moved(LOCKED, LOCKED) == []


_PROBE = r"""
import ctypes, glob, json, os, numpy, scipy
from orthoglide.environment import numpy_simd
cores = []
for pattern in ("numpy.libs/*openblas*", "scipy.libs/*openblas*"):
    for lib in glob.glob(os.path.join(os.path.dirname(os.path.dirname(numpy.__file__)), pattern)):
        handle = ctypes.CDLL(lib)
        name = next(s for s in ("scipy_openblas_get_corename64_", "scipy_openblas_get_corename")
                    if hasattr(handle, s))
        getattr(handle, name).restype = ctypes.c_char_p
        cores.append(getattr(handle, name)().decode())
print(json.dumps({"simd": numpy_simd(), "openblas": cores}))
"""


def _baseline_cpu_variables() -> dict[str, str]:
    """The variables that ``make test-baseline-cpu`` sets (the Makefile's ``BASELINE_CPU``)."""
    line = re.search(r"^BASELINE_CPU := (.*)$", (ROOT / "Makefile").read_text(), re.MULTILINE).group(1)
    return {name: value.strip('"') for name, value in re.findall(r'(\w+)=("[^"]*"|\S+)', line)}


def test_the_baseline_cpu_variables_cut_numpy_and_openblas_to_a_cpu_without_avx2():
    variables = _baseline_cpu_variables()
    assert set(variables) == {"NPY_DISABLE_CPU_FEATURES", "OPENBLAS_CORETYPE"}
    env = {**variables, "PATH": "/usr/bin:/bin"}
    out = subprocess.run([sys.executable, "-c", _PROBE], env=env, capture_output=True, text=True, check=True)
    probe = json.loads(out.stdout)
    assert probe["simd"]["baseline"] == ["X86_V2"] and probe["simd"]["dispatched"] == [], probe
    assert probe["openblas"] == ["Nehalem", "Nehalem"], probe  # numpy's and scipy's OpenBLAS
