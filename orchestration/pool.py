"""Loaded FMUs kept between the runs of one process: a campaign runs the same few FMUs thousands
of times, and loading one through FMPy costs more than a whole native closed loop.

Measured here (``bench/run.py``'s Monte Carlo task, native FMUs): loading is about 3 ms per FMU and
run, most of it FMPy's ``_loadFunctions`` (it builds an ``inspect.signature`` per FMI function),
against about 6 ms for the 1.76 s closed loop of three FMUs. A :class:`ComponentPool` loads each
FMU once and, between runs, frees only its *instance*: the next run instantiates it afresh from the
library that stays loaded, so no state survives from one run to the next (the FMU starts from its
modelDescription's start values, as after a first load).
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

from .component import FmuComponent

__all__ = ["ComponentPool"]


class ComponentPool:
    """Idle loaded FMUs by (instance name, FMU file version), handed to one run at a time.

    A component taken with :meth:`acquire` belongs to the caller until :meth:`give_back`; the pool is
    safe to share between threads. :meth:`close` frees the libraries (also at process exit, when the
    extracted files are removed).

    Examples
    --------
    >>> pool = ComponentPool()
    >>> pool.idle_count()
    0
    """

    def __init__(self):
        self._idle: dict[tuple, list[FmuComponent]] = {}
        self._keys: dict[int, tuple] = {}  # id(component) -> the file version it was loaded from
        self._lock = threading.Lock()

    @staticmethod
    def _key(name: str, path: str | Path) -> tuple:
        stat = os.stat(path)  # a rebuilt FMU (new size or mtime) is loaded afresh
        # the file's identity (device, inode), not a resolved path: resolving costs a system call per
        # path component, and two names of one file are one FMU
        return name, stat.st_dev, stat.st_ino, stat.st_size, stat.st_mtime_ns

    def acquire(self, name: str, path: str | Path) -> FmuComponent:
        """A loaded, not instantiated component of the FMU at ``path`` named ``name``.

        Parameters
        ----------
        name : str
            Instance name.
        path : str or pathlib.Path
            The ``.fmu`` file.
        """
        if not Path(path).is_file():
            return FmuComponent(name, path, reuse_extraction=True)  # raises the FmuError that names it
        key = self._key(name, path)
        with self._lock:
            idle = self._idle.get(key)
            component = idle.pop() if idle else None
        if component is None:
            component = FmuComponent(name, path, reuse_extraction=True)
            self._keys[id(component)] = key
        component.log.clear()
        component.time = None
        return component

    def give_back(self, component: FmuComponent, reusable: bool = True) -> None:
        """End ``component``'s run: free its instance and keep it for the next run, or, if not
        ``reusable`` (its run failed, or its file changed), close it.

        Parameters
        ----------
        component : FmuComponent
            A component of :meth:`acquire`.
        reusable : bool
            Keep it for a later :meth:`acquire` (False after a failure: it is closed).
        """
        key = self._keys.get(id(component))
        try:
            unchanged = key is not None and self._key(component.name, component.path) == key
        except OSError:  # the file is gone
            unchanged = False
        if not reusable or not unchanged:
            self._keys.pop(id(component), None)
            component.close()
            return
        component.release()
        with self._lock:
            self._idle.setdefault(key, []).append(component)

    def idle_components(self) -> list[FmuComponent]:
        """The loaded components waiting for a run (not instantiated)."""
        with self._lock:
            return [c for components in self._idle.values() for c in components]

    def idle_count(self) -> int:
        """Number of loaded components waiting for a run."""
        return len(self.idle_components())

    def close(self) -> None:
        """Free every idle component's library."""
        with self._lock:
            idle, self._idle = self._idle, {}
        for components in idle.values():
            for component in components:
                self._keys.pop(id(component), None)
                component.close()
