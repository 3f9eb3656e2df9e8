"""FMU instances share no mutable state: two instances of each native model, initialised and
stepped at the same time in two threads, under ThreadSanitizer (the model and the FMI 2 layer
compiled from the FMU's own sources with -fsanitize=thread, host tests/native/thread_host.c), give
no report and equal outputs; and no shipped binary, FMI 2.0 or 3.0, has writable static data of
its own (a function-static cache, a global), which is what the FMI 3 layer's state would be."""

from __future__ import annotations

import re
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus import NATIVE_MODELS
from native_fmus.compiler import find_c_compiler

HOST = Path(__file__).with_name("thread_host.c")
TSAN = ["-fsanitize=thread", "-O1", "-g", "-fno-omit-frame-pointer"]
MODELS = [m.model_identifier for m in NATIVE_MODELS]
# what the C runtime itself puts in .bss/.data (crtstuff), not the model's state
RUNTIME_SYMBOLS = {"completed.0", "__TMC_END__", "__dso_handle", "_DYNAMIC", "_GLOBAL_OFFSET_TABLE_",
                   "__frame_dummy_init_array_entry", "__do_global_dtors_aux_fini_array_entry"}


@pytest.fixture(scope="module")
def tsan_host(tmp_path_factory):
    import fmpy

    host = tmp_path_factory.mktemp("tsan_host") / "thread_host"
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Werror", *TSAN, "-pthread",
                    f"-I{headers}", "-o", str(host), str(HOST), "-ldl"], check=True, capture_output=True, text=True)
    return host


def _tsan_library(fmu: Path, folder: Path) -> tuple[Path, object]:
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(folder)
    sources = folder / "sources"
    model = fmu.stem
    library = folder / f"{model}_tsan.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Werror", "-fPIC", "-shared", *TSAN,
                    "-I.", "-o", str(library), *sorted(p.name for p in sources.glob("*.c")), "-lm"],
                   cwd=sources, check=True, capture_output=True, text=True)
    return library, read_model_description(str(folder))


@pytest.mark.parametrize("model", MODELS)
def test_two_instances_in_two_threads_share_nothing(native_fmu_dir, tsan_host, tmp_path, model):
    library, md = _tsan_library(native_fmu_dir / f"{model}.fmu", tmp_path / "fmu")
    reals = [v for v in md.modelVariables if v.type == "Real"]
    inputs = [f"i:{v.valueReference}={float(v.start or 0.0)!r}" for v in reals if v.causality == "input"]
    outputs = [f"o:{v.valueReference}" for v in reals if v.causality == "output"]
    done = subprocess.run([str(tsan_host), str(library), md.guid, (tmp_path / "fmu" / "resources").as_uri(),
                           "40", "2.5e-3", *inputs, *outputs],
                          capture_output=True, text=True, timeout=300,
                          env={"TSAN_OPTIONS": "halt_on_error=0 exitcode=66", "PATH": "/usr/bin:/bin"})
    assert "ThreadSanitizer" not in done.stderr, done.stderr[-4000:]
    assert done.returncode == 0, done.stdout + done.stderr[-2000:]
    first, second = done.stdout.splitlines()
    assert first.startswith("first 0 ") and second.startswith("second 0 ")
    assert first.split()[1:] == second.split()[1:]  # the same outputs in both instances


def _writable_objects(fmu: Path, member: str, folder: Path) -> list[str]:
    """Data objects of the binary in a writable section (.data, .bss), the C runtime's aside.
    Const tables that need relocations (arrays of string pointers) are in .data.rel.ro, read-only
    once loaded, and are not state."""
    with zipfile.ZipFile(fmu) as archive:
        path = Path(archive.extract(member, folder))
    table = subprocess.run(["objdump", "-t", str(path)], check=True, capture_output=True, text=True).stdout
    found = []
    for line in table.splitlines():
        match = re.search(r"\sO\s+(\.data|\.bss)\s+[0-9a-f]+\s+(\S+)$", line)
        if match and match.group(2) not in RUNTIME_SYMBOLS:
            found.append(match.group(2))
    return sorted(found)


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
def test_no_binary_keeps_writable_static_data(native_fmu_dir, native_fmi3_fmu_dir, tmp_path, fmi):
    folder, platform = (native_fmu_dir, "linux64") if fmi == "2.0" else (native_fmi3_fmu_dir, "x86_64-linux")
    found = {model: _writable_objects(folder / f"{model}.fmu", f"binaries/{platform}/{model}.so", tmp_path / model)
             for model in MODELS}
    assert found == {model: [] for model in MODELS}
