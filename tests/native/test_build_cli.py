"""``orthoglide build`` builds both flavours; ``--flavour`` picks one."""

from __future__ import annotations

import json
import shutil

from fmpy.validation import validate_fmu

from orthoglide.cli import main


def test_native_flavour_builds_the_twins_of_the_python_fmus(fmu_dir, tmp_path, capsys):
    for fmu in fmu_dir.glob("*.fmu"):
        shutil.copy(fmu, tmp_path / fmu.name)
    shutil.copy(fmu_dir / "manifest.json", tmp_path / "manifest.json")
    assert main(["build", "--out", str(tmp_path), "--flavour", "native"]) == 0
    assert "native FMU(s) in" in capsys.readouterr().out
    native = tmp_path / "native" / "OrthoglidePlant.fmu"
    assert validate_fmu(str(native)) == []
    manifest = json.loads((tmp_path / "native" / "manifest.json").read_text())
    assert manifest["source_hash"] == json.loads((fmu_dir / "manifest.json").read_text())["source_hash"]


def test_native_flavour_without_the_python_twin_says_what_to_do(tmp_path, capsys):
    assert main(["build", "--out", str(tmp_path), "--flavour", "native"]) == 1
    err = capsys.readouterr().err
    assert "OrthoglidePlant.fmu is missing: build the pythonfmu FMUs first" in err
    assert not (tmp_path / "native" / "OrthoglidePlant.fmu").exists()


def test_python_flavour_builds_no_native_fmu(tmp_path):
    assert main(["build", "--out", str(tmp_path), "--flavour", "python", "--only", "OrthoglidePlant"]) == 0
    assert (tmp_path / "OrthoglidePlant.fmu").is_file()
    assert not (tmp_path / "native").exists()
