"""Shared fixtures for the control tests: src on sys.path, cached designs (the loop simulator is
in loop_simulation.py)."""

import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[2] / "src"
if str(SRC) not in sys.path:
    sys.path.insert(0, str(SRC))


@pytest.fixture(scope="session")
def default_designs():
    """All six default designs, built once (the RGPC solves take ~0.5 s each)."""
    from orthoglide_control.designs import design
    return {(c, d): design(c, d) for c in ("ctc", "gpc", "rgpc") for d in (0, 1)}
