"""Drive one FMU (either flavour) through FMPy with given inputs: the helpers of tests/native."""

from __future__ import annotations

import ctypes
import shutil
from contextlib import contextmanager
from pathlib import Path
from typing import Callable, Iterator, Mapping, Sequence

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

_LIBC = ctypes.CDLL(None)


class Instance:
    """An instantiated FMU2Slave with name-based access and the messages it logged."""

    def __init__(self, path: Path, name: str = "instance"):
        self.path = Path(path)
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.unzipped = extract(str(path))
        self.log: list[str] = []
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.unzipped,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)

        def logger(env, instance, status, category, message):
            self.log.append(message.decode("utf-8", "replace"))

        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(logger)
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(_LIBC.calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(_LIBC.free)
        self._callbacks = callbacks
        self.slave.instantiate(callbacks=callbacks, loggingOn=True)

    def set(self, values: Mapping[str, object]) -> None:
        for name, value in values.items():
            kind = self.types[name]
            if kind == "Real":
                self.slave.setReal([self.vr[name]], [float(value)])
            elif kind == "Integer":
                self.slave.setInteger([self.vr[name]], [int(value)])
            elif kind == "Boolean":
                self.slave.setBoolean([self.vr[name]], [bool(value)])
            else:
                self.slave.setString([self.vr[name]], [str(value)])

    def get(self, names: Sequence[str]) -> list[float]:
        return list(self.slave.getReal([self.vr[n] for n in names]))

    def initialize(self, parameters: Mapping[str, object] = {}, start_time: float = 0.0) -> None:
        self.set(parameters)
        self.slave.setupExperiment(startTime=start_time)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def close(self) -> None:
        try:
            self.slave.terminate()
        except Exception:
            pass
        self.slave.freeInstance()
        shutil.rmtree(self.unzipped, ignore_errors=True)


@contextmanager
def instance(path: Path, name: str = "instance") -> Iterator[Instance]:
    inst = Instance(path, name)
    try:
        yield inst
    finally:
        inst.close()


PLANT_OUTPUTS = tuple(f"{p}_{i}" for p in ("q", "qd", "q_meas", "qd_meas") for i in (1, 2, 3)) + ("x", "y", "z")


def run_plant(path: Path, parameters: Mapping[str, object], forces: Callable[[int], Sequence[float]],
              steps: int, h: float = 2.5e-3) -> list[list[float]]:
    """Outputs of the plant at t = 0, h, ..., steps h under the forces of each step index."""
    rows = []
    with instance(path) as plant:
        plant.initialize(parameters)
        rows.append(plant.get(PLANT_OUTPUTS))
        for k in range(steps):
            plant.set(dict(zip(("force_1", "force_2", "force_3"), forces(k))))
            plant.slave.doStep(currentCommunicationPoint=k * h, communicationStepSize=h)
            rows.append(plant.get(PLANT_OUTPUTS))
    return rows
