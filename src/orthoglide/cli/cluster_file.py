"""Cluster configuration files of ``orthoglide campaign montecarlo --config FILE.json``: a JSON
object with any of the keys ``scheduler``, ``tls_ca_file``, ``tls_cert``, ``tls_key`` and
``cluster_timeout``. Relative paths are relative to the file's folder; options given on the command
line override the file. Every key and value is checked, naming the file, the key and what is allowed."""

from __future__ import annotations

import math
from pathlib import Path

__all__ = ["load_cluster_file", "CLUSTER_KEYS"]

_PATHS = ("tls_ca_file", "tls_cert", "tls_key")
CLUSTER_KEYS = ("scheduler", *_PATHS, "cluster_timeout")


def load_cluster_file(path: str | Path) -> dict:
    """Read and check a cluster file; returns argparse defaults of ``campaign montecarlo``.

    Raises
    ------
    MonteCarloError
        Unreadable file, malformed JSON, unknown key or a value of the wrong type.
    """
    from ..campaigns.montecarlo.config import MonteCarloError
    from .scenario_file import read_json_object

    path = Path(path)
    data = read_json_object(path, f"--config = {str(path)!r}", CLUSTER_KEYS, MonteCarloError)
    defaults: dict = {}
    for key in ("scheduler", *_PATHS):
        if key in data:
            if not isinstance(data[key], str) or not data[key]:
                raise MonteCarloError(f"--config = {str(path)!r}: {key} = {data[key]!r} must be a non-empty string")
            defaults[key] = str(path.parent / data[key]) if key in _PATHS else data[key]
    if "cluster_timeout" in data:
        value = data["cluster_timeout"]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
            raise MonteCarloError(f"--config = {str(path)!r}: cluster_timeout = {value!r} must be a finite number "
                                  "> 0 [s]")
        defaults["cluster_timeout"] = float(value)
    return defaults
