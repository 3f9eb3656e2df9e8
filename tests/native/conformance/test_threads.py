"""FMU instances share no mutable state: two instances of each native model, initialised and
stepped at the same time in two threads, under ThreadSanitizer (the model and the FMI 2 layer
compiled from the FMU's own sources with -fsanitize=thread, host tests/native/hosts/thread_host.c),
give no report and equal outputs; and no C file of any FMU's sources, FMI 2.0 or 3.0 (its layer too),
compiles to writable static data (a function-static cache, a global)."""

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
from native_helpers import HOSTS, fmi_headers

HOST = HOSTS / "thread_host.c"
TSAN = ["-fsanitize=thread", "-O1", "-g", "-fno-omit-frame-pointer"]
MODELS = [m.model_identifier for m in NATIVE_MODELS]


@pytest.fixture(scope="module")
def tsan_host(tmp_path_factory):
    host = tmp_path_factory.mktemp("tsan_host") / "thread_host"
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", *TSAN, "-pthread",
                    "-isystem", str(fmi_headers()), "-o", str(host), str(HOST), "-ldl"], check=True, capture_output=True,
                   text=True)
    return host


def _tsan_library(fmu: Path, folder: Path) -> tuple[Path, object]:
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(folder)
    sources = folder / "sources"
    model = fmu.stem
    library = folder / f"{model}_tsan.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-Wall", "-Wextra", "-Wpedantic", "-Werror", "-fPIC", "-shared", *TSAN,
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


def _writable_objects(fmu: Path, folder: Path) -> dict[str, list[str]]:
    """Per C file of the FMU's sources/, the data objects the compiler put in a writable section
    (.data, .bss, common): compiled here, since the shipped binaries carry no symbol table.
    Const tables that need relocations (arrays of string pointers) go to .data.rel.ro, read-only
    once loaded, and are not state."""
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(folder)
    sources = folder / "sources"
    found = {}
    for source in sorted(sources.glob("*.c")):
        obj = folder / f"{source.stem}.o"
        subprocess.run([find_c_compiler(), "-std=c99", "-O2", "-fPIC", "-I.", "-c", "-o", str(obj), source.name],
                       cwd=sources, check=True, capture_output=True, text=True)
        table = subprocess.run(["objdump", "-t", str(obj)], check=True, capture_output=True, text=True).stdout
        objects = [m.group(2) for m in re.finditer(r"\sO\s+(\.data|\.bss|\*COM\*)\s+[0-9a-f]+\s+(\S+)$", table, re.M)]
        if objects:
            found[source.name] = sorted(objects)
    return found


@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
@pytest.mark.parametrize("model", MODELS)
def test_no_source_keeps_writable_static_data(native_fmu_dir, native_fmi3_fmu_dir, tmp_path, fmi, model):
    folder = native_fmu_dir if fmi == "2.0" else native_fmi3_fmu_dir
    assert _writable_objects(folder / f"{model}.fmu", tmp_path) == {}
