"""Work-arounds for two defects of pythonfmu 0.7.0's native loader (``PySlaveInstance.cpp``).

1. On every ``fmi2Instantiate`` its ``findClass`` re-executes the FMU script in the module's
   namespace and then calls ``Py_DECREF`` on that namespace, which it only borrowed
   (``PyModule_GetDict``). Each instantiation thus drops one reference the module still owns: after
   a few instances the dictionary is freed, and the next instance finds garbage (a random
   ``AttributeError`` or a segmentation fault of the host). :func:`hold_script_namespace`, called at
   module level by every FMU script, runs at each of those re-executions and takes exactly the
   reference that the loader drops.
2. When a callback raises, the loader releases the Python instance and releases it again in
   ``fmi2FreeInstance``; hence no callback of ours may raise (see :mod:`fmu_support.slave`).
"""

from __future__ import annotations

import ctypes

__all__ = ["hold_script_namespace"]


def hold_script_namespace(namespace: dict) -> None:
    """Take one extra reference to the FMU script's module namespace (pass ``globals()``)."""
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(namespace))
