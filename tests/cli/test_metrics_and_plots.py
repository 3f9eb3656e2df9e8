"""`orthoglide run`'s metrics (table, --json, --quiet, side-car), `orthoglide plot`,
`orthoglide compare --plot` and the top-level help."""

import json

import pandas as pd
import pytest

import orthoglide
from orthoglide.analysis.run_plots import plot_difference
from orthoglide.cli import main

RUN = ["run", "--trajectory", "circle", "--max-acceleration", "2", "--stop-time", "0.2"]


@pytest.fixture(scope="module")
def two_runs(fmu_dir, tmp_path_factory):
    folder = tmp_path_factory.mktemp("runs")
    for controller in ("ctc", "rgpc"):
        assert main([*RUN, "--controller", controller, "--fmus", str(fmu_dir), "--quiet",
                     "--out", str(folder / f"{controller}.csv")]) == 0
    return folder / "ctc.csv", folder / "rgpc.csv"


def test_run_prints_the_metrics_table_and_json_the_same_values(fmu_dir, tmp_path, capsys):
    out = tmp_path / "r.csv"
    assert main([*RUN, "--controller", "gpc", "--fmus", str(fmu_dir), "--out", str(out)]) == 0
    text = capsys.readouterr().out.splitlines()
    assert text[0].startswith(f"wrote {out} (81 rows")
    assert "over the motion, t = 0.05 .. 0.2 s" in text[1]
    assert text[2].split() == ["axis", "RMSE", "eq.22", "[mm]", "peak", "error", "[mm]", "force", "noise", "RMS",
                               "[N]", "peak", "force", "[N]"]
    assert [line.split()[0] for line in text[3:]] == ["x", "y", "z", "total"]
    sidecar = json.loads(out.with_suffix(".csv.json").read_text())["metrics"]
    assert float(text[6].split()[1]) == pytest.approx(sidecar["total"]["rmse_m"] * 1e3, rel=1e-3)
    assert main([*RUN, "--controller", "gpc", "--fmus", str(fmu_dir), "--out", str(out), "--json"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["metrics"] == sidecar and printed["rows"] == 81
    assert sidecar["units"]["force_noise_rms_N"] == "N" and sidecar["total"]["settling_time_s"] is None
    assert 0 < sidecar["total"]["force_noise_rms_N"] < 1e3
    assert main([*RUN, "--controller", "gpc", "--fmus", str(fmu_dir), "--out", str(out), "--quiet"]) == 0
    assert capsys.readouterr().out == ""


def test_a_run_that_ends_before_the_motion_is_measured_whole(fmu_dir, tmp_path, capsys):
    out = tmp_path / "short.csv"
    assert main(["run", "--controller", "ctc", "--stop-time", "0.02", "--fmus", str(fmu_dir), "--out", str(out)]) == 0
    assert "metrics over the whole run" in capsys.readouterr().out
    assert main(["run", "--controller", "ctc", "--stop-time", "0.02", "--load-mass", "1", "--load-time", "0.5",
                 "--fmus", str(fmu_dir), "--out", str(out), "--quiet"]) == 0  # the step comes after the record


def test_plot_overlays_runs_with_legends_from_their_sidecars(two_runs, tmp_path, capsys):
    for suffix in ("png", "svg", "pdf"):
        fig = tmp_path / f"both.{suffix}"
        assert main(["plot", *map(str, two_runs), "--out", str(fig)]) == 0
        assert fig.stat().st_size > 1000
    assert (tmp_path / "both.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "both.pdf").read_bytes()[:5] == b"%PDF-"
    assert "wrote" in capsys.readouterr().out
    figure = orthoglide.Run.from_csv(two_runs[0]).plot(others=[orthoglide.Run.from_csv(two_runs[1])])
    legends = {tuple(t.get_text() for t in ax.get_legend().get_texts()) for ax in figure.axes if ax.get_legend()}
    assert ("ctc, circle 2 m/s²", "rgpc, circle 2 m/s²") in legends
    assert ("reference", "ctc, circle 2 m/s²", "rgpc, circle 2 m/s²") in legends


@pytest.mark.parametrize("argv, message", [
    (["plot", "PLACEHOLDER", "--out", "fig.jpg"], "--out fig.jpg: the figure file must end in .png, .svg, .pdf"),
    (["plot", "missing.csv", "--out", "fig.png"], "missing.csv: no such file"),
])
def test_plot_usage_errors_exit_2(two_runs, argv, message, capsys):
    argv = [str(two_runs[0]) if a == "PLACEHOLDER" else a for a in argv]
    assert main(argv) == 2
    assert message in capsys.readouterr().err


def test_compare_plot_marks_where_the_tolerance_is_exceeded(two_runs, tmp_path, capsys):
    a = pd.read_csv(two_runs[0])
    b = a.copy()
    b.loc[40:, "plant.q_2"] += 1e-6
    other = tmp_path / "other.csv"
    b.to_csv(other, index=False, float_format="%.17g")
    fig = tmp_path / "diff.png"
    assert main(["compare", str(other), str(two_runs[0]), "--rtol", "0", "--atol", "1e-8", "--plot", str(fig)]) == 1
    assert "wrote" in capsys.readouterr().out and fig.stat().st_size > 1000
    figure = plot_difference(b, a, ["plant.q_2"], ("other", "ctc"), rtol=0.0, atol=1e-8)
    labels = [t.get_text() for t in figure.axes[1].get_legend().get_texts()]
    assert "beyond (41 samples)" in labels
    table = orthoglide.compare(two_runs[0], two_runs[0])
    assert table.attrs["ok"] and table["ok"].all()


def test_help_says_what_the_tool_is_in_plain_words(capsys):
    with pytest.raises(SystemExit):
        main(["--help"])
    text = capsys.readouterr().out
    assert "parallel robot" in text and "orthoglide run --controller rgpc" in text
    assert "``" not in text and ":mod:" not in text
    for command in ("build", "design", "run", "simulate", "plot", "compare", "campaign", "export-ssp", "host-run",
                    "export-fmu", "references"):
        with pytest.raises(SystemExit):
            main([command, "--help"])
        text = capsys.readouterr().out
        assert "``" not in text and ":mod:" not in text and ":func:" not in text, command
