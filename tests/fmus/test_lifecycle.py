"""FMU lifecycle matrix: many instances per process, re-instantiation, reset, errors, mixed builds."""

import contextlib
import json
import zipfile

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from orchestration import FmuComponent, FmuError

FMUS = ("OrthoglidePlant", "CtcController", "GpcController", "RgpcController", "TrajectoryGenerator")
TE = 2.5e-3
L = 0.31058
HOLD = {"force_2": 72.594}  # gravity compensation of the nominal plant at the isotropic point: g·7.4 kg [N]
CONTROLLER_INPUTS = {**{f"q_ref_preview_{i}": L + 1e-4 for i in (1, 2, 3)},
                     **{f"q_meas_{i}": L for i in (1, 2, 3)}}


@contextlib.contextmanager
def _initialized(folder, model: str, name: str):
    """The FMU ``model`` of ``folder`` instantiated as ``name`` and initialised at t = 0."""
    with FmuComponent(name, folder / f"{model}.fmu") as comp:
        comp.instantiate()
        comp.initialize(0.0)
        yield comp


def _run(comp: FmuComponent, steps: int = 20, parameters=None, initialize=True) -> np.ndarray:
    if initialize:
        comp.set_parameters(parameters or {})
        comp.initialize(0.0)
    outputs = [v for v in comp.names_with("output") if comp.variable(v).type == "Real"]
    out_vr = comp.value_references(outputs)
    inputs = {n: v for n, v in {**HOLD, **CONTROLLER_INPUTS}.items() if n in comp.names_with("input")}
    rows = []
    for k in range(steps):
        for name, value in inputs.items():
            comp.set_value(name, value)
        rows.append(comp.get_real(out_vr))
        comp.do_step(k * TE, TE)
    return np.array(rows)


@pytest.mark.parametrize("name", FMUS)
def test_several_instances_in_one_process(fmu_dir, name):
    comps = [FmuComponent(f"{name.lower()}{i}", fmu_dir / f"{name}.fmu") for i in range(3)]
    try:
        for c in comps:
            c.instantiate()
        runs = [_run(c, parameters={"seed": 7} if name == "OrthoglidePlant" else {}) for c in comps]
    finally:
        for c in comps:
            c.close()
    assert all(np.array_equal(runs[0], r) for r in runs[1:])
    assert np.isfinite(runs[0]).all()


@pytest.mark.parametrize("name", FMUS)
def test_instantiate_free_instantiate(fmu_dir, name):
    results = []
    for _ in range(4):
        with FmuComponent("again", fmu_dir / f"{name}.fmu") as comp:
            comp.instantiate()
            results.append(_run(comp, steps=5))
    assert all(np.array_equal(results[0], r) for r in results[1:])


@pytest.mark.parametrize("name", FMUS)
def test_reset_and_rerun_gives_the_same_result(fmu_dir, name):
    parameters = {"seed": 3} if name == "OrthoglidePlant" else {}
    with FmuComponent("reset", fmu_dir / f"{name}.fmu") as comp:
        comp.instantiate()
        first = _run(comp, parameters=parameters)
        comp.reset()  # pythonfmu re-creates the model: parameters are set again
        second = _run(comp, parameters=parameters)
    assert np.array_equal(first, second)


def test_terminate_and_free_after_an_error_then_start_again(fmu_dir):
    with FmuComponent("falling", fmu_dir / "OrthoglidePlant.fmu") as comp:
        comp.instantiate()
        comp.set_parameters({"force_2": 0.0})  # no holding force: it falls out of the workspace
        comp.initialize(0.0)
        with pytest.raises(FmuError, match="left the workspace"):
            for k in range(400):
                comp.do_step(k * TE, TE)
    with FmuComponent("fresh", fmu_dir / "OrthoglidePlant.fmu") as comp:
        comp.instantiate()
        assert np.isfinite(_run(comp, parameters={"position_noise_variance": 0.0})).all()


@pytest.mark.parametrize("flavour", ["pythonfmu", "native"])
def test_a_failed_initialisation_is_an_error_and_a_reset_runs_again(fmu_dir, native_fmu_dir, flavour):
    """Both flavours: fmi2ExitInitializationMode answers Error with the parameter's message, the
    step after it Error; fmi2Reset and the defaults then give the rows of a fresh instance."""
    fmu = (fmu_dir if flavour == "pythonfmu" else native_fmu_dir) / "OrthoglidePlant.fmu"
    with FmuComponent("plant", fmu) as comp:
        comp.instantiate()
        comp.set_parameters({"platform_mass": -1.0})
        with pytest.raises(FmuError, match=r"(?s)fmi2ExitInitializationMode failed at t = 0 s: the FMU returned "
                                           r"Error \(status 3\).*parameter platform_mass = -1.0 kg is outside"):
            comp.initialize(0.0)
        with pytest.raises(FmuError, match=r"(?s)fmi2DoStep failed at t = .* s: the FMU returned Error \(status 3\)"
                                           r".*cannot step: parameter"):
            comp.do_step(0.0, TE)
        comp.reset()
        again = _run(comp, parameters={"seed": 3})
    with FmuComponent("plant", fmu) as comp:
        comp.instantiate()
        assert np.array_equal(again, _run(comp, parameters={"seed": 3}))


def test_fmus_of_another_build_are_refused(fmu_dir, tmp_path):
    """An FMU whose recorded source hash differs from the packages already loaded in the process."""
    source = fmu_dir / "CtcController.fmu"
    other = tmp_path / "CtcController.fmu"
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(other, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "resources/orthoglide_build.json":
                data = json.dumps({"source_hash": "0" * 64}).encode()
            zout.writestr(item, data)
    with FmuComponent("ours", source) as ours, FmuComponent("theirs", other) as theirs:
        ours.instantiate()
        ours.initialize(0.0)
        theirs.instantiate()
        with pytest.raises(FmuError, match=r"mixed builds: this FMU was built from sources 000000000000"):
            theirs.initialize(0.0)


@pytest.mark.parametrize("flavour", ["pythonfmu", "native"])
def test_a_second_initialisation_is_refused_in_both_flavours(fmu_dir, native_fmu_dir, flavour):
    prefix = "[ERROR] OrthoglidePlant 'plant': "
    with _initialized(fmu_dir if flavour == "pythonfmu" else native_fmu_dir, "OrthoglidePlant", "plant") as comp:
        calls = {"fmi2SetupExperiment": lambda: comp._slave.setupExperiment(None, 0.0),
                 "fmi2EnterInitializationMode": comp._slave.enterInitializationMode,
                 "fmi2ExitInitializationMode": comp._slave.exitInitializationMode}
        for call in calls.values():
            with pytest.raises(FMICallException, match=r"status 3 \(error\)"):
                call()
        assert comp.log[-3:] == [f"{prefix}{name} is not allowed in state Step Mode" for name in calls], comp.log
        assert np.isfinite(_run(comp, steps=3, initialize=False)).all()


@pytest.mark.parametrize("flavour", ["pythonfmu", "native"])
def test_terminate_is_refused_where_the_native_state_machine_refuses_it(fmu_dir, native_fmu_dir, flavour):
    folder = fmu_dir if flavour == "pythonfmu" else native_fmu_dir
    prefix = "[ERROR] OrthoglidePlant 'plant': "
    with FmuComponent("plant", folder / "OrthoglidePlant.fmu") as comp:
        comp.instantiate()
        with pytest.raises(FMICallException, match=r"status 3 \(error\)"):
            comp._slave.terminate()  # before initialisation
        comp.initialize(0.0)
        comp._slave.terminate()
        (q_1,) = comp.value_references(["q_1"])
        assert np.isfinite(comp.get_real([q_1])).all()  # a read is allowed after fmi2Terminate
        for call in (lambda: comp._slave.doStep(0.0, TE, True), comp._slave.terminate,
                     lambda: comp._slave.setReal(comp.value_references(["force_1"]), [0.0])):
            with pytest.raises(FMICallException, match=r"status 3 \(error\)"):
                call()
        assert comp.log[0] == f"{prefix}fmi2Terminate is not allowed in state Instantiated", comp.log
        assert comp.log[-3:] == [f"{prefix}fmi2DoStep is not allowed in state Terminated",
                                 f"{prefix}fmi2Terminate is not allowed in state Terminated",
                                 f"{prefix}fmi2SetReal is not allowed in state Terminated"], comp.log


@pytest.mark.parametrize("flavour", ["pythonfmu", "native"])
def test_a_fixed_parameter_set_after_initialisation_is_an_error_in_both_flavours(fmu_dir, native_fmu_dir, flavour):
    prefix = "[ERROR] OrthoglidePlant 'plant': "
    with _initialized(fmu_dir if flavour == "pythonfmu" else native_fmu_dir, "OrthoglidePlant", "plant") as comp:
        mass, seed = comp.value_references(["platform_mass", "seed"])
        for set_value, vr, value in ((comp._slave.setReal, mass, 9.0), (comp._slave.setInteger, seed, 7)):
            with pytest.raises(FMICallException, match=r"status 3 \(error\)"):
                set_value([vr], [value])
        assert comp.log[-2:] == [
            f"{prefix}fmi2SetReal: platform_mass cannot be set in state Step Mode (a fixed parameter is set before "
            "initialisation)",
            f"{prefix}fmi2SetInteger: seed cannot be set in state Step Mode (a fixed parameter is set before "
            "initialisation)"], comp.log
        assert comp.get_real([mass]) == [3.0]  # not changed
        assert np.isfinite(_run(comp, steps=3, initialize=False)).all()


@pytest.mark.parametrize("flavour", ["pythonfmu", "native"])
def test_setting_an_output_is_an_error_and_the_instance_goes_on(fmu_dir, native_fmu_dir, flavour):
    with _initialized(fmu_dir if flavour == "pythonfmu" else native_fmu_dir, "CtcController", "controller") as comp:
        q_meas_1, force_2 = comp.value_references(["q_meas_1", "force_2"])
        before = comp.get_real([q_meas_1])
        with pytest.raises(FMICallException, match=r"status 3 \(error\)"):  # Error, in both flavours
            comp._slave.setReal([q_meas_1, force_2], [0.25, 1.0])
        assert comp.get_real([q_meas_1]) == before  # all or nothing: the input before the output is not set
        assert "[ERROR] CtcController 'controller': fmi2SetReal: force_2 is an output and cannot be set" in comp.log
        assert np.isfinite(_run(comp, steps=3, initialize=False)).all()


@pytest.mark.parametrize("flavour", ["pythonfmu", "native"])
def test_a_read_of_the_wrong_type_is_an_error_and_the_instance_goes_on(fmu_dir, native_fmu_dir, flavour):
    with _initialized(fmu_dir if flavour == "pythonfmu" else native_fmu_dir, "CtcController", "controller") as comp:
        (force,) = comp.value_references(["force_1"])
        for read in (comp._slave.getInteger, comp._slave.getBoolean, comp._slave.getString):
            with pytest.raises(FMICallException, match=r"status 3 \(error\)"):  # as the native twin
                read([force])
        with pytest.raises(FMICallException, match=r"status 3 \(error\)"):
            comp._slave.getReal([max(comp.model_description.modelVariables, key=lambda v: v.valueReference)
                                 .valueReference + 1])  # no such variable
        if flavour == "pythonfmu":
            assert any("fmi2GetString of ['force_1'] refused: " in m for m in comp.log), comp.log
        assert np.isfinite(_run(comp, steps=3, initialize=False)).all()


def test_an_unexpected_python_exception_stays_fatal(fmu_dir, monkeypatch):
    """Only fmu_support.errors.CallRefused is answered with Error (patch items 8, 10, 11): a bug in a
    callback (here the state check, made to raise a KeyError) is fmi2Fatal, logged with its repr. The
    pythonfmu FMUs run on this process's packages, so the patch reaches them."""
    from fmu_support.state_access import StateAccess

    def bug(self, blob, function="", size=None):
        raise KeyError("a bug")

    monkeypatch.setattr(StateAccess, "check_fmu_state", bug)
    with FmuComponent("controller", fmu_dir / "CtcController.fmu") as comp:
        comp.instantiate()
        with pytest.raises(FMICallException, match=r"status 4 \(fatal\)"):
            comp._slave.deSerializeFMUstate(b"not a state")
        assert any(m.startswith("[FATAL] Fatal py exception encountered: [check_fmu_state]")
                   and "KeyError" in m for m in comp.log), comp.log


def test_outputs_in_initialization_mode_follow_the_parameters(fmu_dir):
    """ecos sets its parameter set after fmi2EnterInitializationMode and then propagates the outputs
    it reads: they must already be the initial values for those parameters."""
    with FmuComponent("plant", fmu_dir / "OrthoglidePlant.fmu") as plant:
        plant.instantiate()
        plant._slave.setupExperiment(startTime=0.0)
        plant._slave.enterInitializationMode()
        plant._initialized = True
        vrs = plant.value_references(["q_1", "x", "q_meas_2"])
        assert plant.get_real(vrs)[:2] == [L, 0.0]  # defaults: the isotropic point
        plant.set_parameters({"initial_x": 0.02, "leg_length_error_1": 1e-4, "seed": 5})
        during = plant.get_real(vrs)
        plant._slave.exitInitializationMode()
        after = plant.get_real(vrs)
    assert during == after and after[1] == 0.02


def test_reused_extraction_is_shared_and_outlives_close(fmu_dir):
    first = FmuComponent("a", fmu_dir / "CtcController.fmu", reuse_extraction=True)
    second = FmuComponent("b", fmu_dir / "CtcController.fmu", reuse_extraction=True)
    try:
        assert first._unzip_dir == second._unzip_dir
        for comp in (first, second):
            comp.instantiate()
            assert np.isfinite(_run(comp, steps=3)).all()
    finally:
        first.close()
        second.close()
    from pathlib import Path

    assert Path(first._unzip_dir, "modelDescription.xml").exists()  # removed at process exit
    plain = FmuComponent("c", fmu_dir / "CtcController.fmu")
    assert plain._unzip_dir != first._unzip_dir
    plain.close()
    assert not Path(plain._unzip_dir).exists()


@pytest.mark.parametrize("name", ("OrthoglidePlant", "GpcController"))
def test_many_instances_leave_nothing_behind(fmu_dir, name):
    """pythonfmu's loader (patched, fmu_support/loader) reads the FMU's script again for every
    instance: what that created is released with the instance, and the resources folder enters
    sys.path once, however many instances a process makes (a campaign makes thousands)."""
    import gc
    import sys

    from orchestration import ComponentPool

    def classes() -> int:
        gc.collect()
        return sum(1 for o in gc.get_objects() if isinstance(o, type) and o.__name__ == name)

    pool = ComponentPool()
    try:
        for k in range(12):
            comp = pool.acquire("twin", fmu_dir / f"{name}.fmu")
            comp.instantiate()
            _run(comp, steps=2)
            pool.give_back(comp)
            if k == 1:
                after_two = classes()
        resources = f"{comp._unzip_dir}/resources"
        assert classes() == after_two  # not one more class hierarchy per instance
        assert sys.path.count(resources) == 1
    finally:
        pool.close()
