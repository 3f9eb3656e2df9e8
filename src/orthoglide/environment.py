"""The locked Python environment: what ``requirements/lock.txt`` pins, and the record of it that a
build (``fmus/manifest.json``) and the references (``references/environment.json``) carry.

``make venv`` installs exactly the lock (``pip install --require-hashes``), so a build or a reference
made in ``.venv`` names the lock's SHA-256 and the versions of :data:`RECORDED`, the packages whose
release can move a number or a byte of an FMU: the FMU machinery (pythonfmu, FMPy), the numerics
that solve and apply the designs (numpy, scipy, python-control, cvxpy and its solver Clarabel) and
zig's C compiler. Any of them installed at another version than the lock's is named under
``off_lock``. ``make upgrade`` prints :func:`moved` between the old lock and the new one.
"""

from __future__ import annotations

import hashlib
import platform
import re
from importlib import metadata
from pathlib import Path

__all__ = ["LOCK_FILE", "RECORDED", "locked_versions", "lock_sha256", "installed_versions", "lock_record",
           "numpy_simd", "moved"]

LOCK_FILE = Path(__file__).resolve().parent.parent.parent / "requirements" / "lock.txt"
#: the packages whose version a build and the references record (the lock pins them all)
RECORDED = ("pythonfmu", "fmpy", "numpy", "scipy", "control", "cvxpy", "clarabel", "ziglang")
_PIN = re.compile(r"^([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;\\]+)", re.MULTILINE)


def _canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def locked_versions(path: Path | str = LOCK_FILE) -> dict[str, str]:
    """Package name (canonical: lower case, ``-``) -> exact version, for every pin of a lock.

    Parameters
    ----------
    path : path
        The lock file (default: ``requirements/lock.txt``).
    """
    return {_canonical(name): version for name, version in _PIN.findall(Path(path).read_text(encoding="utf-8"))}


def lock_sha256(path: Path | str = LOCK_FILE) -> str:
    """SHA-256 (hex) of a lock file, as ``sha256sum`` prints it.

    Parameters
    ----------
    path : path
        The lock file (default: ``requirements/lock.txt``).
    """
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def installed_versions(names: tuple[str, ...] = RECORDED) -> dict[str, str]:
    """Name -> installed version (``not installed`` if absent) of each package, and ``python``.

    Parameters
    ----------
    names : tuple of str
        Distribution names (default: :data:`RECORDED`).
    """
    versions = {"python": platform.python_version()}
    for name in names:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = "not installed"
    return versions


def lock_record(names: tuple[str, ...] = RECORDED, path: Path | str = LOCK_FILE) -> dict:
    """The lock a build or a reference was made with: the file, its SHA-256, and every package of
    ``names`` whose installed version is not the locked one (``{name: {"installed", "locked"}}``;
    empty in ``make venv``'s environment).

    Parameters
    ----------
    names : tuple of str
        Distribution names to compare with the lock (default: :data:`RECORDED`).
    path : path
        The lock file (default: ``requirements/lock.txt``).
    """
    path = Path(path)
    if not path.is_file():
        return {"file": path.name, "sha256": "no lock file", "off_lock": {}}
    locked = locked_versions(path)
    installed = installed_versions(names)
    off = {name: {"installed": installed[name], "locked": locked.get(_canonical(name), "not locked")}
           for name in names if installed[name] != locked.get(_canonical(name))}
    return {"file": f"requirements/{path.name}", "sha256": lock_sha256(path), "off_lock": off}


def numpy_simd() -> dict[str, list[str]]:
    """numpy's SIMD targets on this CPU: the ``baseline`` compiled in, and the ``dispatched`` ones in
    use (those that ``NPY_DISABLE_CPU_FEATURES`` did not turn off and the CPU has)."""
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # numpy < 2
        from numpy.core import _multiarray_umath as umath
    features = umath.__cpu_features__
    return {"baseline": list(umath.__cpu_baseline__),
            "dispatched": [name for name in umath.__cpu_dispatch__ if features.get(name)]}


def moved(old: dict[str, str], new: dict[str, str]) -> list[str]:
    """One line per package whose pin differs between two locks: ``name old -> new``,
    ``name new (added)`` or ``name old (removed)``, sorted by name.

    Parameters
    ----------
    old, new : dict of str to str
        Package name -> version of each lock (:func:`locked_versions`).
    """
    lines = []
    for name in sorted(set(old) | set(new)):
        if name not in new:
            lines.append(f"{name} {old[name]} (removed)")
        elif name not in old:
            lines.append(f"{name} {new[name]} (added)")
        elif old[name] != new[name]:
            lines.append(f"{name} {old[name]} -> {new[name]}")
    return lines
