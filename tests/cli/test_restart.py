"""``orthoglide run --save-state-at T --state-out FILE`` and ``orthoglide run --restart FILE``: the
continued run's rows from T on equal the uninterrupted run's to the bit (both exchanges, all three
builds), several continuations from one file, and every refusal is exit 2 with one line."""

from __future__ import annotations

import shutil
import zipfile

import pytest

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from orthoglide.cli import main

# RGPC with noise, a load step after T and the triangle moving at T: every kind of state is used
SCENARIO = ["--controller", "rgpc", "--trajectory", "triangle", "--max-acceleration", "5", "--seed", "7",
            "--load-mass", "1", "--load-time", "0.2", "--stop-time", "0.3"]
T = "0.15"  # [s] step 60


@pytest.fixture(params=["python", "native", "native-fmi3"])
def build(request):
    """``--fmus`` and ``--flavour`` of one build: pythonfmu, native FMI 2.0, native FMI 3.0."""
    if request.param == "native-fmi3":
        return ["--fmus", str(request.getfixturevalue("native_fmi3_fmu_dir"))]
    return ["--fmus", str(request.getfixturevalue("fmu_dir")), "--flavour", request.param]


def _rows(path, start=0.0):
    """The CSV's header and its rows from ``start`` [s] on, as written (17 digits: to the bit)."""
    header, *rows = path.read_text().splitlines()
    return header, [r for r in rows if float(r.split(",")[0]) >= start - 1e-12]


def _run(*argv) -> int:
    return main(["run", *argv])


@pytest.mark.parametrize("exchange", ["ordered", "jacobi"])
def test_a_restarted_run_equals_the_uninterrupted_one_to_the_bit(build, exchange, tmp_path):
    full, tail, ckpt = tmp_path / "full.csv", tmp_path / "tail.csv", tmp_path / "t.ckpt"
    assert _run(*SCENARIO, *build, "--exchange", exchange, "--save-state-at", T, "--state-out", str(ckpt),
                "--out", str(full)) == 0
    assert _run("--restart", str(ckpt), "--out", str(tail)) == 0
    header, rows = _rows(full, float(T))
    assert _rows(tail) == (header, rows) and len(rows) == 61
    assert [float(rows[i].split(",")[0]) for i in (0, -1)] == [60 * 2.5e-3, 120 * 2.5e-3]  # t = n·Te


def test_saving_changes_nothing_and_writes_the_same_file_twice(fmu_dir, tmp_path):
    native = ["--fmus", str(fmu_dir), "--flavour", "native"]
    plain, saved = tmp_path / "plain.csv", tmp_path / "saved.csv"
    assert _run(*SCENARIO, *native, "--out", str(plain)) == 0
    for name in ("a", "b"):
        assert _run(*SCENARIO, *native, "--save-state-at", T, "--state-out", str(tmp_path / f"{name}.ckpt"),
                    "--out", str(saved)) == 0
    assert saved.read_bytes() == plain.read_bytes()
    assert (tmp_path / "a.ckpt").read_bytes() == (tmp_path / "b.ckpt").read_bytes()


def test_several_continuations_from_one_checkpoint(native_fmi3_fmu_dir, tmp_path):
    fmus = ["--fmus", str(native_fmi3_fmu_dir)]
    scenario = [a if a != "0.3" else "0.2" for a in SCENARIO]  # the first 0.2 s, saved at their end
    first = tmp_path / "first.ckpt"
    assert _run(*scenario, *fmus, "--save-state-at", "0.2", "--state-out", str(first),
                "--out", str(tmp_path / "first.csv")) == 0
    longer = [a if a != "0.3" else "0.4" for a in SCENARIO]
    assert _run(*longer, *fmus, "--out", str(tmp_path / "whole.csv")) == 0
    header, whole = _rows(tmp_path / "whole.csv", 0.2)
    # to another end time; then on from a checkpoint saved by a continuation
    second = tmp_path / "second.ckpt"
    assert _run("--restart", str(first), "--stop-time", "0.4", "--save-state-at", "0.3", "--state-out", str(second),
                "--out", str(tmp_path / "to_04.csv")) == 0
    assert _rows(tmp_path / "to_04.csv") == (header, whole)
    assert _run("--restart", str(first), "--stop-time", "0.25", "--out", str(tmp_path / "to_025.csv")) == 0
    assert _rows(tmp_path / "to_025.csv") == (header, whole[:21])
    assert _run("--restart", str(second), "--stop-time", "0.4", "--out", str(tmp_path / "from_03.csv")) == 0
    assert _rows(tmp_path / "from_03.csv") == (header, whole[40:])


@pytest.fixture(scope="module")
def saved(native_fmi3_fmu_dir, tmp_path_factory):
    """A checkpoint at 0.15 s of a native FMI 3.0 run and a copy of its FMUs."""
    folder = tmp_path_factory.mktemp("saved")
    fmus = shutil.copytree(native_fmi3_fmu_dir, folder / "fmus")
    assert _run(*SCENARIO, "--fmus", str(fmus), "--save-state-at", T, "--state-out", str(folder / "t.ckpt"),
                "--out", str(folder / "full.csv")) == 0
    return folder


def _refused(capsys, *argv, message):
    assert _run(*argv) == 2
    err = capsys.readouterr().err
    assert message in err and "Traceback" not in err, err
    return err


def test_a_stop_or_a_save_time_before_the_checkpoint_is_refused(saved, capsys, tmp_path):
    ckpt, out = str(saved / "t.ckpt"), str(tmp_path / "x.csv")
    _refused(capsys, "--restart", ckpt, "--seed", "7", "--out", out, message="--seed cannot be given with it")
    _refused(capsys, "--restart", ckpt, "--stop-time", "0.15", "--out", out,
             message="not after the checkpoint's time 0.15 s")
    _refused(capsys, "--restart", ckpt, "--save-state-at", "0.1", "--state-out", str(tmp_path / "y"), "--out", out,
             message="--save-state-at = 0.1 s is outside the run; allowed: a time on the grid t = 0.0 + n·0.0025 s "
                     "in [0.15, 0.3] s (n = 60 .. 120)")
    assert not (tmp_path / "x.csv").exists()


def test_a_damaged_file_or_other_fmus_are_refused(saved, capsys, tmp_path):
    out = str(tmp_path / "x.csv")
    damaged = tmp_path / "damaged.ckpt"
    data = bytearray((saved / "t.ckpt").read_bytes())
    with zipfile.ZipFile(saved / "t.ckpt") as archive:
        info = archive.getinfo("states/plant.bin")
    data[info.header_offset + 30 + len(info.filename) + info.compress_size // 2] ^= 0x10
    damaged.write_bytes(bytes(data))
    _refused(capsys, "--restart", str(damaged), "--out", out, message=f"checkpoint {damaged}")
    damaged.write_bytes(bytes(data[:100]))
    _refused(capsys, "--restart", str(damaged), "--out", out, message="is not a readable checkpoint")
    # the same FMUs in another folder are fine; another build of one of them (a byte more) is not
    moved = shutil.copytree(saved / "fmus", tmp_path / "moved")
    assert _run("--restart", str(saved / "t.ckpt"), "--fmus", str(moved), "--out", out) == 0
    with zipfile.ZipFile(moved / "OrthoglidePlant.fmu", "a") as archive:
        archive.comment = b"rebuilt"
    _refused(capsys, "--restart", str(saved / "t.ckpt"), "--fmus", str(moved), "--out", out,
             message="the checkpoint holds the states of other FMUs: plant:")
    shutil.copy(moved / "GpcController.fmu", moved / "RgpcController.fmu")
    _refused(capsys, "--restart", str(saved / "t.ckpt"), "--fmus", str(moved), "--out", out,
             message="controller: model_name 'RgpcController' in the checkpoint, 'GpcController'")


def test_a_failed_run_keeps_the_checkpoint_it_passed_and_says_so(fmu_dir, tmp_path, capsys):
    falling = ["--controller", "gpc", "--trajectory", "hold", "--stop-time", "1", "--param",
               "controller.force_limit=1e-3", "--fmus", str(fmu_dir), "--flavour", "native"]
    early, late = tmp_path / "early.ckpt", tmp_path / "late.ckpt"
    assert _run(*falling, "--save-state-at", "0.01", "--state-out", str(early), "--out", str(tmp_path / "a.csv")) == 1
    assert f"the state at 0.01 s was saved into {early}" in capsys.readouterr().err and early.is_file()
    assert _run(*falling, "--save-state-at", "1", "--state-out", str(late), "--out", str(tmp_path / "b.csv")) == 1
    assert f"the state at 1 s was not saved into {late}" in capsys.readouterr().err and not late.exists()
