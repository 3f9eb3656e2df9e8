"""The two flavours of every FMU and where each lives.

``orthoglide build`` writes the pythonfmu FMUs into ``<fmus>/`` and their native (C99, compiled)
twins, with the same interface, into ``<fmus>/native/``. A scenario, a campaign or an SSP picks
one flavour by its FMU folder; :func:`flavour_dir` maps (folder, flavour) to that folder.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["FLAVOURS", "NATIVE_SUBFOLDER", "flavour_dir", "other_flavour"]

FLAVOURS = ("python", "native")
NATIVE_SUBFOLDER = "native"  # <fmus>/native holds the native twins (native_fmus.build_native_fmus)


def flavour_dir(fmus: str | Path, flavour: str) -> str:
    """The folder of the ``flavour`` FMUs of the build in ``fmus``.

    Examples
    --------
    >>> flavour_dir("fmus", "native"), flavour_dir("fmus", "python")
    ('fmus/native', 'fmus')
    """
    if flavour not in FLAVOURS:
        raise ValueError(f"flavour = {flavour!r}; allowed: {', '.join(FLAVOURS)}")
    return str(Path(fmus) / NATIVE_SUBFOLDER) if flavour == "native" else str(fmus)


def other_flavour(flavour: str) -> str:
    """The flavour that is not ``flavour`` (the cross-check's)."""
    if flavour not in FLAVOURS:
        raise ValueError(f"flavour = {flavour!r}; allowed: {', '.join(FLAVOURS)}")
    return FLAVOURS[1 - FLAVOURS.index(flavour)]
