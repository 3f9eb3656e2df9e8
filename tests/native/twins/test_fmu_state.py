"""The FMU state of every FMU (docs/fmu-state.md) through FMPy's own state calls, in the three
builds of each model (pythonfmu, native FMI 2.0, native FMI 3.0): the same bytes from all three,
a state restored in a fresh instance (with no setup or initialisation, as fmusim's
--initial-fmu-state-file) or rolled back on the same instance continues bit for bit as the
uninterrupted run, a state moves between the builds, and every kind of bad blob is refused with
the instance going on unchanged."""

from __future__ import annotations

import struct
import zlib

import pytest
from fmpy.fmi1 import FMICallException
from hypothesis import HealthCheck, given, settings, strategies as st

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from fmu_support.state_format import HEADER_SIZE, MAX_STATE_SIZE
from state_driver import BUILDS, MODELS, Driver, fmu_path, inputs

STEPS = 8  # communication steps of each run
SAVE = 3  # the step after which the state is saved


@pytest.fixture(scope="module")
def dirs(fmu_dir, native_fmu_dir, native_fmi3_fmu_dir):
    return {"pythonfmu": fmu_dir, "native": native_fmu_dir, "native-fmi3": native_fmi3_fmu_dir}


def _run(path, steps=STEPS, save_at=None, seed=0):
    """Rows of an initialised run (outputs before and after each step), and the blob saved after
    step `save_at` (0: right after initialisation)."""
    drv = Driver(path)
    try:
        drv.initialize()
        rows, blob = [], drv.save() if save_at == 0 else None
        for k in range(steps):
            rows.append(drv.step(k, seed))
            if save_at == k + 1:
                blob = drv.save()
        return rows, blob
    finally:
        drv.close()


def _continue(path, blob, start, steps=STEPS, seed=0, initialize=False):
    """Rows of a fresh instance that takes `blob` (after initialising it first, or right after
    instantiation) and steps from step `start` on."""
    drv = Driver(path, "restored")
    try:
        if initialize:
            drv.initialize()
            drv.step(0, seed + 1)  # somewhere else: the state replaces all of it
        drv.restore(blob)
        return [drv.step(k, seed) for k in range(start, steps)]
    finally:
        drv.close()


@pytest.mark.parametrize("build", BUILDS)
def test_every_fmu_declares_both_flags(dirs, build):
    from fmpy import read_model_description

    for model in MODELS:
        cs = read_model_description(str(fmu_path(dirs, build, model))).coSimulation
        assert cs.canGetAndSetFMUstate and cs.canSerializeFMUstate, (build, model)


@pytest.mark.parametrize("model", MODELS)
def test_all_builds_write_the_same_bytes_and_restore_each_other(dirs, model):
    runs = {b: _run(fmu_path(dirs, b, model), save_at=SAVE) for b in BUILDS}
    rows, blob = runs["native"]
    assert len(blob) > HEADER_SIZE
    for build, (other_rows, other_blob) in runs.items():
        assert other_rows == rows, build  # the twins agree bit for bit (tests/native/twins)
        assert other_blob == blob, build  # and so do their states, byte for byte
    # a native state into the pythonfmu twin, a pythonfmu one into the FMI 3.0 build, an FMI 3.0
    # one into the FMI 2.0 build: each continues as the uninterrupted run
    for source, target in (("native", "pythonfmu"), ("pythonfmu", "native-fmi3"), ("native-fmi3", "native")):
        assert _continue(fmu_path(dirs, target, model), runs[source][1], SAVE) == rows[SAVE:], (source, target)


@pytest.mark.parametrize("build", ["native", "native-fmi3"])
@pytest.mark.parametrize("model", MODELS)
def test_restore_after_initialisation_and_roll_back(dirs, build, model):
    path = fmu_path(dirs, build, model)
    rows, blob = _run(path, save_at=SAVE)
    assert _continue(path, blob, SAVE, initialize=True) == rows[SAVE:]
    drv = Driver(path)
    try:  # roll back on the same instance, with the in-memory state (no serialization)
        drv.initialize()
        for k in range(SAVE):
            drv.step(k)
        state = drv.get_state()
        first = [drv.step(k) for k in range(SAVE, STEPS)]
        drv.set_state(state)
        again = [drv.step(k) for k in range(SAVE, STEPS)]
        drv.set_state(state)  # a state stays valid after it was set
        third = [drv.step(k) for k in range(SAVE, STEPS)]
        drv.free_state(state)
        assert first == again == third == rows[SAVE:]
    finally:
        drv.close()


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(model=st.sampled_from(MODELS), source=st.sampled_from(BUILDS), target=st.sampled_from(BUILDS),
       save_at=st.integers(0, 6), seed=st.integers(0, 50))
def test_any_save_point_any_inputs_any_builds(dirs, model, source, target, save_at, seed):
    rows, blob = _run(fmu_path(dirs, source, model), steps=7, save_at=save_at, seed=seed)
    assert _continue(fmu_path(dirs, target, model), blob, save_at, steps=7, seed=seed) == rows[save_at:]


def _sealed(body: bytes, version: int = 1) -> bytes:
    """A blob of `body` (what follows the header) with a right size and checksum."""
    return b"OGFMUSTA" + struct.pack("<III", version, HEADER_SIZE + len(body), zlib.crc32(body)) + body


def _bad_blobs(good: bytes, other_model: bytes) -> dict[str, tuple[bytes, str]]:
    body = good[HEADER_SIZE:]
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0x10
    name_length = struct.unpack("<I", body[:4])[0]
    token_at = 4 + name_length + 4  # the first byte of the state token
    token = bytearray(body)
    token[token_at] = ord("0") if token[token_at] != ord("0") else ord("1")
    return {
        "empty": (b"", "the serialized state has 0 bytes, fewer than its 20-byte header"),
        "truncated": (good[:-5], f"the header gives {len(good)} bytes, but the serialized state has {len(good) - 5}"),
        "corrupted": (bytes(flipped), "checksum mismatch (CRC-32 0x"),
        "magic": (b"XX" + good[2:], 'not an orthoglide FMU state (its first 8 bytes are not "OGFMUSTA")'),
        "version": (good[:8] + struct.pack("<I", 2) + good[12:], "state format version 2, this FMU reads version 1"),
        "other model": (other_model, "a state of RgpcController, not of GpcController"),
        "other build": (_sealed(bytes(token)), "a state of another build of GpcController (state token"),
        "payload cut": (_sealed(body[:-9]), "malformed payload: it ends inside "),
        "payload extra": (_sealed(body + b"\0"), "malformed payload: 1 bytes after its end"),
    }


@pytest.mark.parametrize("build", BUILDS)
def test_bad_blobs_are_refused_and_the_instance_goes_on(dirs, build):
    path = fmu_path(dirs, build, "GpcController")
    rows, good = _run(path, save_at=SAVE)
    _, other = _run(fmu_path(dirs, build, "RgpcController"), save_at=SAVE)
    drv = Driver(path)
    try:
        drv.initialize()
        for k in range(SAVE):
            drv.step(k)
        for kind, (blob, message) in _bad_blobs(good, other).items():
            before = len(drv.log)
            with pytest.raises(FMICallException, match=r"status 3 \(error\)"):
                drv.deserialize(blob)
            assert any(message in line for line in drv.log[before:]), (kind, drv.log[before:])
        # a size beyond the largest state is refused by the size alone, its bytes never read
        before = len(drv.log)
        function = drv.slave.fmi3DeserializeFMUState if drv.fmi3 else drv.slave.fmi2DeSerializeFMUstate
        import ctypes

        handle = ctypes.c_void_p()
        with pytest.raises(FMICallException, match=r"status 3 \(error\)"):
            function(drv.slave.component, ctypes.cast(ctypes.create_string_buffer(HEADER_SIZE),
                                                      ctypes.POINTER(ctypes.c_uint8 if drv.fmi3 else ctypes.c_char)),
                     MAX_STATE_SIZE + 1, ctypes.byref(handle))
        assert any(f"the serialized state has {MAX_STATE_SIZE + 1} bytes, more than the {MAX_STATE_SIZE} accepted"
                   in line for line in drv.log[before:]), drv.log[before:]
        assert [drv.step(k) for k in range(SAVE, STEPS)] == rows[SAVE:]  # unchanged, and it goes on
    finally:
        drv.close()


def test_the_builds_refuse_with_the_same_messages(dirs):
    """The three builds log the same reason for each bad blob (only the FMI function's name differs)."""
    reasons = {}
    good = _run(fmu_path(dirs, "native", "GpcController"), save_at=1)[1]
    other = _run(fmu_path(dirs, "native", "RgpcController"), save_at=1)[1]
    for build in BUILDS:
        drv = Driver(fmu_path(dirs, build, "GpcController"))
        try:
            found = []
            for blob, _ in _bad_blobs(good, other).values():
                before = len(drv.log)
                with pytest.raises(FMICallException):
                    drv.deserialize(blob)
                line = next(line for line in drv.log[before:] if "DeSerializeFMUstate" in line
                            or "DeserializeFMUState" in line)
                found.append(line.split("MUstate: ", 1)[-1].split("MUState: ", 1)[-1])
            reasons[build] = found
        finally:
            drv.close()
    assert reasons["pythonfmu"] == reasons["native"] == reasons["native-fmi3"], reasons


@pytest.mark.parametrize("build", BUILDS)
def test_a_state_whose_model_cannot_be_built_is_refused_and_the_instance_is_kept(dirs, build, tmp_path):
    """A controller whose design file is gone where the state is set: refused, the instance as before."""
    import json
    import zipfile

    with zipfile.ZipFile(fmu_path(dirs, "pythonfmu", "GpcController")) as fmu:
        design = json.loads(fmu.read("resources/rst_designs/gpc_delay0.json"))
    design_file = tmp_path / "gpc.json"
    design_file.write_text(json.dumps(design))
    path = fmu_path(dirs, build, "GpcController")
    source = Driver(path)
    try:
        source.initialize({"rst_file": str(design_file)})
        source.step(0)
        blob = source.save()
    finally:
        source.close()
    rows, _ = _run(path)
    design_file.unlink()
    drv = Driver(path)
    try:
        drv.initialize()
        for k in range(SAVE):
            drv.step(k)
        before = len(drv.log)
        with pytest.raises(FMICallException, match=r"status 3 \(error\)"):
            drv.restore(blob)
        assert any("the model cannot be built from the state's parameters" in line and "is not a file" in line
                   for line in drv.log[before:]), drv.log[before:]
        assert [drv.step(k) for k in range(SAVE, STEPS)] == rows[SAVE:]
    finally:
        drv.close()


@pytest.mark.parametrize("model", ["OrthoglidePlant", "GpcController"])
def test_states_before_and_during_initialisation_restore_in_every_build(dirs, model):
    """A state saved after parameters were set (Instantiated) or in Initialization Mode (an input set
    there too) restores in a fresh instance of each build, which then initialises and steps as the
    original."""
    parameter = {"OrthoglidePlant": {"seed": 7, "load_mass": 1.0}, "GpcController": {"force_limit": 300.0}}[model]
    rows, blobs = {}, {}
    for build in BUILDS:
        drv = Driver(fmu_path(dirs, build, model))
        try:
            drv.inst.set(parameter)
            blobs[build, "Instantiated"] = drv.save()
            drv.slave.enterInitializationMode() if drv.fmi3 else (drv.slave.setupExperiment(startTime=0.0),
                                                                   drv.slave.enterInitializationMode())
            drv.inst.set(inputs(model, 0))
            blobs[build, "Initialization Mode"] = drv.save()
            drv.slave.exitInitializationMode()
            rows[build] = [drv.step(k) for k in range(4)]
        finally:
            drv.close()
    assert rows["pythonfmu"] == rows["native"] == rows["native-fmi3"]
    for phase in ("Instantiated", "Initialization Mode"):
        assert blobs["pythonfmu", phase] == blobs["native", phase] == blobs["native-fmi3", phase], phase
        for build in BUILDS:
            drv = Driver(fmu_path(dirs, build, model), "restored")
            try:
                drv.restore(blobs["native", phase])
                if phase == "Instantiated":
                    drv.slave.enterInitializationMode() if drv.fmi3 else (drv.slave.setupExperiment(startTime=0.0),
                                                                           drv.slave.enterInitializationMode())
                    drv.inst.set(inputs(model, 0))
                drv.slave.exitInitializationMode()
                assert [drv.step(k) for k in range(4)] == rows[build], (phase, build)
            finally:
                drv.close()


def test_the_declared_layouts_match_the_code():
    """The capacities of the variable-length fields are the native arrays' (rst.h), each layout's
    feedthrough is its FMU class's."""
    import re

    from fmu_support.controller_slave import ControllerSlave
    from fmu_support.state_format import CAPACITIES, LAYOUTS
    from native_fmus.models import NATIVE_ROOT

    header = (NATIVE_ROOT / "controller" / "rst.h").read_text()
    defines = dict(re.findall(r"#define (RST_MAX_\w+) (\d+)", header))
    assert CAPACITIES == {"RST_MAX_COEFFS": int(defines["RST_MAX_COEFFS"]),
                          "RST_MAX_REF": int(defines["RST_MAX_PREVIEW"]) + int(defines["RST_MAX_COEFFS"])}
    assert LAYOUTS["controller"].feedthrough is ControllerSlave.FEEDTHROUGH is True
    assert not LAYOUTS["plant"].feedthrough and not LAYOUTS["trajectory"].feedthrough
