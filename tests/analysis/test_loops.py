"""The loop figures and tables of the report (§5.2 Bode comparison, Fig. 9, noise sensitivity)."""

import pandas as pd
import pytest

from orthoglide.analysis.loops import (BANDWIDTH_TOLERANCE, DAMPING_TOLERANCE, loop_designs, same_loop_verdict,
                                       write_loop_analysis)
from orthoglide.analysis.report import evaluate_claims
from orthoglide_control.frequency import loop_figures

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("loops")
    return out, write_loop_analysis(out)


def test_tables_and_figures_are_written(results):
    out, res = results
    for name in ("fig9_templates.png", "bode_reference.png", "noise_sensitivity.png"):
        assert (out / name).read_bytes()[:8] == PNG, name
    table = pd.read_csv(out / "loops.csv")
    assert list(table["controller"]) == ["ctc", "gpc", "rgpc"]
    assert list(pd.read_csv(out / "templates.csv")["template"]) == ["y/d", "u/b", "y/d", "u/b"]


def test_table_rows_are_the_control_module_figures(results):
    _, res = results
    designs = loop_designs(0)
    row = res.table.set_index("controller").loc["ctc"]
    f = loop_figures(designs["ctc"])
    assert row["bandwidth_rad_s"] == pytest.approx(f.bandwidth_rad_s)
    assert row["damping_ratio"] == pytest.approx(f.damping_ratio)
    assert row["resonance_peak_dB"] > 0  # T = R: the PID acts on the error, its zeros lift |y/r| above 1


def _table(bw_ctc, bw_gpc, z_ctc, z_gpc):
    return pd.DataFrame([{"controller": "ctc", "bandwidth_rad_s": bw_ctc, "resonance_peak_dB": 0.0,
                          "damping_ratio": z_ctc},
                         {"controller": "gpc", "bandwidth_rad_s": bw_gpc, "resonance_peak_dB": 0.0,
                          "damping_ratio": z_gpc}])


@pytest.mark.parametrize("bw_gpc, z_gpc, holds", [
    (100.0, 0.7, True),
    (100.0 * (1 + 0.9 * BANDWIDTH_TOLERANCE), 0.7 + 0.9 * DAMPING_TOLERANCE, True),
    (100.0 * (1 + 1.1 * BANDWIDTH_TOLERANCE), 0.7, False),
    (100.0, 0.7 - 1.1 * DAMPING_TOLERANCE, False),
])
def test_same_loop_verdict_uses_the_tolerances(bw_gpc, z_gpc, holds):
    verdict, evidence = same_loop_verdict(_table(100.0, bw_gpc, 0.7, z_gpc))
    assert verdict is holds
    assert "CTC 100 rad/s" in evidence


def test_the_claim_row_is_added_with_the_loop_table(results):
    _, res = results
    empty = pd.DataFrame(columns=["trajectory", "controller", "max_acceleration_mps2", "rmse_m",
                                  "force_noise_rms_N"])
    claims = evaluate_claims(empty, pd.DataFrame(columns=["controller"]), res.table)
    assert claims[-1].text.startswith("GPC has the bandwidth and damping of CTC")
    assert claims[-1].holds is same_loop_verdict(res.table)[0]
