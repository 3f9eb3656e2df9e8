"""The flavour cross-check of the paper report: matched rows, largest differences, NaN handling."""

import math

import pandas as pd

from orthoglide.analysis.cross_check import compare_tables, cross_check_markdown, largest_differences
from orthoglide.analysis.report import markdown_table

KEYS = ("trajectory", "controller", "max_acceleration_mps2")


def _metrics(rmse):
    return pd.DataFrame({"trajectory": ["triangle", "circle"], "controller": ["gpc", "gpc"],
                         "max_acceleration_mps2": [5.0, 5.0], "rmse_m": rmse, "force_peak_N": [100.0, 90.0]})


def test_rows_are_matched_on_their_keys_whatever_the_order():
    a, b = _metrics([1e-5, 2e-5]), _metrics([1e-5, 2e-5]).iloc[::-1]
    side = compare_tables(a, b, KEYS, ("python", "native"))
    assert list(side.columns) == [*KEYS, "rmse_m (python)", "rmse_m (native)", "force_peak_N (python)",
                                  "force_peak_N (native)"]
    assert (side["rmse_m (python)"] == side["rmse_m (native)"]).all()


def test_largest_difference_names_the_row():
    a, b = _metrics([1e-5, 2e-5]), _metrics([1e-5, 2e-5 * (1 + 1e-6)])
    largest = largest_differences({"metrics": (a, b)}, ("python", "native")).set_index("column")
    assert math.isclose(largest.loc["rmse_m", "largest_rel_difference"], 1e-6, rel_tol=1e-6)
    assert largest.loc["rmse_m", "at"] == "trajectory = circle, controller = gpc, max_acceleration_mps2 = 5.0"
    assert largest.loc["force_peak_N", "largest_abs_difference"] == 0.0


def test_nan_in_both_is_no_difference_and_in_one_is_infinite():
    tradeoff = pd.DataFrame({"setting": ["a", "b"], "rmse_m": [math.nan, 1e-5]})
    same = largest_differences({"tradeoff": (tradeoff, tradeoff.copy())}, ("python", "native"))
    assert same["largest_abs_difference"].item() == 0.0
    one = tradeoff.copy()
    one.loc[1, "rmse_m"] = math.nan
    assert largest_differences({"tradeoff": (tradeoff, one)}, ("python", "native"))["largest_abs_difference"].item() \
        == math.inf


def test_markdown_section_states_the_largest_relative_difference():
    a, b = _metrics([1e-5, 2e-5]), _metrics([1e-5, 2e-5 * (1 + 1e-6)])
    text = cross_check_markdown({"metrics": (a, b)}, ("python", "native"), markdown_table)
    assert "Largest relative difference over all metrics: 1e-06." in text
    assert "| rmse_m (python) | rmse_m (native) |" in text
