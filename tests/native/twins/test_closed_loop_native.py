"""Closed loops of the paper campaign's scenarios, all-native FMUs against all-pythonfmu FMUs,
through our master: max |Δq| <= 1e-9 m on the actuator positions.

Every scenario of ``orthoglide campaign paper`` (87 runs per flavour: the three controllers,
triangle and circle, every acceleration, noisy and clean, the load steps, the trade-off RGPCs given
by ``rst_file``), plus a Jacobi exchange with the one-sample-delay designs: about 10 s here since
the master's loop runs in C.
"""

import dataclasses

import numpy as np
import pytest

from orthoglide.campaigns.paper import paper_jobs
from orthoglide.simulation.runner import run_scenario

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


def test_every_paper_scenario(scenarios, fmu_dir, native_fmu_dir):
    results = {key: max_q_difference(sc, fmu_dir, native_fmu_dir) for key, sc in scenarios.items()}
    assert len(results) == 88
    assert not {k: dq for k, (dq, _) in results.items() if dq > Q_TOLERANCE}
    # every loop moved (tracking) or was pushed (load step): not two rests compared
    assert not {k: moved for k, (_, moved) in results.items() if moved <= 1e-4}
