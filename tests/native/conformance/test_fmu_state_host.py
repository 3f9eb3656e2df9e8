"""The FMU state from a C host (hosts/state_host.c, FMI 3.0), host and FMU built with
-fsanitize=address,undefined: a state saved and serialized after a step, deserialized into a fresh
instance, right after instantiation (fmusim's --initial-fmu-state-file sequence) or after an
initialisation and a step of its own, continues bit for bit as the uninterrupted run, and so does
an in-memory state set back into its own instance (roll-back) or into another one; the bad-input
suite of the state (empty, header only, truncated, corrupted, another format version, other magic
bytes, another model's state, a size of 1 GiB over a small buffer, a NULL state, a short array) is
refused with fmi3Error and a logged message, with no sanitizer report, and the instance then goes
on as if nothing had happened."""

from __future__ import annotations

import subprocess

import pytest
from fmpy import read_model_description

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus.compiler import find_c_compiler
from native_helpers import HOSTS, SANITIZE, compile_host, host_rows, run_host, unzip

STEPS, SAVE = 8, 3
BAD = ("empty", "header_only", "truncated", "corrupted", "version", "magic", "other_model", "huge", "set_null",
       "size_null", "serialize_short")
# inputs held over the run and outputs printed, by model
IO = {
    "OrthoglidePlant": ({"force_1": 1.5, "force_2": 75.0, "force_3": -2.0}, ("q_1", "q_meas_1", "qd_2", "x", "y")),
    "TrajectoryGenerator": ({}, ("q_ref_1", "q_ref_preview_2", "x_ref")),
    "RgpcController": ({"q_ref_preview_1": 0.3107, "q_meas_1": 0.3105, "qd_meas_1": 0.01, "q_meas_2": 0.3106},
                       ("force_1", "force_2", "force_3")),
}


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    return compile_host(HOSTS / "state_host.c", tmp_path_factory.mktemp("state_host") / "state_host", SANITIZE)


def _sanitized(native_fmi3_fmu_dir, model, folder):
    """(library, token, resource path, {name: value reference}) of the model built with the sanitizers."""
    unzipped = unzip(native_fmi3_fmu_dir / f"{model}.fmu", folder)
    sources = unzipped / "sources"
    library = unzipped / f"{model}_asan.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-O1", "-fPIC",
                    "-shared", *SANITIZE, "-I.", "-o", str(library), *sorted(p.name for p in sources.glob("*.c")),
                    "-lm"], cwd=sources, check=True, capture_output=True, text=True)
    md = read_model_description(str(unzipped))
    return library, md.instantiationToken, f"{unzipped / 'resources'}/", {v.name: v.valueReference
                                                                          for v in md.modelVariables}


def _io(model, vrs):
    inputs, outputs = IO[model]
    return [f"i:{vrs[n]}={v!r}" for n, v in inputs.items()] + [f"o:{vrs[n]}" for n in outputs]


def _ok(result):
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    assert "runtime error" not in result.stderr and "AddressSanitizer" not in result.stderr, result.stderr[-3000:]
    return result


@pytest.mark.parametrize("model", sorted(IO))
def test_save_restore_and_bad_blobs_under_the_sanitizers(host, native_fmi3_fmu_dir, tmp_path, model):
    library, token, resources, vrs = _sanitized(native_fmi3_fmu_dir, model, tmp_path / "fmu")
    other = "OrthoglidePlant" if model != "OrthoglidePlant" else "TrajectoryGenerator"
    o_folder = unzip(native_fmi3_fmu_dir / f"{other}.fmu", tmp_path / "other")  # its shipped binary: a blob only
    o_md = read_model_description(str(o_folder))
    o_library = o_folder / "binaries" / "x86_64-linux" / f"{other}.so"
    o_token, o_resources = o_md.instantiationToken, f"{o_folder / 'resources'}/"
    o_vrs = {v.name: v.valueReference for v in o_md.modelVariables}
    blob, other_blob = tmp_path / "state.bin", tmp_path / "other.bin"
    io = _io(model, vrs)
    saved = _ok(run_host(host, "save", library, token, resources, STEPS, SAVE, blob, *io))
    _ok(run_host(host, "save", o_library, o_token, o_resources, 2, 1, other_blob, *_io(other, o_vrs)))
    rows = host_rows(saved.stdout)
    assert len(rows) == STEPS - SAVE and blob.stat().st_size > 20
    if model != "TrajectoryGenerator":  # (the trajectory rests for its start delay)
        assert rows[0] != rows[-1]  # it moved: not two rests compared
    for initialise in ("0", "1"):
        restored = _ok(run_host(host, "restore", library, token, resources, STEPS, SAVE, blob, initialise, *io))
        assert restored.stdout == saved.stdout, initialise  # the same "%.17g" text: bit for bit
    # an in-memory state set back into its own instance (a copy of its memory) and into another
    # instance (its checked blob): both continue as the uninterrupted run
    rolled = _ok(run_host(host, "rollback", library, token, resources, STEPS, SAVE, "-", "-", *io))
    assert rolled.stdout == 3 * saved.stdout
    bad = _ok(run_host(host, "bad", library, token, resources, STEPS, SAVE, blob, other_blob, *io))
    cases = dict(line.split()[1:] for line in bad.stdout.splitlines() if line.startswith("case "))
    assert cases == {**{name: "3" for name in BAD}, "free_null": "0"}
    assert "\n".join(line for line in bad.stdout.splitlines() if not line.startswith("case ")) + "\n" == saved.stdout
    for message in ("fewer than its 20-byte header", "(truncated or padded)", "checksum mismatch",
                    "state format version 2", "not an orthoglide FMU state", f"a state of {other}, not of {model}",
                    "more than the 16777216 accepted", "fmi3SetFMUState called with a NULL FMU state",
                    "fmi3SerializeFMUState needs an array of"):
        assert message in bad.stderr, message
