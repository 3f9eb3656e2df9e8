"""Work-arounds for pythonfmu 0.7.0's native loader (``PySlaveInstance.cpp``) that stay in the
FMUs' Python code. The loader's memory errors are fixed in the loader itself: the build compiles it
from pythonfmu's sources with ``fmu_support/loader/pythonfmu-loader.patch``.

1. On every ``fmi2Instantiate`` its ``findClass`` re-executes the FMU script in the module's
   namespace and then calls ``Py_DECREF`` on that namespace, which it only borrowed
   (``PyModule_GetDict``). Each instantiation thus drops one reference the module still owns: after
   a few instances the dictionary is freed, and the next instance finds garbage (a random
   ``AttributeError`` or a segmentation fault of the host). :func:`hold_script_namespace`, called at
   module level by every FMU script, runs at each of those re-executions and takes exactly the
   reference that the loader drops. The patch leaves this release alone on purpose: the scripts
   balance it, and so does every pythonfmu FMU built against the stock loader.
2. When a callback raised, the stock loader released the Python instance and released it again in
   ``fmi2FreeInstance``. The patched loader releases it once, but a raise is still fmi2Fatal
   unless it is a :class:`~fmu_support.errors.CallRefused` (a refused read, a failed
   initialisation and what the native twin refuses after it: fmi2Error); hence no callback of
   ours raises anything else (see :mod:`fmu_support.slave`).
"""

from __future__ import annotations

import ctypes

__all__ = ["hold_script_namespace"]


def hold_script_namespace(namespace: dict) -> None:
    """Take one extra reference to the FMU script's module namespace (pass ``globals()``)."""
    ctypes.pythonapi.Py_IncRef(ctypes.py_object(namespace))
