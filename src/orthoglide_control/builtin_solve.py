"""Re-solve the six built-in designs, say how each moved, and (on purpose only) commit them.

``orthoglide design --update-builtins`` (``make designs``) calls :func:`update_builtins`;
:func:`resolve_builtins` compares without writing. See :mod:`.builtin` for why the designs are data.
"""

from __future__ import annotations

import datetime as _dt
import platform
from importlib import metadata
from pathlib import Path
from typing import Callable

from .builtin import builtin_design, builtin_path, builtin_record_of, write_builtin
from .design_drift import design_drift, drift_lines
from .errors import BuiltinDesignError

__all__ = ["PROVENANCE_PACKAGES", "provenance", "resolve_builtins", "update_builtins"]

#: The packages whose versions can move a design (recorded with every committed design).
PROVENANCE_PACKAGES = ("numpy", "scipy", "control", "cvxpy", "clarabel")


def _cpu_dispatch() -> list[str]:
    """The SIMD features numpy dispatches on this CPU (they move the RGPC's last digits)."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__ as features
    except ImportError:  # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__ as features
    return sorted(name for name, on in features.items() if on)


def provenance() -> dict:
    """Where and with what a design is solved now: versions, machine, numpy's dispatch, UTC date."""
    versions = {"python": platform.python_version()}
    for name in PROVENANCE_PACKAGES:
        versions[name] = metadata.version(name)
    return {"versions": versions, "machine": platform.machine(), "numpy_cpu_dispatch": _cpu_dispatch(),
            "date": _dt.datetime.now(_dt.timezone.utc).date().isoformat()}


def resolve_builtins(folder: Path | None = None):
    """Solve every default design now and compare it with the committed one.

    Parameters
    ----------
    folder : pathlib.Path, optional
        Folder of the committed files (default :data:`orthoglide_control.builtin.BUILTIN_DIR`).

    Returns
    -------
    list of (controller, loop_delay_steps, RstController, RstController or None, list of Drift or None)
        The re-solved design, the committed one and the drifts (both None where no valid committed
        file exists).
    """
    from .designs import CONTROLLERS, LOOP_DELAYS, design

    out = []
    for controller in CONTROLLERS:
        for delay in LOOP_DELAYS:
            resolved = design(controller, loop_delay_steps=delay)
            try:
                committed = builtin_design(controller, delay, folder)
            except BuiltinDesignError:
                committed, drifts = None, None
            else:
                drifts = design_drift(committed, resolved, delay)
            out.append((controller, delay, resolved, committed, drifts))
    return out


def update_builtins(folder: Path | None = None, progress: Callable[[str], None] = print) -> int:
    """Re-solve the six designs, print how each moved, and write those that moved beyond a
    tolerance of :mod:`~orthoglide_control.design_drift` (or have no valid committed file) with
    their provenance; a design re-solved within every tolerance (numpy on another CPU moves the
    RGPC's last digits) keeps its committed file, so the data does not follow the machine.

    Parameters
    ----------
    folder : pathlib.Path, optional
        Destination (default :data:`orthoglide_control.builtin.BUILTIN_DIR`).
    progress : callable
        Receives the report, line by line.

    Returns
    -------
    int
        How many designs moved beyond a tolerance (or are new).
    """
    stamp = provenance()
    moved = 0
    written = 0
    for controller, delay, resolved, committed, drifts in resolve_builtins(folder):
        title = f"{controller}, loop_delay_steps = {delay}: {builtin_path(controller, delay, folder).name}"
        if drifts is None:
            progress(f"{title}: new (no valid committed file)")
            moved += 1
        elif resolved.to_dict() == committed.to_dict():
            progress(f"{title}: unchanged to the bit (file and its provenance kept)")
            continue
        else:
            for line in drift_lines(title, drifts):
                progress(line)
            if all(d.ok for d in drifts):  # e.g. numpy on another CPU: the committed design stays
                progress(f"{title}: within every tolerance (file and its provenance kept)")
                continue
            moved += 1
        write_builtin(builtin_record_of(resolved, stamp), folder)
        written += 1
    progress(f"wrote {written} built-in design(s) ({moved} moved beyond tolerance or new); "
             "now run `make references` to see what they change in the results")
    return moved
