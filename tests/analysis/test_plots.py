"""Figures from small synthetic results (orthoglide.analysis.plots): PNGs written, clear errors."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from orthoglide.analysis.metrics import MissingColumnsError
from orthoglide.analysis.plots import (
    plot_force_noise,
    plot_load_step,
    plot_rmse_vs_acceleration,
    plot_tracking_errors,
    plot_tradeoff,
    plot_workspace_paths,
)

TE = 2.5e-3  # sample time [s]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
CONTROLLERS = ("ctc", "gpc", "rgpc")


def synthetic_run(lag: float, noise: float = 0.0, n: int = 200, seed: int = 0) -> pd.DataFrame:
    """A 25 mm-radius circle followed with a lag [s]; forces 100 N plus noise [N]."""
    rng = np.random.default_rng(seed)
    t = TE * np.arange(n)
    phase = 2 * np.pi * t / (n * TE)
    lagged = 2 * np.pi * (t - lag) / (n * TE)
    data = {"time": t,
            "trajectory.x_ref": 0.025 * np.cos(phase), "trajectory.y_ref": 0.025 * np.sin(phase),
            "trajectory.z_ref": np.zeros(n),
            "plant.x": 0.025 * np.cos(lagged), "plant.y": 0.025 * np.sin(lagged), "plant.z": np.zeros(n)}
    for i in (1, 2, 3):
        data[f"trajectory.q_ref_{i}"] = 0.1 + 0.01 * np.sin(phase + i)
        data[f"trajectory.q_ref_preview_{i}"] = data[f"trajectory.q_ref_{i}"]
        data[f"plant.q_{i}"] = 0.1 + 0.01 * np.sin(lagged + i)
        data[f"controller.force_{i}"] = 100.0 + noise * rng.standard_normal(n)
    return pd.DataFrame(data)


@pytest.fixture
def runs() -> dict[str, pd.DataFrame]:
    return {c: synthetic_run(lag) for c, lag in zip(CONTROLLERS, (0.01, 0.002, 0.003))}


def assert_png(path):
    assert path.exists() and path.stat().st_size > 1000
    assert path.read_bytes()[:8] == PNG_MAGIC


def test_workspace_paths(tmp_path, runs):
    out = plot_workspace_paths(runs, tmp_path / "fig11b.png")
    assert out == tmp_path / "fig11b.png"
    assert_png(out)


def test_tracking_errors(tmp_path, runs):
    assert_png(plot_tracking_errors(runs, tmp_path / "sub" / "fig11a.png"))  # creates the folder


def test_rmse_vs_acceleration(tmp_path):
    rows = [{"trajectory": traj, "controller": c, "max_acceleration_mps2": a,
             "rmse_m": 1e-5 * a * (3 if c == "ctc" else 1)}
            for traj in ("circle", "triangle") for c in CONTROLLERS for a in (5, 1, 2, 3, 4)]
    assert_png(plot_rmse_vs_acceleration(pd.DataFrame(rows), tmp_path / "fig12.png"))


def test_force_noise(tmp_path):
    clean = {c: synthetic_run(0.0) for c in CONTROLLERS}
    noisy = {c: synthetic_run(0.0, noise=s) for c, s in zip(CONTROLLERS, (60.0, 300.0, 3.0))}
    assert_png(plot_force_noise(noisy, clean, tmp_path / "fig13.png"))
    assert_png(plot_force_noise(noisy, clean, tmp_path / "fig13_all.png", axis=None))


def test_force_noise_errors(tmp_path):
    clean = {"ctc": synthetic_run(0.0)}
    noisy = {"ctc": synthetic_run(0.0, noise=10.0), "gpc": synthetic_run(0.0, noise=10.0)}
    with pytest.raises(ValueError, match=r"no noise-free run.*'gpc'"):
        plot_force_noise(noisy, clean, tmp_path / "x.png")
    with pytest.raises(ValueError, match="different time grids"):
        plot_force_noise({"ctc": synthetic_run(0.0, n=100)}, clean, tmp_path / "x.png")
    with pytest.raises(ValueError, match="axis"):
        plot_force_noise(clean, clean, tmp_path / "x.png", axis=4)


def test_load_step(tmp_path, runs):
    assert_png(plot_load_step(runs, 0.25, tmp_path / "fig14.png"))
    with pytest.raises(ValueError, match="before the load step"):
        plot_load_step(runs, 10.0, tmp_path / "x.png")


def test_tradeoff(tmp_path):
    table = pd.DataFrame({
        "setting": ["|u|<=1", "|u|<=4.5", "|u|<=6.5 FIR"],
        "force_noise_rms_N": [1.5, 3.0, 20.0],
        "settling_time_s": [math.inf, 0.12, 0.06],
        "rmse_m": [3e-5, 1.2e-5, 1.0e-5],
    })
    assert_png(plot_tradeoff(table, tmp_path / "tradeoff.png"))
    assert_png(plot_tradeoff(table.iloc[:1], tmp_path / "single.png"))  # one, unsettled setting


@pytest.mark.parametrize("func, column", [
    (plot_workspace_paths, "plant.y"),
    (plot_tracking_errors, "plant.q_3"),
    (lambda r, out: plot_load_step(r, 0.1, out), "trajectory.q_ref_2"),
])
def test_missing_run_column_named(tmp_path, runs, func, column):
    broken = dict(runs, gpc=runs["gpc"].drop(columns=[column]))
    with pytest.raises(MissingColumnsError, match=rf"'gpc'.*{column.replace('.', r'[.]')}"):
        func(broken, tmp_path / "x.png")
    assert not (tmp_path / "x.png").exists()


def test_missing_table_columns_named(tmp_path):
    with pytest.raises(MissingColumnsError, match="rmse_m"):
        plot_rmse_vs_acceleration(pd.DataFrame({"trajectory": ["circle"], "controller": ["ctc"],
                                                "max_acceleration_mps2": [1.0]}), tmp_path / "x.png")
    with pytest.raises(MissingColumnsError, match="settling_time_s"):
        plot_tradeoff(pd.DataFrame({"setting": ["a"], "force_noise_rms_N": [1.0], "rmse_m": [1e-5]}),
                      tmp_path / "x.png")


def test_empty_inputs_rejected(tmp_path):
    with pytest.raises(ValueError, match="at least one"):
        plot_tracking_errors({}, tmp_path / "x.png")
