import argparse
import json

import pytest

from orthoglide.cli.design import add_design_parser, run_design


def parser():
    p = argparse.ArgumentParser(prog="orthoglide")
    add_design_parser(p.add_subparsers(dest="command"))
    return p


def test_json_output(tmp_path):
    out = tmp_path / "gpc.json"
    args = parser().parse_args(["design", "gpc", "--json", "--out", str(out)])
    assert run_design(args) == 0
    data = json.loads(out.read_text())
    for key in ("controller", "R", "S", "T", "T_lead", "Te", "counts", "closed_loop_poles", "margins", "design"):
        assert key in data
    assert data["counts"] == [3, 2, 10] and data["T_lead"] == 10
    assert all(len(p) == 2 for p in data["closed_loop_poles"])
    assert data["design"]["N2"] == 10


def test_summary_and_overrides(capsys):
    args = parser().parse_args(["design", "ctc", "--omega-r", "40", "--derivative-filter-n", "20"])
    assert args.func(args) == 0
    text = capsys.readouterr().out
    assert "counts (R, S, T): (3, 2, 3)" in text and "|z| =" in text and "phase margin" in text
    assert "|u/b| at Nyquist" in text and "R = [" in text


def test_rgpc_delay_and_template_options(capsys):
    args = parser().parse_args(["design", "rgpc", "--loop-delay-steps", "1", "--noise-bound", "10",
                                "--yd-upper", "0.006:1,0.03:0.6,0.09:0.15,inf:0.02", "--json"])
    assert run_design(args) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["T_lead"] == 11 and data["design"]["noise_bound"] == 10.0


def test_infeasible_design_returns_1(capsys):
    args = parser().parse_args(["design", "rgpc", "--noise-bound", "0.01"])
    assert run_design(args) == 1
    assert "noise bound" in capsys.readouterr().err


@pytest.mark.parametrize("argv, word", [
    (["design", "pid"], "invalid choice"),
    (["design", "ctc", "--omega-r", "-5"], "-5"),
    (["design", "gpc", "--N1", "0"], ">= 1"),
    (["design", "rgpc", "--D-pole", "1.5"], "> -1 and < 1"),
    (["design", "rgpc", "--yd-upper", "0.1:1"], "inf"),
    (["design", "gpc", "--loop-delay-steps", "3"], "invalid choice"),
])
def test_bad_options_exit_2(capsys, argv, word):
    with pytest.raises(SystemExit) as exc:
        parser().parse_args(argv)
    assert exc.value.code == 2
    assert word in capsys.readouterr().err


def test_without_tuning_options_the_committed_design_is_shown(capsys):
    from orthoglide_control.builtin import builtin_design

    args = parser().parse_args(["design", "rgpc", "--json"])
    assert run_design(args) == 0
    data = json.loads(capsys.readouterr().out)
    committed = builtin_design("rgpc")
    assert tuple(data["R"]) == committed.R and tuple(data["T"]) == committed.T


@pytest.mark.parametrize("argv, word", [
    (["design", "--update-builtins", "gpc"], "takes no controller"),
    (["design", "--update-builtins", "--N2", "12"], "takes no controller, tuning option"),
    (["design"], "the controller (ctc, gpc or rgpc) is required"),
])
def test_update_builtins_misuse_exits_2(capsys, argv, word):
    args = parser().parse_args(argv)
    assert run_design(args) == 2
    assert word in capsys.readouterr().err
