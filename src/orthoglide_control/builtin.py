"""The built-in designs as committed data: CTC, GPC and RGPC for loop delays 0 and 1.

The RGPC design is the solution of a convex program (eq. 11-14, :mod:`.youla`); its last digits
depend on the solver's version and on the SIMD kernels numpy picks for the CPU (measured: 1.4e-8
relative on R between numpy's AVX2 dispatch and its baseline). The FMUs must not carry a design that
depends on the machine that built them, so the six default designs are solved once, on purpose
(``orthoglide design --update-builtins``, ``make designs``), and committed as JSON files in
``orthoglide_control/builtin_designs/``: every coefficient as the shortest decimal that reads back to
the same double (at most 17 significant digits: an exact round trip), the settings that made the
design (in ``rst.design``) and their provenance (package versions, CPU dispatch, date).

Everything that needs a default design reads these files (the FMU builds, ``orthoglide design``
without tuning options, the campaigns and the scenarios); nothing re-solves them at build time.
:func:`builtin_design` checks that a file was made from today's defaults
(:func:`orthoglide_control.designs.default_settings`): a default changed in code without
``make designs`` is an error that says so, not a silently stale design.

Loading path (imported inside FMUs): standard library and :mod:`.rst` only.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from .errors import BuiltinDesignError
from .rst import RstController

__all__ = ["BUILTIN_DIR", "FORMAT_VERSION", "builtin_path", "builtin_record", "builtin_design",
           "builtin_record_of", "write_builtin", "BuiltinDesignError"]

#: Folder of the committed design files, ``<controller>_delay<d>.json``.
BUILTIN_DIR = Path(__file__).resolve().parent / "builtin_designs"
#: Version of the file layout (keys ``format_version``, ``controller``, ``loop_delay_steps``,
#: ``rst``, ``provenance``).
FORMAT_VERSION = 1


def builtin_path(controller: str, loop_delay_steps: int, folder: Path | None = None) -> Path:
    """Path of the committed file of one built-in design.

    Parameters
    ----------
    controller : {"ctc", "gpc", "rgpc"}
        Design method.
    loop_delay_steps : {0, 1}
        Extra loop delay of the host [samples].
    folder : pathlib.Path, optional
        Folder of the files (default :data:`BUILTIN_DIR`).
    """
    return Path(folder or BUILTIN_DIR) / f"{controller}_delay{int(loop_delay_steps)}.json"


def builtin_record(controller: str, loop_delay_steps: int = 0, folder: Path | None = None) -> dict:
    """The whole committed record of a built-in design (``rst``, ``provenance``, ...) as a dict.

    Parameters
    ----------
    controller : {"ctc", "gpc", "rgpc"}
        Design method.
    loop_delay_steps : {0, 1}
        Extra loop delay of the host [samples].
    folder : pathlib.Path, optional
        Folder of the files (default :data:`BUILTIN_DIR`).

    Raises
    ------
    BuiltinDesignError
        The file is missing, unreadable, of another format version or of another design.
    """
    path = builtin_path(controller, loop_delay_steps, folder)
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise BuiltinDesignError(f"built-in design {path.name} cannot be read ({exc}); "
                                 f"remake it with `make designs`") from None
    expected = {"format_version": FORMAT_VERSION, "controller": controller,
                "loop_delay_steps": int(loop_delay_steps)}
    found = {key: record.get(key) for key in expected}
    if found != expected:
        raise BuiltinDesignError(f"built-in design {path.name} is {found}, expected {expected}")
    return record


def builtin_design(controller: str, loop_delay_steps: int = 0, folder: Path | None = None) -> RstController:
    """The committed default design of ``controller`` for ``loop_delay_steps``.

    Parameters
    ----------
    controller : {"ctc", "gpc", "rgpc"}
        Design method.
    loop_delay_steps : {0, 1}
        Extra loop delay of the host [samples] (1 for a Jacobi co-simulation master).
    folder : pathlib.Path, optional
        Folder of the files (default :data:`BUILTIN_DIR`).

    Returns
    -------
    RstController
        The polynomials exactly as committed; ``design`` holds the settings that made them.

    Raises
    ------
    BuiltinDesignError
        The file is missing or damaged, or was made from other settings than today's defaults.

    Examples
    --------
    >>> builtin_design("ctc").counts
    (3, 2, 3)
    """
    from .designs import default_settings  # the settings only: no solver is imported

    record = builtin_record(controller, loop_delay_steps, folder)
    rst = RstController.from_dict(record["rst"])
    stale = _stale_settings(rst, default_settings(controller, loop_delay_steps))
    if stale:
        raise BuiltinDesignError(
            f"built-in design {builtin_path(controller, loop_delay_steps, folder).name} was made with "
            f"other settings than today's defaults ({'; '.join(stale)}): run `make designs`")
    return rst


def _plain(value):
    """JSON's view of a setting: tuples as lists, an infinite time as None (as the designs store it)."""
    if isinstance(value, (tuple, list)):
        return [_plain(v) for v in value]
    if isinstance(value, float) and math.isinf(value):
        return None
    return value


def _stale_settings(rst: RstController, defaults: dict) -> list[str]:
    """The settings in which the committed design differs from the defaults, as 'key: a != b'."""
    base = rst.design.get("base", {}).get("design", {})  # RGPC: the GPC it robustifies (N1, N2, Nu, lam)
    recorded = dict(base, **rst.design, Te=rst.Te)
    if "W_num" in recorded:
        recorded["W"] = [recorded["W_num"], recorded["W_den"]]
    out = []
    for key, value in defaults.items():
        want, have = _plain(value), _plain(recorded.get(key))
        if want != have:
            out.append(f"{key}: {have!r} != {want!r}")
    return out


def builtin_record_of(rst: RstController, provenance: dict) -> dict:
    """The file record of a solved default design.

    Parameters
    ----------
    rst : RstController
        A design of :func:`orthoglide_control.designs.design` (its ``design`` names the controller
        and the loop delay).
    provenance : dict
        Where and with what it was solved (package versions, CPU dispatch, date).
    """
    return {"format_version": FORMAT_VERSION, "controller": rst.name,
            "loop_delay_steps": int(rst.design["loop_delay_steps"]), "rst": rst.to_dict(),
            "provenance": provenance}


def write_builtin(record: dict, folder: Path | None = None) -> Path:
    """Write ``record`` (of :func:`builtin_record_of`) to its file and return the path.

    Parameters
    ----------
    record : dict
        The file record.
    folder : pathlib.Path, optional
        Destination folder (default :data:`BUILTIN_DIR`).
    """
    path = builtin_path(record["controller"], record["loop_delay_steps"], folder)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = json.dumps(record, indent=2, allow_nan=False) + "\n"  # floats as repr: exact round trip
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(text, encoding="utf-8")
    tmp.replace(path)  # never a half-written design file
    return path
