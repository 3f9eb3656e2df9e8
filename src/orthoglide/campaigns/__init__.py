"""Experiment campaigns over many scenarios: the paper's experiments (:mod:`.paper`) and the Monte
Carlo robustness campaign on Dask (:mod:`.montecarlo`)."""
