"""The build hash: what makes built FMUs stale. Besides the bundled packages' Python (the source
hash the FMUs check at run time) it covers the FMU scripts, the loader's patch and C shim and the
build's own code; the native FMUs record the hash of the pythonfmu build their interface came from."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest

from fmu_support.build_info import BUNDLED_PACKAGES
from orthoglide.build import FMU_SOURCES, SRC_ROOT, build_hash


@pytest.fixture(scope="module")
def src_copy(tmp_path_factory) -> Path:
    """The part of ``src/`` the pythonfmu build reads, copied (without caches)."""
    root = tmp_path_factory.mktemp("src")
    folders = {*BUNDLED_PACKAGES, *(Path(s.script).parent.as_posix() for s in FMU_SOURCES)}
    for name in folders:
        shutil.copytree(SRC_ROOT / name, root / name, ignore=shutil.ignore_patterns("__pycache__"))
    for name in ("orthoglide/build.py", "native_fmus/ls_ref.py", "native_fmus/reproducible.py"):
        (root / name).parent.mkdir(exist_ok=True)
        shutil.copy(SRC_ROOT / name, root / name)
    return root


def test_the_manifest_records_the_hash_of_the_current_sources(fmu_dir):
    assert json.loads((fmu_dir / "manifest.json").read_text())["build_hash"] == build_hash()


def test_the_copy_hashes_like_the_tree(src_copy):
    assert build_hash(src_copy) == build_hash()


@pytest.mark.parametrize("changed", ["controller_fmu/GpcController.py", "fmu_support/loader/pythonfmu-loader.patch",
                                     "fmu_support/loader/pythonfmu_shim.c", "orthoglide/build.py",
                                     "orthoglide_model/dynamics.py"])
def test_a_changed_build_input_changes_the_hash(src_copy, changed):
    path = src_copy / changed
    original = path.read_bytes()
    try:
        path.write_bytes(original + b"\n")
        assert build_hash(src_copy) != build_hash()
    finally:
        path.write_bytes(original)


def test_a_compiled_cache_does_not_change_it(src_copy):
    cache = src_copy / "fmu_support" / "__pycache__"
    cache.mkdir(exist_ok=True)
    (cache / "slave.cpython-311.pyc").write_bytes(b"\0")
    try:
        assert build_hash(src_copy) == build_hash()
    finally:
        shutil.rmtree(cache)


def test_the_native_fmus_record_the_build_of_their_twins(fmu_dir, native_fmu_dir):
    twins = json.loads((fmu_dir / "manifest.json").read_text())["build_hash"]
    assert json.loads((native_fmu_dir / "manifest.json").read_text())["twins_build_hash"] == twins
