"""`orthoglide run` and `orthoglide compare` from the command line (exit codes, messages, files)."""

import json

import pandas as pd
import pytest

from orthoglide.cli import main


@pytest.fixture(scope="module")
def reference_run(fmu_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("run") / "ref.csv"
    code = main(["run", "--controller", "ctc", "--trajectory", "circle", "--max-acceleration", "2",
                 "--stop-time", "0.2", "--seed", "4", "--fmus", str(fmu_dir), "--out", str(out)])
    assert code == 0
    return out


def test_run_writes_the_csv_and_sidecar(reference_run):
    df = pd.read_csv(reference_run)
    assert list(df.columns[:1]) == ["time"] and len(df) == 81
    assert {c.split(".")[0] for c in df.columns[1:]} == {"trajectory", "controller", "plant"}
    meta = json.loads(reference_run.with_suffix(".csv.json").read_text())
    assert meta["scenario"]["seed"] == 4 and meta["scenario"]["trajectory"] == "circle"


def test_same_inputs_give_byte_identical_csvs(reference_run, fmu_dir, tmp_path):
    again = tmp_path / "again.csv"
    assert main(["run", "--controller", "ctc", "--trajectory", "circle", "--max-acceleration", "2",
                 "--stop-time", "0.2", "--seed", "4", "--fmus", str(fmu_dir), "--out", str(again)]) == 0
    assert again.read_bytes() == reference_run.read_bytes()


def test_compare_identical_passes_and_perturbed_fails(reference_run, tmp_path, capsys):
    assert main(["compare", str(reference_run), str(reference_run)]) == 0
    df = pd.read_csv(reference_run)
    df["plant.q_2"] += 1e-6
    perturbed = tmp_path / "perturbed.csv"
    df.to_csv(perturbed, index=False, float_format="%.17g")
    capsys.readouterr()
    assert main(["compare", str(perturbed), str(reference_run), "--atol", "1e-9", "--rtol", "0"]) == 1
    text = capsys.readouterr().out
    assert "plant.q_2" in text and "NO" in text
    assert main(["compare", str(perturbed), str(reference_run), "--atol", "2e-6", "--rtol", "0",
                 "--columns", "plant.q_2"]) == 0


@pytest.mark.parametrize("args, pattern", [
    (["run", "--trajectory", "square", "--out", "x.csv"], "invalid choice: 'square'"),
    (["run", "--max-acceleration", "nan", "--out", "x.csv"], "--max-acceleration = 'nan' must be a finite number > 0 [m/s²]"),
    (["run", "--max-acceleration", "-1", "--out", "x.csv"], "--max-acceleration = '-1' must be a finite number > 0"),
    (["run", "--noise-variance=-1e-9", "--out", "x.csv"], "must be a finite number >= 0 [m²]"),
    (["run", "--seed", "-3", "--out", "x.csv"], "--seed = -3 must be an integer >= 0"),
    (["compare", "a.csv", "b.csv", "--rtol", "-1"], "--rtol = '-1' must be a finite number >= 0"),
])
def test_usage_errors_exit_2_with_the_value(args, pattern, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(args)
    assert exit_info.value.code == 2
    assert pattern in capsys.readouterr().err


@pytest.mark.parametrize("extra, pattern", [
    (["--controller", "lqr"], "controller = 'lqr' is neither one of ctc, gpc, rgpc nor an existing FMU"),
    (["--param", "plant.mass=3"], "OrthoglidePlant.fmu has no parameter 'mass'"),
    (["--param", "robot.seed=3"], "unknown component 'robot'"),
    (["--param", "plant.seed"], "must read COMPONENT.NAME=VALUE"),
])
def test_scenario_errors_exit_2(fmu_dir, tmp_path, extra, pattern, capsys):
    code = main(["run", "--fmus", str(fmu_dir), "--out", str(tmp_path / "x.csv"), *extra])
    assert code == 2
    assert pattern in capsys.readouterr().err


def test_a_file_that_is_not_an_fmu_is_refused(fmu_dir, tmp_path, capsys):
    fake = tmp_path / "fake.fmu"
    fake.write_text("not a zip")
    assert main(["run", "--controller", str(fake), "--fmus", str(fmu_dir), "--out", str(tmp_path / "x.csv")]) == 2
    assert "is not a valid FMU" in capsys.readouterr().err


def test_an_fmu_without_the_standard_io_is_refused(fmu_dir, tmp_path, capsys):
    assert main(["run", "--controller", str(fmu_dir / "OrthoglidePlant.fmu"), "--fmus", str(fmu_dir),
                 "--out", str(tmp_path / "x.csv")]) == 2
    assert "lacks the standard controller I/O: missing inputs ['q_ref_preview_1'" in capsys.readouterr().err


def test_a_failing_run_exits_1_and_keeps_the_partial_csv(fmu_dir, tmp_path, capsys):
    out = tmp_path / "fall.csv"
    code = main(["run", "--trajectory", "hold", "--stop-time", "1", "--param", "controller.force_limit=0.001",
                 "--fmus", str(fmu_dir), "--out", str(out)])
    assert code == 1
    assert "left the workspace" in capsys.readouterr().err
    assert 10 < len(pd.read_csv(out)) < 400


@pytest.mark.parametrize("content, pattern", [
    ("", "not a readable CSV"),
    ("a,b\n1,2\n3,4\n", "first column must be 'time'"),
    ('"time","x"\n0,1\n', "needs at least two rows"),
    ('"time","x"\n0,abc\n1,2\n', "non-numeric column"),
])
def test_compare_rejects_malformed_files(reference_run, tmp_path, content, pattern, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text(content)
    assert main(["compare", str(bad), str(reference_run)]) == 2
    assert pattern in capsys.readouterr().err


def test_compare_names_missing_columns(reference_run, tmp_path, capsys):
    df = pd.read_csv(reference_run).drop(columns=["plant.q_1"])
    partial = tmp_path / "partial.csv"
    df.to_csv(partial, index=False)
    assert main(["compare", str(partial), str(reference_run)]) == 2
    assert "lacks column(s) ['plant.q_1']" in capsys.readouterr().err
