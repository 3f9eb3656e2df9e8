"""Where and what the master unzips: only what running needs (modelDescription, this platform's
binary, resources), into the chosen folder, removed when the component closes."""

from __future__ import annotations

import os
from pathlib import Path

import fmpy

import orchestration.extraction as extraction
from orchestration import FmuComponent


def _files(folder: str) -> set[str]:
    return {str(p.relative_to(folder)) for p in Path(folder).rglob("*") if p.is_file()}


def test_only_what_running_needs_is_unzipped_and_removed_on_close(native_fmu_dir, tmp_path, monkeypatch):
    monkeypatch.setenv("ORTHOGLIDE_UNZIP_DIR", str(tmp_path))
    with FmuComponent("plant", native_fmu_dir / "OrthoglidePlant.fmu") as plant:
        folder = plant._unzip_dir
        assert Path(folder).parent == tmp_path
        files = _files(folder)
        assert files == {"modelDescription.xml", f"binaries/{fmpy.platform}/OrthoglidePlant.so",
                         "resources/orthoglide_build.json"}  # no sources/, no other platforms
        plant.instantiate()
        plant.initialize(0.0)
        plant.do_step(0.0, 2.5e-3)  # the binary loaded from there runs
    assert not Path(folder).exists()


def test_pythonfmu_resources_are_unzipped(fmu_dir, tmp_path, monkeypatch):
    monkeypatch.setenv("ORTHOGLIDE_UNZIP_DIR", str(tmp_path))
    with FmuComponent("plant", fmu_dir / "OrthoglidePlant.fmu") as plant:
        files = _files(plant._unzip_dir)
        assert "resources/OrthoglidePlant.py" in files
        assert all(f.startswith(("resources/", f"binaries/{fmpy.platform}/")) or f == "modelDescription.xml"
                   for f in files)


def test_unzip_root_honours_the_users_choice(monkeypatch, tmp_path):
    monkeypatch.setenv("ORTHOGLIDE_UNZIP_DIR", str(tmp_path))
    assert extraction.unzip_root() == str(tmp_path)
    monkeypatch.delenv("ORTHOGLIDE_UNZIP_DIR")
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    assert extraction.unzip_root() is None  # the system's temporary folder, i.e. $TMPDIR
    monkeypatch.delenv("TMPDIR")
    root = extraction.unzip_root()
    if os.path.isdir("/dev/shm") and not os.statvfs("/dev/shm").f_flag & (os.ST_NOEXEC | os.ST_RDONLY):
        assert root == "/dev/shm"
    else:
        assert root is None


def test_folders_left_by_dead_processes_are_removed(native_fmu_dir, tmp_path, monkeypatch):
    """A SIGKILLed worker cannot remove its extractions; the next process that unzips there does."""
    import subprocess
    import sys

    monkeypatch.setenv("ORTHOGLIDE_UNZIP_DIR", str(tmp_path))
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True,
                          text=True, check=True)
    left = tmp_path / f"{extraction._PREFIX}{dead.stdout.strip()}-abc"
    (left / "binaries").mkdir(parents=True)
    alive = tmp_path / f"{extraction._PREFIX}{os.getppid()}-def"  # a live process (pytest's parent)
    alive.mkdir()
    foreign = tmp_path / "fmu_unrelated"
    foreign.mkdir()
    monkeypatch.setattr(extraction, "_swept", set())
    with FmuComponent("plant", native_fmu_dir / "OrthoglidePlant.fmu") as plant:
        assert Path(plant._unzip_dir).name.startswith(f"{extraction._PREFIX}{os.getpid()}-")
    assert not left.exists() and alive.exists() and foreign.exists()


def test_a_closed_pythonfmu_fmu_leaves_no_folder_in_sys_path(fmu_dir, tmp_path, monkeypatch):
    """pythonfmu's loader puts the FMU's resources/ first in sys.path; once the component closes
    and its folder is removed, the entry goes too (later imports would look there first)."""
    import sys

    monkeypatch.setenv("ORTHOGLIDE_UNZIP_DIR", str(tmp_path))
    monkeypatch.setattr(sys, "path", list(sys.path))
    with FmuComponent("plant", fmu_dir / "OrthoglidePlant.fmu") as plant:
        plant.instantiate()
        resources = str(Path(plant._unzip_dir) / "resources")
        assert resources in sys.path  # what the loader did
    assert resources not in sys.path and not Path(resources).exists()
