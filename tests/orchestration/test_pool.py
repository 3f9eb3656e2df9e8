"""The pool of loaded FMUs (orchestration.ComponentPool): each FMU loaded once per process, every
run on fresh instances, so a pooled run equals a run on freshly loaded FMUs to the bit."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest

from orchestration import ComponentPool, FmuError, Master
from orthoglide.simulation.scenarios import Scenario, build_system

TE = 2.5e-3


def _scenarios(fmu_dir):
    base = Scenario(controller="gpc", trajectory="triangle", max_acceleration=3.0, stop_time=0.3,
                    noise_variance=1e-9, seed=7, fmu_dir=str(fmu_dir))
    other = base.replace(seed=8, params={"plant.platform_mass_error": 0.2, "plant.leg_length_error_1": 3e-4})
    return base, other


def _run(scenario, pool=None):
    spec, stop = build_system(scenario)
    result = Master(spec, TE, pool=pool).run(stop)
    assert result.ok, result.error
    return result.data


def test_pooled_runs_equal_fresh_runs_whatever_ran_before(flavour_dir):
    base, other = _scenarios(flavour_dir)
    fresh_base, fresh_other = _run(base), _run(other)
    pool = ComponentPool()
    try:
        pooled = [_run(s, pool) for s in (base, other, base, other)]
    finally:
        pool.close()
    assert not np.array_equal(fresh_base, fresh_other)  # the two runs differ: a leak would show
    for got, want in zip(pooled, (fresh_base, fresh_other, fresh_base, fresh_other)):
        assert np.array_equal(got, want)  # noise re-seeded, parameters and states from the start values


def test_each_fmu_is_loaded_once_and_reused(native_fmu_dir):
    base, _ = _scenarios(native_fmu_dir)
    pool = ComponentPool()
    try:
        _run(base, pool)
        assert pool.idle_count() == 3
        first = {c.name: c for c in pool.idle_components()}
        _run(base, pool)
        again = {c.name: c for c in pool.idle_components()}
        assert pool.idle_count() == 3
        assert all(again[name] is first[name] for name in first)  # the same loaded FMUs
        assert all(not c._instantiated for c in again.values())  # given back without an instance
    finally:
        pool.close()
    assert pool.idle_count() == 0 and all(not c._loaded for c in first.values())


def test_the_components_of_a_failed_run_are_closed_not_reused(native_fmu_dir):
    base, _ = _scenarios(native_fmu_dir)
    falling = base.replace(trajectory="hold", stop_time=1.0, noise_variance=0.0,
                           params={"controller.force_limit": 1e-3})
    pool = ComponentPool()
    spec, stop = build_system(falling)
    result = Master(spec, TE, pool=pool).run(stop)
    assert isinstance(result.error, FmuError) and "left the workspace" in str(result.error)
    assert pool.idle_count() == 0
    assert np.array_equal(_run(base, pool), _run(base))  # the pool goes on with fresh loads


def test_a_rebuilt_fmu_is_loaded_afresh(native_fmu_dir, tmp_path):
    for name in ("TrajectoryGenerator", "GpcController", "OrthoglidePlant"):
        shutil.copy(native_fmu_dir / f"{name}.fmu", tmp_path / f"{name}.fmu")
    base, _ = _scenarios(tmp_path)
    pool = ComponentPool()
    try:
        _run(base, pool)
        old = {c.name: c for c in pool.idle_components()}
        plant = tmp_path / "OrthoglidePlant.fmu"
        stat = plant.stat()
        os.utime(plant, ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))  # as a rebuild would
        component = pool.acquire("plant", plant)
        assert component is not old["plant"]
        pool.give_back(component)
        assert pool.acquire("controller", tmp_path / "GpcController.fmu") is old["controller"]
    finally:
        pool.close()


def test_a_missing_fmu_is_named(tmp_path):
    with pytest.raises(FmuError, match="is not a file"):
        ComponentPool().acquire("plant", tmp_path / "missing.fmu")
