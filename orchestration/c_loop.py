"""The master's loop in C: the same plan, the same FMI calls in the same order, without a Python
call per FMI call (FMI 2.0 and FMI 3.0 co-simulation FMUs).

:class:`~orchestration.master.Master` builds the exchange of a communication point as a list of
operations (read outputs into cache slots, set inputs from them) and runs it, step after step, in
Python (its ``_loop``). For native FMUs that loop is most of a run: about 13 µs per step of three
FMUs here, against a few µs for the FMUs' own arithmetic. ``c/plan_loop.c`` executes the same plan
over the instances through their function pointers; the values are those of the Python loop
to the bit (tests/orchestration/test_c_loop.py). It is compiled once into the user's cache
(``$XDG_CACHE_HOME/orthoglide-fmi``, or ``~/.cache``) with the system C compiler; without one
the master keeps its Python loop.

The loop runs in chunks of steps, so that progress is reported and Ctrl-C is seen between chunks.
"""

from __future__ import annotations

import functools
import hashlib
import os
import shutil
import subprocess
import tempfile
from ctypes import CDLL, POINTER, Structure, c_double, c_int, c_uint, c_void_p, cast
from pathlib import Path
from typing import Sequence

from .component import FmuError

__all__ = ["c_loop_library", "CLoop", "MAX_VALUES"]

SOURCE = Path(__file__).parent / "c" / "plan_loop.c"
FLAGS = ("-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-shared", "-fPIC")  # the C loop's compile
MAX_VALUES = 256  # values of one operation (MAX_VALUES in plan_loop.c)
_KINDS = {"read": 0, "write": 1}
_STEP_FAILED, _TERMINATED = 2, 3  # plan_result.failed_kind of a failed do-step, of an FMI 3 terminate request
CHUNK_STEPS = 2000  # steps per C call without a progress display: Ctrl-C is seen within ~10 ms


class _Op(Structure):
    _fields_ = [("kind", c_int), ("fmi_major", c_int), ("function", c_void_p), ("instance", c_void_p), ("count", c_int),
                ("vrs", POINTER(c_uint)), ("slots", POINTER(c_int))]


class _Result(Structure):
    _fields_ = [("rows", c_int), ("failed_kind", c_int), ("failed_index", c_int), ("status", c_int),
                ("step", c_int)]


def _cache_dir() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "orthoglide-fmi"


@functools.lru_cache(maxsize=1)
def c_loop_library() -> tuple[CDLL | None, str]:
    """(the compiled plan loop, '') or (None, why not); compiled once per source version."""
    digest = hashlib.sha256(SOURCE.read_bytes() + " ".join(FLAGS).encode()).hexdigest()[:16]
    target = _cache_dir() / f"plan_loop-{digest}.so"
    if not target.is_file():
        cc = next((c for c in (os.environ.get("CC"), "cc", "gcc") if c and shutil.which(c)), None)
        if cc is None:
            return None, "no C compiler (cc, gcc or $CC) to build the master's C loop"
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryDirectory(dir=target.parent) as tmp:  # then renamed: workers race
                partial = Path(tmp) / target.name
                done = subprocess.run([cc, *FLAGS, "-o", str(partial), str(SOURCE)], capture_output=True, text=True,
                                      timeout=120)
                if done.returncode != 0:
                    return None, f"{cc} could not build {SOURCE.name}: {done.stderr.strip()[-300:]}"
                os.replace(partial, target)
        except (OSError, subprocess.SubprocessError) as err:
            return None, f"cannot build the master's C loop: {err}"
    library = CDLL(str(target))
    library.plan_run.restype = c_int
    library.plan_run.argtypes = [POINTER(_Op), c_int, POINTER(_Op), c_int, POINTER(c_int), POINTER(c_void_p),
                                 POINTER(c_void_p), c_int,
                                 POINTER(c_double), c_int, c_void_p, c_double, c_double, c_int, c_int, c_int,
                                 c_int, POINTER(_Result)]
    return library, ""


def _address(function) -> int:
    return cast(function, c_void_p).value


class CLoop:
    """One run's plan as C structures over instantiated FMI 2.0 and 3.0 components.

    ``first`` and ``plan`` are the operations ``(kind, component, value references, cache slots)``
    of the first and of every later communication point; ``components`` the step order.

    Parameters
    ----------
    library : ctypes.CDLL
        The compiled loop (``c/plan_loop.c``).
    first, plan : sequence of tuple
        Operations of the first and of every later communication point.
    components : sequence of FmuComponent
        The instantiated components, in step order.
    width : int
        Number of cached output values (slots).
    """

    def __init__(self, library: CDLL, first: Sequence[tuple], plan: Sequence[tuple], components: Sequence, width: int):
        self.library, self.components, self.width = library, list(components), width
        self._keep: list = []  # the arrays the structures point to
        self.first, self.n_first = self._ops(first)
        self.plan, self.n_plan = (self.first, self.n_first) if plan is first else self._ops(plan)
        self._operations = (list(first), list(plan))  # to name the failed call
        functions = [c._raw(c._calls["do_step"]) for c in self.components]
        self.step_versions = (c_int * len(functions))(*[c.fmi_major for c in self.components])
        self.step_functions = (c_void_p * len(functions))(*[_address(f) for f, _ in functions])
        self.instances = (c_void_p * len(functions))(*[instance for _, instance in functions])
        self.cache = (c_double * max(1, width))()
        self.result = _Result()

    def _ops(self, operations):
        ops = (_Op * max(1, len(operations)))()
        for op, (kind, component, vrs, slots) in zip(ops, operations):
            function, instance = component._raw(component._calls["get_real" if kind == "read" else "set_real"])
            vr_array, slot_array = (c_uint * len(vrs))(*vrs), (c_int * len(slots))(*slots)
            self._keep += [vr_array, slot_array]
            op.kind, op.fmi_major, op.function = _KINDS[kind], component.fmi_major, _address(function)
            op.instance, op.count = instance, len(vrs)
            op.vrs, op.slots = vr_array, slot_array
        return ops, len(operations)

    def run(self, rows, t0: float, h: float, k_from: int, k_to: int, steps: int, row_step: int = 0) -> int:
        """Steps ``k_from``..``k_to`` into ``rows`` (a C-contiguous float64 array of steps - row_step + 1
        rows, row 0 at step ``row_step``); returns the rows recorded. Raises the FmuError of the failed
        call, as the Python loop does.

        Parameters
        ----------
        rows : numpy.ndarray
            Result rows to fill [per column], shape (steps - row_step + 1, columns), C-contiguous float64.
        t0 : float
            Start time [s].
        h : float
            Communication step [s].
        k_from, k_to : int
            First and last step index.
        steps : int
            Number of steps of the whole run.
        row_step : int
            Step index of ``rows[0]`` (0, or the step a run continued from a checkpoint starts at).
        """
        status = self.library.plan_run(self.first, self.n_first, self.plan, self.n_plan, self.step_versions,
                                       self.step_functions, self.instances, len(self.components), self.cache, self.width,
                                       rows.ctypes.data, t0, h, k_from, k_to, steps, row_step, self.result)
        if status:
            self._raise(t0, h)
        return self.result.rows

    def _raise(self, t0: float, h: float) -> None:
        r = self.result
        t = t0 + r.step * h
        for component in self.components:
            component.time = t
        if r.failed_kind in (_STEP_FAILED, _TERMINATED):
            component = self.components[r.failed_index]
            call = component._calls["do_step"]
            if r.failed_kind == _TERMINATED:  # as the Python loop's FMI 3 stepper says it
                raise FmuError(component.name, call, t, "the FMU set terminateSimulation", component.log)
        else:
            operations = self._operations[0 if r.step == 0 else 1]
            kind, component, _, _ = operations[r.failed_index]
            call = component._calls["get_real" if kind == "read" else "set_real"]
        component._status(call, r.status)
