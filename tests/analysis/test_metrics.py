"""Metrics on hand-computed signals (orthoglide.analysis.metrics, .force_metrics, .load_step, .table)."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pandas as pd
import pytest

from orthoglide.analysis import force_metrics, load_step, metrics
from orthoglide.analysis.force_metrics import force_noise_rms, force_peak
from orthoglide.analysis.load_step import load_step_metrics
from orthoglide.analysis.metrics import (
    MissingColumnsError,
    max_error,
    rms_error,
    rmse_eq22,
    tracking_errors,
    window,
)
from orthoglide.analysis.table import RunMetrics, metrics_table, run_metrics

TE = 2.5e-3  # sample time [s]


def result(n: int = 8, error=(0.0, 0.0, 0.0), force=(0.0, 0.0, 0.0), t0: float = 0.0) -> pd.DataFrame:
    """Result with a constant reference ``0.1 + error`` [m], plant at 0.1 m, constant forces [N]."""
    t = t0 + TE * np.arange(n)
    data: dict[str, np.ndarray] = {"time": t}
    for i in range(3):
        data[f"trajectory.q_ref_{i + 1}"] = np.full(n, 0.1 + error[i])
        data[f"plant.q_{i + 1}"] = np.full(n, 0.1)
        data[f"controller.force_{i + 1}"] = np.full(n, float(force[i]))
    return pd.DataFrame(data)


@pytest.mark.parametrize("module", [metrics, force_metrics, load_step], ids=lambda m: m.__name__)
def test_doctests(module):
    failed, attempted = doctest.testmod(module)
    assert attempted > 0 and failed == 0


def test_tracking_errors_is_reference_minus_true_position():
    df = result(4, error=(0.003, -0.004, 0.0))
    df["plant.q_meas_1"] = 99.0  # the measured position must not be used
    e = tracking_errors(df)
    assert e.shape == (4, 3)
    np.testing.assert_allclose(e, np.tile([0.003, -0.004, 0.0], (4, 1)), atol=1e-15)


def test_constant_345_error():
    e = tracking_errors(result(10, error=(0.003, 0.004, 0.0)))
    assert rmse_eq22(e) == pytest.approx(0.005 / 3, rel=1e-12)  # mean of norms / 3
    assert max_error(e) == pytest.approx(0.005, rel=1e-12)
    assert rms_error(e) == pytest.approx(math.sqrt((9 + 16) / 3) * 1e-3, rel=1e-12)


def test_eq22_is_a_mean_of_norms_not_an_rms():
    # norms 5 mm and 0 mm: eq. 22 = (5 + 0) / (3 * 2) mm; an RMS of the norms would be 5/sqrt(2)
    e = np.array([[0.003, 0.004, 0.0], [0.0, 0.0, 0.0]])
    assert rmse_eq22(e) == pytest.approx(0.005 / 6, rel=1e-12)
    assert rms_error(e) == pytest.approx(math.sqrt(25e-6 / 6), rel=1e-12)
    assert max_error(e) == pytest.approx(0.005, rel=1e-12)


@pytest.mark.parametrize("shape", [(0, 3), (4, 2), (3,)])
def test_error_shape_checked(shape):
    with pytest.raises(ValueError, match=r"shape \(m, 3\)"):
        rmse_eq22(np.zeros(shape))


def test_missing_column_named():
    df = result().drop(columns=["plant.q_2"])
    with pytest.raises(MissingColumnsError, match=r"plant\.q_2") as info:
        tracking_errors(df)
    assert isinstance(info.value, ValueError)


def test_force_noise_rms_known_differences():
    clean = result(6, force=(100.0, 200.0, 300.0))
    noisy = clean.copy()
    # differences +-3 N on axis 1, +-4 N on axis 2, 0 on axis 3: mean square (9 + 16 + 0) / 3
    sign = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
    noisy["controller.force_1"] += 3.0 * sign
    noisy["controller.force_2"] -= 4.0 * sign
    assert force_noise_rms(noisy, clean) == pytest.approx(math.sqrt(25.0 / 3.0), rel=1e-12)
    assert force_noise_rms(clean, clean) == 0.0


def test_force_noise_rms_grid_mismatch():
    clean = result(6)
    with pytest.raises(ValueError, match=r"6 vs 5 samples"):
        force_noise_rms(clean, clean.iloc[:5])
    with pytest.raises(ValueError, match=r"time grid"):
        force_noise_rms(result(6, t0=TE), clean)
    with pytest.raises(MissingColumnsError, match=r"clean run.*controller\.force_3"):
        force_noise_rms(clean, clean.drop(columns=["controller.force_3"]))


def test_force_peak():
    df = result(5, force=(10.0, -450.0, 30.0))
    assert force_peak(df) == 450.0
    with pytest.raises(MissingColumnsError, match=r"controller\.force_1"):
        force_peak(df.drop(columns=["controller.force_1"]))


def test_window_inclusive_and_checked():
    df = result(10)  # t = 0 .. 22.5 ms
    w = window(df, 5e-3, 10e-3)
    np.testing.assert_allclose(w["time"], [5e-3, 7.5e-3, 10e-3])
    assert list(w.index) == [0, 1, 2]
    assert len(window(df)) == 10
    with pytest.raises(ValueError, match="no sample"):
        window(df, 1.0, 2.0)
    with pytest.raises(ValueError, match="before its start"):
        window(df, 0.02, 0.01)


def decay_result(tau: float = 0.02, amplitude: float = 1e-4, load_time: float = 0.5, t_end: float = 1.0,
                 axis: int = 2) -> pd.DataFrame:
    """Error 0 before load_time, then ``amplitude * exp(-(t - load_time)/tau)`` on one axis."""
    t = TE * np.arange(round(t_end / TE))
    e = np.where(t >= load_time - 1e-12, amplitude * np.exp(-(t - load_time) / tau), 0.0)
    df = result(len(t))
    df["trajectory.q_ref_%d" % axis] = df["plant.q_%d" % axis] + e
    return df


def test_load_step_exponential_decay_default_band():
    df = decay_result(tau=0.02, amplitude=1e-4)
    peak, ts = load_step_metrics(df, 0.5)
    assert peak == pytest.approx(1e-4, rel=1e-12)
    # band = 5 % of the peak: exp(-ts/tau) = 0.05, ts = tau ln 20 = 59.9 ms -> next sample 60 ms
    assert ts == pytest.approx(0.060, abs=1e-9)
    assert ts >= 0.02 * math.log(20.0)


def test_load_step_floor_and_explicit_band_and_axis():
    df = decay_result(tau=0.02, amplitude=2e-5)  # 5 % = 1 µm < 2 µm floor: band = 2 µm
    peak, ts = load_step_metrics(df, 0.5)
    assert peak == pytest.approx(2e-5)
    assert ts == pytest.approx(0.02 * math.log(10.0), abs=TE)  # exp(-ts/tau) = 0.1
    _, ts_band = load_step_metrics(df, 0.5, band=1e-5)  # exp(-ts/tau) = 0.5
    assert ts_band == pytest.approx(0.02 * math.log(2.0), abs=TE)
    peak_x, ts_x = load_step_metrics(df, 0.5, axis=1)  # nothing on the x actuator
    assert (peak_x, ts_x) == (0.0, 0.0)
    peak_y, _ = load_step_metrics(df, 0.5, axis=2)
    assert peak_y == pytest.approx(2e-5)


def test_load_step_never_settles_is_inf():
    df = decay_result(tau=10.0, amplitude=1e-4)  # too slow for the 0.5 s record
    peak, ts = load_step_metrics(df, 0.5)
    assert peak == pytest.approx(1e-4)
    assert ts == math.inf


def test_load_step_argument_checks():
    df = decay_result()
    with pytest.raises(ValueError, match="no sample at or after"):
        load_step_metrics(df, 5.0)
    with pytest.raises(ValueError, match="axis"):
        load_step_metrics(df, 0.5, axis=0)
    with pytest.raises(ValueError, match="band"):
        load_step_metrics(df, 0.5, band=-1.0)
    with pytest.raises(MissingColumnsError, match="time"):
        load_step_metrics(df.drop(columns=["time"]), 0.5)


def test_run_metrics_row_and_table():
    clean = result(10, error=(0.003, 0.004, 0.0), force=(100.0, 0.0, -400.0))
    noisy = clean.copy()
    noisy["controller.force_1"] += 6.0  # constant 6 N on one axis: rms sqrt(36/3)
    row = run_metrics(noisy, trajectory="triangle", controller="gpc", max_acceleration_mps2=3.0,
                      clean_df=clean, t_start=TE, t_end=5 * TE)
    assert isinstance(row, RunMetrics)
    assert row.rmse_m == pytest.approx(0.005 / 3)
    assert row.max_error_m == pytest.approx(0.005)
    assert row.force_noise_rms_N == pytest.approx(math.sqrt(12.0))
    assert row.force_peak_N == 400.0
    no_clean = run_metrics(noisy, trajectory="circle", controller="ctc", max_acceleration_mps2=1.0)
    assert math.isnan(no_clean.force_noise_rms_N)
    table = metrics_table([row, no_clean])
    assert list(table.columns) == ["trajectory", "controller", "max_acceleration_mps2", "rmse_m",
                                   "max_error_m", "force_noise_rms_N", "force_peak_N"]
    assert list(table["controller"]) == ["gpc", "ctc"]


def test_reads_csv_result(tmp_path):
    path = tmp_path / "run.csv"
    result(5, error=(0.003, 0.004, 0.0)).to_csv(path, index=False)
    df = pd.read_csv(path)
    assert rmse_eq22(tracking_errors(df)) == pytest.approx(0.005 / 3)
