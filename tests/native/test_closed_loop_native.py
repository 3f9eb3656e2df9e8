"""Closed loops of the paper campaign's scenarios, all-native FMUs against all-pythonfmu FMUs,
through our master: max |Δq| <= 1e-9 m on the actuator positions.

The default run takes a representative subset (the three controllers, triangle and circle, low
and high acceleration, noisy and clean, the load step, a trade-off RGPC given by ``rst_file``, and
a Jacobi exchange with the one-sample-delay designs). ``ORTHOGLIDE_NATIVE_FULL=1`` runs every
scenario of ``orthoglide campaign paper`` (87 runs per flavour).
"""

import dataclasses
import os

import numpy as np
import pytest

from orthoglide.campaigns.paper import paper_jobs
from orthoglide.simulation.runner import run_scenario

SUBSET = ("triangle_ctc_a5_noisy", "circle_gpc_a3_noisy", "triangle_rgpc_a1_clean", "circle_rgpc_a5_noisy",
          "load_ctc_clean", "load_gpc_noisy", "load_rgpc_noisy", "tradeoff2_triangle_noisy")
FULL = os.environ.get("ORTHOGLIDE_NATIVE_FULL") == "1"
Q_TOLERANCE = 1e-9  # [m]


JACOBI = "triangle_gpc_a3_noisy_jacobi"  # the same run through the Jacobi exchange (delay-1 designs)


@pytest.fixture(scope="module")
def scenarios(tmp_path_factory):
    """Every scenario of the paper campaign by key (its trade-off designs written once), plus JACOBI."""
    jobs, _ = paper_jobs("fmus", tmp_path_factory.mktemp("designs"))
    chosen = {job.key: job.scenario for job in jobs}
    chosen[JACOBI] = chosen["triangle_gpc_a3_noisy"].replace(exchange="jacobi")
    return chosen


def max_q_difference(scenario, fmu_dir, native_fmu_dir):
    """max |Δq| [m] between the native and the pythonfmu runs of ``scenario``, and the q range [m]."""
    python = run_scenario(dataclasses.replace(scenario, fmu_dir=str(fmu_dir)))
    native = run_scenario(dataclasses.replace(scenario, fmu_dir=str(native_fmu_dir)))
    assert python.ok and native.ok, (python.error, native.error)
    assert python.columns == native.columns and python.data.shape == native.data.shape
    q = ("plant.q_1", "plant.q_2", "plant.q_3")
    dq = max(float(np.max(np.abs(native.column(c) - python.column(c)))) for c in q)
    return dq, max(float(np.ptp(python.column(c))) for c in q)


@pytest.mark.parametrize("key", SUBSET + (JACOBI,))
def test_native_closed_loop_equals_the_python_one(scenarios, fmu_dir, native_fmu_dir, key):
    dq, moved = max_q_difference(scenarios[key], fmu_dir, native_fmu_dir)
    assert dq <= Q_TOLERANCE
    assert moved > 1e-4  # the loop moved (tracking) or was pushed (load step): not two rests compared


@pytest.mark.skipif(not FULL, reason="the whole paper campaign twice (~3 min): set ORTHOGLIDE_NATIVE_FULL=1")
def test_every_paper_scenario(scenarios, fmu_dir, native_fmu_dir):
    worst = {key: max_q_difference(sc, fmu_dir, native_fmu_dir)[0] for key, sc in scenarios.items()}
    assert max(worst.values()) <= Q_TOLERANCE, {k: v for k, v in worst.items() if v > Q_TOLERANCE}
