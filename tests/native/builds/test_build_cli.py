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


def test_without_zig_the_build_names_the_package_and_its_install_command(fmu_dir, tmp_path, capsys, monkeypatch):
    import importlib.util

    for fmu in fmu_dir.glob("*.fmu"):
        shutil.copy(fmu, tmp_path / fmu.name)
    shutil.copy(fmu_dir / "manifest.json", tmp_path / "manifest.json")
    find_spec = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda name, *a: None if name == "ziglang" else find_spec(name, *a))
    assert main(["build", "--out", str(tmp_path), "--flavour", "native"]) == 1
    err = capsys.readouterr().err
    assert "PyPI package ziglang==0.17.1" in err and "-m pip install ziglang==0.17.1" in err, err
    assert not (tmp_path / "native").exists() and not (tmp_path / "native-fmi3").exists()


def test_a_failed_cross_build_fails_the_build_and_keeps_the_previous_fmus(fmu_dir, tmp_path):
    """A platform whose compile fails is never left out quietly: the build fails naming it, and the
    FMUs already in the folder stay as they were (no FMU without that platform folder appears)."""
    import dataclasses

    import pytest

    from native_fmus import NativeBuildError
    from native_fmus.fmi3 import FMI3
    from native_fmus.build import build_native_fmus
    from native_fmus.platforms import Target

    broken = dataclasses.replace(FMI3, targets=(*FMI3.targets, Target("riscv64-linux", "zig", "no-such-cpu-linux-gnu",
                                                                       ".so", "")))
    out = tmp_path / "native-fmi3"
    out.mkdir()
    (out / "OrthoglidePlant.fmu").write_bytes(b"the previous build")
    with pytest.raises(NativeBuildError, match=r"OrthoglidePlant \(riscv64-linux\): riscv64-linux: .* failed"):
        build_native_fmus(fmu_dir, out, only=["OrthoglidePlant"], win64=False, progress=lambda line: None,
                          variant=broken)
    assert sorted(p.name for p in out.iterdir()) == ["OrthoglidePlant.fmu"]
    assert (out / "OrthoglidePlant.fmu").read_bytes() == b"the previous build"


def test_another_zig_version_is_refused_with_the_pinned_install_line(monkeypatch):
    from importlib import metadata

    import pytest

    from native_fmus.compiler import CompileError
    from native_fmus.platforms import zig_cc

    version = metadata.version
    monkeypatch.setattr(metadata, "version", lambda name: "0.11.0" if name == "ziglang" else version(name))
    with pytest.raises(CompileError, match=r"ziglang 0\.11\.0 is installed, the native FMUs are built with "
                                           r"ziglang==0\.17\.1 .*-m pip install ziglang==0\.17\.1"):
        zig_cc()
