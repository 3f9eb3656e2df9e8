"""FMPy's FMU classes with memoized prototypes (orchestration.prototypes): a later library gets
exactly the prototypes FMPy itself derives, for FMI 2 and FMI 3, and runs."""

from __future__ import annotations

import pytest
from fmpy import extract
from fmpy.fmi2 import FMU2Slave
from fmpy.fmi3 import FMU3Slave

from orchestration import FmuComponent
from orchestration.model_descriptions import model_description
from orchestration.prototypes import memoized


def _load(cls, fmu, tmp_path, name):
    md = model_description(fmu)
    return cls(guid=md.guid, unzipDirectory=extract(str(fmu), unzipdir=str(tmp_path / name)),
               modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)


def _prototypes(slave) -> dict:
    return {name: (f.argnames, f.argtypes, f.restype) for name, f in slave._functions.items()}


@pytest.mark.parametrize("version", [2, 3])
def test_later_libraries_get_fmpys_own_prototypes(version, native_fmu_dir, native_fmi3_fmu_dir, tmp_path):
    fmpy_class = FMU2Slave if version == 2 else FMU3Slave
    folder = native_fmu_dir if version == 2 else native_fmi3_fmu_dir
    fast = memoized(fmpy_class)
    assert fast.__name__ == fmpy_class.__name__ and issubclass(fast, fmpy_class)
    reference = _prototypes(_load(fmpy_class, folder / "OrthoglidePlant.fmu", tmp_path, "reference"))
    first = _load(fast, folder / "CtcController.fmu", tmp_path, "first")  # FMPy derives them here
    later = _load(fast, folder / "OrthoglidePlant.fmu", tmp_path, "later")  # and they are reused
    assert fast._prototypes is not None and len(reference) > 30
    assert _prototypes(first) == _prototypes(later) == reference
    assert later._functions["fmi%dDoStep" % version] is not first._functions["fmi%dDoStep" % version]


def test_a_component_runs_on_memoized_prototypes(native_fmu_dir):
    for _ in range(2):  # the second load takes the memoized prototypes
        with FmuComponent("plant", native_fmu_dir / "OrthoglidePlant.fmu") as plant:
            plant.instantiate()
            plant.initialize(0.0)
            plant.do_step(0.0, 2.5e-3)
            assert plant.get_real([plant.variable("q_1").valueReference])[0] != 0.0
