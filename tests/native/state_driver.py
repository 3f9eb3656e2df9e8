"""One FMU of any build (pythonfmu, native FMI 2.0, native FMI 3.0) driven through FMPy's own
FMU-state calls, with the deterministic inputs of the state tests (tests/native/twins/test_fmu_state.py)."""

from __future__ import annotations

import math
import shutil
from pathlib import Path
from typing import Mapping

from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Slave

from native_loop import Instance

MODELS = ("OrthoglidePlant", "TrajectoryGenerator", "CtcController", "GpcController", "RgpcController")
BUILDS = ("pythonfmu", "native", "native-fmi3")
H = 2.5e-3  # [s] the communication step (Te)
L0 = 0.31058  # [m] an actuator position near the isotropic pose


def fmu_path(dirs: Mapping[str, Path], build: str, model: str) -> Path:
    return dirs[build] / f"{model}.fmu"


def inputs(model: str, k: int, seed: int = 0) -> dict:
    """The inputs of step k [N, m, m/s]: small, smooth, seed-dependent moves around a rest pose."""
    a = 1.0 + 0.1 * seed
    if model == "OrthoglidePlant":
        return {"force_1": 2.0 * math.sin(a * k), "force_2": 72.594 + 3.0 * math.cos(a * k), "force_3": -1.5}
    if model == "TrajectoryGenerator":
        return {}
    return {**{f"q_ref_preview_{i}": L0 + 2e-4 * math.sin(a * k + i) for i in (1, 2, 3)},
            **{f"q_meas_{i}": L0 + 1e-4 * math.cos(a * k * i) for i in (1, 2, 3)},
            **{f"qd_meas_{i}": 1e-3 * math.sin(a * k - i) for i in (1, 2, 3)}}


class Fmi3Instance:
    """The FMI 3.0 counterpart of native_loop.Instance (the calls the state tests use)."""

    def __init__(self, path: Path, name: str = "instance"):
        self.md = read_model_description(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.unzipped = extract(str(path))
        self.log: list[str] = []
        self.slave = FMU3Slave(guid=self.md.guid, unzipDirectory=self.unzipped,
                               modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)

        def logger(env, status, category, message):
            self.log.append(message.decode("utf-8", "replace"))

        self.slave.instantiate(logMessage=logger)

    def set(self, values: Mapping[str, object]) -> None:
        for name, value in values.items():
            kind = self.types[name]
            if kind == "Float64":
                self.slave.setFloat64([self.vr[name]], [float(value)])
            elif kind == "Int32":
                self.slave.setInt32([self.vr[name]], [int(value)])
            else:
                self.slave.setString([self.vr[name]], [str(value)])

    def get(self, names) -> list[float]:
        return list(self.slave.getFloat64([self.vr[n] for n in names]))

    def initialize(self, parameters: Mapping[str, object] = {}, start_time: float = 0.0) -> None:
        self.set(parameters)
        self.slave.enterInitializationMode(startTime=start_time)
        self.slave.exitInitializationMode()

    def close(self) -> None:
        self.slave.freeInstance()
        shutil.rmtree(self.unzipped, ignore_errors=True)


class Driver:
    """An instance with the state calls of its FMI version under one set of names."""

    def __init__(self, path: Path, name: str = "instance"):
        self.fmi3 = read_model_description(str(path)).fmiVersion.startswith("3")
        self.inst = Fmi3Instance(path, name) if self.fmi3 else Instance(path, name)
        self.md, self.slave, self.log = self.inst.md, self.inst.slave, self.inst.log
        self.model = self.md.coSimulation.modelIdentifier
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]

    def initialize(self, parameters: Mapping[str, object] = {}) -> None:
        self.inst.initialize(parameters)

    def step(self, k: int, seed: int = 0) -> list[float]:
        """Set the inputs of step k, read the outputs, step [k h, (k + 1) h], read them again."""
        self.inst.set(inputs(self.model, k, seed))
        before = self.inst.get(self.outputs)
        self.slave.doStep(k * H, H)
        return before + self.inst.get(self.outputs)

    def get_state(self):
        return self.slave.getFMUState() if self.fmi3 else self.slave.getFMUstate()

    def set_state(self, state) -> None:
        (self.slave.setFMUState if self.fmi3 else self.slave.setFMUstate)(state)

    def free_state(self, state) -> None:
        (self.slave.freeFMUState if self.fmi3 else self.slave.freeFMUstate)(state)

    def save(self) -> bytes:
        state = self.get_state()
        blob = (self.slave.serializeFMUState if self.fmi3 else self.slave.serializeFMUstate)(state)
        self.free_state(state)
        return blob

    def deserialize(self, blob: bytes):
        return (self.slave.deserializeFMUState if self.fmi3 else self.slave.deSerializeFMUstate)(blob)

    def restore(self, blob: bytes) -> None:
        state = self.deserialize(blob)
        self.set_state(state)
        self.free_state(state)

    def close(self) -> None:
        self.inst.close()
