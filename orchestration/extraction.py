"""Where and how an FMU is unzipped for :class:`~orchestration.component.FmuComponent`: only what
running it needs, into memory when the machine has a usable memory file system, once per file
version and process when it is reused, and the folders that killed processes left behind removed.
"""

from __future__ import annotations

import atexit
import multiprocessing.util
import os
import shutil
import sys
import tempfile
from pathlib import Path

import fmpy
from fmpy import extract as fmpy_extract

__all__ = ["extract", "remove", "unzip_root"]

_extracted: dict[tuple, str] = {}  # (file, size, mtime) -> folder, for reuse_extraction


def _remove_extracted() -> None:
    for folder in _extracted.values():
        shutil.rmtree(folder, ignore_errors=True)
    _extracted.clear()


atexit.register(_remove_extracted)
# worker processes of a multiprocessing pool end with os._exit, which skips atexit: multiprocessing
# runs its own finalizers there (util._exit_function)
multiprocessing.util.Finalize(None, _remove_extracted, exitpriority=10)


#: Binary folders of this platform (FMI 2 and FMI 3 names): those of other platforms are not unzipped
_PLATFORM_BINARIES = (f"binaries/{fmpy.platform}/", f"binaries/{fmpy.platform_tuple}/")


def _needed_to_run(name: str) -> bool:
    """What an importer needs to run an FMU here: its modelDescription, this platform's binary and
    its resources. sources/, documentation/ and other platforms' binaries are left in the archive
    (a native FMU carries about 0.5 MB of them; unzipping and removing them was most of a short run)."""
    return name == "modelDescription.xml" or name.startswith(("resources/", *_PLATFORM_BINARIES))


def unzip_root() -> str | None:
    """Folder to unzip FMUs into: ``$ORTHOGLIDE_UNZIP_DIR`` if set; the system's temporary folder
    (None) if ``$TMPDIR`` is set, since the user chose it; else ``/dev/shm`` where it is a writable
    memory file system that allows executing (a binary is loaded from there); else None. Creating
    and removing the few folders of an extraction cost about 5 ms each on this VM's disk and 0.04 ms
    in memory: most of a short native run."""
    chosen = os.environ.get("ORTHOGLIDE_UNZIP_DIR")
    if chosen:
        return chosen
    if os.environ.get("TMPDIR"):
        return None
    shm = "/dev/shm"
    try:
        flags = os.statvfs(shm).f_flag
    except OSError:
        return None
    return shm if not flags & (os.ST_NOEXEC | os.ST_RDONLY) and os.access(shm, os.W_OK | os.X_OK) else None


_PREFIX = "orthoglide-fmu-"  # extraction folders: orthoglide-fmu-<pid>-<random>
_swept: set[str] = set()  # roots already swept by this process


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's live process
        return True
    return True


def _sweep(root: str) -> None:
    """Remove the extraction folders that processes which no longer exist left in ``root`` (a
    killed worker's; an ordinary exit removes its own), once per root and process."""
    if root in _swept:
        return
    _swept.add(root)
    try:
        names = os.listdir(root)
    except OSError:
        return
    for name in names:
        pid = name[len(_PREFIX):].split("-", 1)[0] if name.startswith(_PREFIX) else ""
        if pid.isdigit() and int(pid) != os.getpid() and not _alive(int(pid)):
            shutil.rmtree(os.path.join(root, name), ignore_errors=True)


def _forget_resources(unzip_dir: str) -> None:
    """Take the FMU's ``resources/`` out of ``sys.path`` before its folder goes: pythonfmu's loader
    put it first there, so that its script imports its bundled packages, and a later import of the
    same name in this process would otherwise be looked for in a removed folder."""
    resources = os.path.join(unzip_dir, "resources")
    sys.path[:] = [entry for entry in sys.path if entry != resources]


def _unzip(path: Path, root: str | None) -> str:
    root = root or tempfile.gettempdir()
    _sweep(root)
    folder = tempfile.mkdtemp(prefix=f"{_PREFIX}{os.getpid()}-", dir=root)
    return fmpy_extract(str(path), unzipdir=folder, include=_needed_to_run)


def extract(path: Path, reuse: bool) -> str:
    """Unzip the FMU; with ``reuse`` once per file version and process (removed at exit).

    A single use goes to :func:`unzip_root` (removed when the component closes); a reused copy to
    the system's temporary folder, since a worker that is killed leaves it behind and memory is not
    the place for that.

    Parameters
    ----------
    path : pathlib.Path
        The ``.fmu`` file.
    reuse : bool
        Share one copy per file version in this process.
    """
    if not reuse:
        return _unzip(path, unzip_root())
    stat = path.stat()
    key = (str(path.resolve()), stat.st_size, stat.st_mtime_ns)
    if key not in _extracted:
        _extracted[key] = _unzip(path, None)
    return _extracted[key]


def remove(unzip_dir: str) -> None:
    """Remove a single-use extraction (:func:`extract` without ``reuse``) and its ``resources/``
    entry in ``sys.path`` (:func:`_forget_resources`); never raises.

    Parameters
    ----------
    unzip_dir : str
        Folder returned by :func:`extract`.
    """
    _forget_resources(unzip_dir)
    shutil.rmtree(unzip_dir, ignore_errors=True)
