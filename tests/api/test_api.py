"""The Python API of ``import orthoglide``: light to import, and its metrics the very numbers of the
paper campaign's tables (REPORT.md) for the same scenario."""

import subprocess
import sys

import pytest

import orthoglide
from orthoglide.campaigns import paper
from orthoglide.errors import ScenarioError


def test_import_orthoglide_loads_neither_pandas_matplotlib_nor_fmpy():
    code = ("import sys, orthoglide; heavy = ('pandas', 'matplotlib', 'fmpy', 'numpy', 'scipy'); "
            "print([m for m in heavy if m in sys.modules])")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"


def test_every_exported_name_resolves_and_unknown_names_raise():
    for name in orthoglide.__all__:
        assert getattr(orthoglide, name) is not None, name
    assert issubclass(orthoglide.OrthoglideError, Exception)
    with pytest.raises(AttributeError, match="no attribute 'runs'"):
        orthoglide.runs  # noqa: B018


def test_an_unknown_setting_is_a_scenario_error_naming_it():
    with pytest.raises(ScenarioError, match=r"unknown scenario setting\(s\) \['controler'\]; allowed: controller"):
        orthoglide.run(controler="rgpc")
    with pytest.raises(ScenarioError, match="flavour = 'c'; allowed: python, native"):
        orthoglide.run(flavour="c")
    with pytest.raises(orthoglide.OrthoglideError, match="max_acceleration = -1"):
        orthoglide.run(max_acceleration=-1)


def _campaign_row(jobs, tmp_path, table):
    status = paper.run_jobs(jobs, tmp_path / "runs", workers=1)
    assert all(error is None for error in status.values()), status
    return table(jobs, tmp_path / "runs", set(status))


def test_default_rgpc_run_gives_the_report_values(fmu_dir, tmp_path):
    """`orthoglide.run(controller='rgpc')` is the campaign's triangle/RGPC/1 m/s² case: its totals
    are the row of REPORT.md's tracking table, computed by the campaign's own code."""
    jobs = [j for j in paper._tracking_jobs(str(fmu_dir), (1.0,))
            if j.labels["controller"] == "rgpc" and j.labels["trajectory"] == "triangle"]
    row = _campaign_row(jobs, tmp_path, paper.tracking_table).iloc[0]
    r = orthoglide.run(controller="rgpc", fmu_dir=str(fmu_dir))
    assert r.scenario == jobs[0].scenario  # the default scenario is the campaign's
    total = r.metrics().loc["total"]
    for column in ("rmse_m", "max_error_m", "force_noise_rms_N", "force_peak_N"):
        assert total[column] == row[column], column
    assert 1e-5 < total["rmse_m"] < 2e-5  # README: RGPC at 1 m/s², 0.013 mm
    # an axis is the same measure on one actuator: eq. 22 of the norm is at most the axes' mean
    m = r.metrics()
    assert total["rmse_m"] <= m.loc[["x", "y", "z"], "rmse_m"].mean()
    assert total["force_peak_N"] == m.loc[["x", "y", "z"], "force_peak_N"].max()


def test_load_step_settling_is_the_disturbance_table_value(fmu_dir, tmp_path):
    jobs = [j for j in paper._load_jobs(str(fmu_dir)) if j.key == "load_gpc_clean"]
    status = paper.run_jobs(jobs, tmp_path / "runs", workers=1)
    row = paper.disturbance_table(tmp_path / "runs", set(status)).set_index("controller").loc["gpc"]
    r = orthoglide.run(controller="gpc", trajectory="hold", noise_variance=0.0, load_mass=paper.LOAD_MASS,
                       load_time=paper.LOAD_TIME, stop_time=paper.LOAD_STOP, fmu_dir=str(fmu_dir))
    assert r.clean() is r  # no noise: no second run
    total = r.metrics().loc["total"]
    assert total["settling_time_s"] == row["settling_time_s"]
    assert total["load_peak_error_m"] == row["peak_error_m"]
    assert total["force_noise_rms_N"] == 0.0


def test_to_csv_and_from_csv_keep_data_units_scenario_and_metrics(fmu_dir, tmp_path):
    r = orthoglide.run(controller="ctc", stop_time=0.1, seed=2, fmu_dir=str(fmu_dir))
    assert r.units["plant.q_1"] == "m" and r.units["controller.force_1"] == "N" and r.units["time"] == "s"
    metrics = r.metrics()
    path = r.to_csv(tmp_path / "r.csv")
    back = orthoglide.Run.from_csv(path)
    assert back.scenario == r.scenario and back.units == r.units
    assert (back.data.to_numpy() == r.data.to_numpy()).all()
    assert back.sidecar["metrics"]["total"]["rmse_m"] == metrics.loc["total", "rmse_m"]
    assert "RMSE eq.22 [mm]" in repr(metrics) and "total" in repr(metrics)


def test_montecarlo_and_design_refuse_bad_settings_with_the_cli_messages(tmp_path):
    from orthoglide.campaigns.montecarlo import MonteCarloError
    from orthoglide.errors import DesignSettingError

    with pytest.raises(MonteCarloError, match=r"--samples = 0 must be an integer >= 1"):
        orthoglide.montecarlo(0, out=tmp_path / "mc", progress=False)
    with pytest.raises(MonteCarloError, match="unexpected keyword argument 'sample_size'"):
        orthoglide.montecarlo(2, out=tmp_path / "mc", sample_size=3)
    with pytest.raises(MonteCarloError, match="flavour = 'c'"):
        orthoglide.montecarlo(2, flavour="c")
    with pytest.raises(DesignSettingError, match=r"design gpc: unknown setting\(s\) \['omega'\]"):
        orthoglide.design("gpc", omega=3.0)
    from orthoglide_control.builtin import builtin_design

    assert orthoglide.design("rgpc").R == builtin_design("rgpc").R  # the committed design, as the FMUs carry
    rst = orthoglide.design("ctc", omega_r=60.0, out=tmp_path / "ctc.json")
    assert rst.design["omega_r"] == 60.0 and '"omega_r": 60.0' in (tmp_path / "ctc.json").read_text()
