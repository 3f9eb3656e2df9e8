"""``orthoglide run``'s checkpoint options refused before anything runs: a save time off the grid
or outside the run, one option of the pair without the other, a scenario option with --restart,
a file that is not a checkpoint, an FMU that declares no serializable state: exit 2, one line, no
traceback."""

from __future__ import annotations

import re
import zipfile

import pytest

from orthoglide.cli import main


def _refused(capsys, *argv, message):
    assert main(["run", *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    return err


@pytest.mark.parametrize("value, reason", [("0.0501", "is not on the sample grid"), ("0.2", "is outside the run")])
def test_a_save_time_off_the_grid_or_after_the_stop_is_refused(fmu_dir, tmp_path, capsys, value, reason):
    _refused(capsys, "--stop-time", "0.1", "--fmus", str(fmu_dir), "--flavour", "native", "--save-state-at", value,
             "--state-out", str(tmp_path / "s.ckpt"), "--out", str(tmp_path / "x.csv"),
             message=f"--save-state-at = {value} s {reason}; allowed: a time on the grid t = 0.0 + n·0.0025 s in "
                     "[0.0, 0.1] s (n = 0 .. 40)")
    assert not (tmp_path / "x.csv").exists()


def test_one_option_of_the_pair_is_refused(tmp_path, capsys):
    _refused(capsys, "--save-state-at", "0.1", "--out", str(tmp_path / "x.csv"),
             message="--save-state-at and --state-out go together: give --state-out FILE too")
    _refused(capsys, "--state-out", str(tmp_path / "s.ckpt"), "--out", str(tmp_path / "x.csv"),
             message="give --save-state-at T too")


def test_a_scenario_option_with_restart_or_a_file_that_is_no_checkpoint_is_refused(tmp_path, capsys):
    junk = tmp_path / "junk.ckpt"
    junk.write_text("not a zip")
    for option in (["--controller", "gpc"], ["--seed", "0"], ["--exchange", "ordered"], ["--no-uncertainty"],
                   ["--param", "plant.seed=1"], ["--flavour", "python"], ["--max-acc", "2"]):
        _refused(capsys, "--restart", str(junk), *option, "--out", str(tmp_path / "x.csv"),
                 message=f"cannot be given with it (allowed: --stop-time, --out, --fmus, --save-state-at, --state-out)")
    _refused(capsys, "--restart", str(junk), "--out", str(tmp_path / "x.csv"),
             message=f"checkpoint {junk} is not a readable checkpoint")
    _refused(capsys, "--restart", str(tmp_path / "none.ckpt"), "--out", str(tmp_path / "x.csv"),
             message="No such file or directory")


def test_an_fmu_without_serializable_state_is_refused_by_name(native_fmu_dir, tmp_path, capsys):
    stateless = tmp_path / "StatelessCtc.fmu"
    with zipfile.ZipFile(native_fmu_dir / "CtcController.fmu") as source, zipfile.ZipFile(stateless, "w") as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = re.sub(rb'\s+can(GetAndSetFMUstate|SerializeFMUstate)="[^"]*"', b"", data)
            target.writestr(item, data)
    err = _refused(capsys, "--controller", str(stateless), "--stop-time", "0.1", "--fmus", str(native_fmu_dir),
                   "--save-state-at", "0.05", "--state-out", str(tmp_path / "s.ckpt"), "--out", str(tmp_path / "x.csv"),
                   message="controller (StatelessCtc.fmu, FMI 2.0) declares canGetAndSetFMUstate=false and "
                           "canSerializeFMUstate=false")
    assert "error: cannot save the state at t = 0.05 s: " in err and not (tmp_path / "s.ckpt").exists()
