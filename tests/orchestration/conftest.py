"""Fixtures of the master's tests: the FMUs of each flavour."""

from __future__ import annotations

import pytest

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)

_FOLDERS = {"python": "fmu_dir", "native": "native_fmu_dir", "native-fmi3": "native_fmi3_fmu_dir"}


@pytest.fixture(params=list(_FOLDERS))
def flavour_dir(request):
    """The FMUs of one flavour: pythonfmu, native FMI 2.0, native FMI 3.0."""
    return request.getfixturevalue(_FOLDERS[request.param])
