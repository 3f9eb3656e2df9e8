"""pythonfmu FMUs in a host that is not a Python process, with no LD_PRELOAD and an empty
environment: the FMU's binary is our shim (fmu_support/loader/pythonfmu_shim.c), which loads the
libpython the FMU was built against and starts it with the build's virtual environment.

The C host (plan_host.c) replays our master's own plan of the default scenario (the calls of
orchestration/master.py, the steps by orchestration/c/plan_loop.c) and must give the rows of
``orthoglide run`` to the bit. When Python or a package is missing, fmi2Instantiate returns NULL
with a logged message that names it; the host never crashes."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest

from fmu_support.loader import LIBRARY, build_shim, supported

HOST_SOURCE = Path(__file__).with_name("plan_host.c")
ROOT = Path(__file__).resolve().parent.parent.parent
KINDS = {"Real": "real", "Integer": "integer", "Boolean": "boolean", "String": "string"}

pytestmark = pytest.mark.skipif(not supported()[0], reason=supported()[1])


@pytest.fixture(scope="module")
def plan_host(tmp_path_factory) -> Path:
    import fmpy

    from native_fmus.compiler import find_c_compiler

    out = tmp_path_factory.mktemp("plan_host") / "plan_host"
    subprocess.run([find_c_compiler(), "-std=c99", "-O2", "-Wall", "-Wextra", "-Wpedantic", "-Werror",
                    "-isystem", str(Path(fmpy.__file__).parent / "c-code"), f"-I{ROOT / 'orchestration' / 'c'}",
                    "-o", str(out), str(HOST_SOURCE), "-ldl", "-pthread"], check=True, capture_output=True, text=True)
    return out


def _value(value, kind: str) -> str:
    if kind == "real":
        return repr(float(value))
    if kind == "boolean":
        return "1" if value else "0"
    text = str(int(value)) if kind == "integer" else str(value)
    assert text and not any(c.isspace() for c in text), f"plan_host reads values without blanks: {text!r}"
    return text


def write_plan(scenario, folder: Path, keep: str | None = None, extra: dict | None = None
               ) -> tuple[Path, list[str], dict[str, Path]]:
    """Our master's plan of ``scenario`` for plan_host (its format is in plan_host.c), each FMU
    unzipped into ``folder``; returns (plan file, columns, unzipped folder by component).
    ``keep``: the component alone (instantiated and initialised, no step: what is tried is its
    start); ``extra``: start values added to the scenario's, ``"component.name" -> value``."""
    from orchestration import Master
    from orthoglide.simulation.scenarios import SAMPLE_TIME, build_system

    spec, stop = build_system(scenario)
    master = Master(spec, SAMPLE_TIME, scenario.exchange)
    components = master._load()
    try:
        order = master._order(components)
        ports, columns, _ = master._ports(components, order)
        first = master._operations(ports, "ordered")
        plan = first if scenario.exchange == "ordered" else master._operations(ports, scenario.exchange)
        if keep is not None:
            order = [keep]
            first = plan = [op for op in first if op[1] is components[keep] and op[0] == "read"]
        index = {id(components[name]): i for i, name in enumerate(order)}
        steps = round(stop / SAMPLE_TIME)
        lines, unzipped = [f"fmus {len(order)}"], {}
        for name in order:
            comp = components[name]
            unzipped[name] = folder / name
            with zipfile.ZipFile(comp.path) as archive:
                archive.extractall(unzipped[name])
            identifier = comp.model_description.coSimulation.modelIdentifier
            lines.append(f"fmu {unzipped[name] / 'binaries' / 'linux64' / identifier}.so "
                         f"{comp.model_description.guid} {(unzipped[name] / 'resources').as_uri()} {name}")
        lines.append(f"experiment 0.0 {stop!r} {SAMPLE_TIME!r} {steps} {len(columns)}")
        for name in order:
            added = {k.split(".", 1)[1]: v for k, v in (extra or {}).items() if k.split(".", 1)[0] == name}
            values = components[name].check_parameters({**spec.component(name).parameters, **added})
            lines.append(f"params {len(values)}")
            for key, value in values.items():
                kind = KINDS[components[name].variable(key).type]
                lines.append(f"{kind} {components[name].variable(key).valueReference} {_value(value, kind)}")
        for keyword, operations in (("first", first), ("plan", plan)):
            lines.append(f"{keyword} {len(operations)}")
            lines += [f"op {kind} {index[id(comp)]} {len(vrs)} {' '.join(map(str, vrs))} {' '.join(map(str, slots))}"
                      for kind, comp, vrs, slots in operations]
    finally:
        master._unload(components, reusable=False)
    path = folder / "plan.txt"
    path.write_text("\n".join(lines) + "\n")
    return path, ["time", *columns], unzipped


def run_host(host: Path, plan: Path, env: dict[str, str], *options: str) -> subprocess.CompletedProcess:
    done = subprocess.run([str(host), *options, str(plan)], env=env, capture_output=True, text=True, timeout=300)
    assert done.returncode >= 0, f"the host died of signal {-done.returncode}:\n{done.stderr[-3000:]}"
    return done


def test_the_host_has_no_python_of_its_own(plan_host):
    """No libpython among the host's libraries: the Python in its process is the one the shim loads."""
    needed = subprocess.run(["ldd", str(plan_host)], capture_output=True, text=True).stdout
    assert "libpython" not in needed and "libc.so" in needed


def _exports(library: Path) -> tuple[set[str], set[str]]:
    """(defined fmi2 functions, undefined symbols) of a shared library's dynamic symbol table."""
    table = subprocess.run(["nm", "-D", str(library)], capture_output=True, text=True, check=True).stdout
    rows = [line.split() for line in table.splitlines()]
    return ({r[-1] for r in rows if len(r) == 3 and r[1] == "T" and r[2].startswith("fmi2")},
            {r[-1] for r in rows if len(r) == 2 and r[0] == "U"})


def test_the_shim_exports_the_loaders_functions_and_needs_only_the_c_runtime(fmu_dir, tmp_path):
    with zipfile.ZipFile(fmu_dir / "GpcController.fmu") as archive:
        archive.extractall(tmp_path)
    shim, shim_needs = _exports(tmp_path / "binaries" / "linux64" / "GpcController.so")
    loader, loader_needs = _exports(tmp_path / "binaries" / "linux64" / LIBRARY)
    assert shim == loader and len(shim) == 34
    assert any(name.startswith("Py") for name in loader_needs)  # what a non-Python host cannot resolve
    assert not any(name.startswith(("Py", "_Py")) for name in shim_needs), shim_needs
    dynamic = subprocess.run(["readelf", "-d", str(tmp_path / "binaries" / "linux64" / "GpcController.so")],
                             capture_output=True, text=True, check=True).stdout
    assert [line.split("[")[1].rstrip("]") for line in dynamic.splitlines() if "(NEEDED)" in line] == ["libc.so.6"]


def test_pythonfmu_loop_in_a_c_host_equals_orthoglide_run(plan_host, fmu_dir, tmp_path):
    """The closed loop (trajectory, GPC, plant: the default scenario) in the C host with an empty
    environment (no LD_PRELOAD, PYTHONHOME, PYTHONPATH or PATH) equals ``orthoglide run``'s CSV
    to the bit."""
    from orthoglide.cli.app import main
    from orthoglide.simulation.scenarios import Scenario

    plan, columns, unzipped = write_plan(Scenario(fmu_dir=str(fmu_dir)), tmp_path)
    assert all((folder / "binaries" / "linux64" / LIBRARY).is_file() for folder in unzipped.values())
    done = run_host(plan_host, plan, env={})
    assert done.returncode == 0, done.stderr[-3000:]
    rows = np.loadtxt(done.stdout.splitlines(), ndmin=2)
    assert main(["run", "--fmus", str(fmu_dir), "--out", str(tmp_path / "run.csv")]) == 0
    with open(tmp_path / "run.csv") as handle:
        header = [name.strip('"') for name in handle.readline().strip().split(",")]
    reference = np.loadtxt(tmp_path / "run.csv", delimiter=",", skiprows=1, ndmin=2)
    assert header == columns and rows.shape == reference.shape == (706, len(columns))
    assert np.array_equal(rows, reference), np.max(np.abs(rows - reference))
    assert np.ptp(rows[:, columns.index("controller.force_1")]) > 0  # the loop moved


def test_fmus_instantiated_at_once_on_threads_start_one_python(plan_host, fmu_dir, tmp_path):
    """Three FMUs, each with its own copy of the shim, instantiated at the same moment on three
    threads of the C host: Python is started once (they take turns), and every instance works."""
    from orthoglide.simulation.scenarios import Scenario

    plan, _, _ = write_plan(Scenario(fmu_dir=str(fmu_dir)), tmp_path)
    for _ in range(3):
        done = run_host(plan_host, plan, {}, "--together")
        assert done.returncode == 0, done.stdout + done.stderr[-3000:]
        assert sorted(done.stdout.splitlines()) == [f"instance {name} ok" for name in ("controller", "plant",
                                                                                       "trajectory")], done.stdout


def test_a_bad_pythonhome_gives_null_and_a_message_not_an_abort(plan_host, fmu_dir, tmp_path):
    """Py_Initialize would abort the host ("Fatal Python error: init_fs_encoding"): the shim starts
    Python with Py_InitializeFromConfig and reports the error."""
    from orthoglide.simulation.scenarios import Scenario

    plan, _, _ = write_plan(Scenario(fmu_dir=str(fmu_dir)), tmp_path, keep="trajectory")
    done = run_host(plan_host, plan, env={"PYTHONHOME": str(tmp_path / "nowhere")})
    assert done.returncode == 1
    assert "could not start" in done.stderr and f"PYTHONHOME={tmp_path / 'nowhere'}" in done.stderr, done.stderr
    assert "log trajectory 4 pythonfmu FMU" in done.stderr  # fmi2Fatal through the host's logger


def _with_shim(unzipped: Path, identifier: str, **inputs) -> None:
    build_shim(unzipped / "binaries" / "linux64" / f"{identifier}.so", **inputs)


def test_a_missing_libpython_gives_null_and_names_it(plan_host, fmu_dir, tmp_path):
    from orthoglide.simulation.scenarios import Scenario

    plan, _, unzipped = write_plan(Scenario(fmu_dir=str(fmu_dir)), tmp_path, keep="trajectory")
    _with_shim(unzipped["trajectory"], "TrajectoryGenerator", libpython=str(tmp_path / "libpython3.11.so.1.0"),
               soname="libpython-not-installed.so.1.0")
    done = run_host(plan_host, plan, env={})
    assert done.returncode == 1, done.stderr
    assert str(tmp_path / "libpython3.11.so.1.0") in done.stderr and "libpython-not-installed.so.1.0" in done.stderr
    assert "cannot be loaded" in done.stderr


@pytest.fixture(scope="module")
def bare_python(tmp_path_factory) -> Path:
    """A virtual environment of this Python with nothing installed: no numpy, no scipy, none of our
    packages (the dev venv has ours installed, which would hide a missing bundled copy)."""
    bare = tmp_path_factory.mktemp("bare") / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(bare)], check=True, capture_output=True)
    for module in ("numpy", "orthoglide_model"):
        assert subprocess.run([str(bare / "bin" / "python"), "-c", f"import {module}"], capture_output=True).returncode
    return bare / "bin" / "python"


def test_a_missing_bundled_package_gives_null_and_names_it(plan_host, fmu_dir, bare_python, tmp_path):
    """An FMU whose resources lack orthoglide_model: the loader's import of the script fails and
    its exception, logged with loggingOn or not (pythonfmu-loader.patch item 7), names the package."""
    from orthoglide.simulation.scenarios import Scenario

    plan, _, unzipped = write_plan(Scenario(fmu_dir=str(fmu_dir)), tmp_path, keep="plant")
    shutil.rmtree(unzipped["plant"] / "resources" / "orthoglide_model")
    _with_shim(unzipped["plant"], "OrthoglidePlant", executable=str(bare_python))
    done = run_host(plan_host, plan, env={})
    assert done.returncode == 1, done.stderr
    assert "No module named 'orthoglide_model'" in done.stderr and "log plant 4" in done.stderr, done.stderr


def test_the_loop_needs_no_numpy_and_a_design_file_says_it_does(plan_host, fmu_dir, bare_python, tmp_path):
    """The FMUs' run-time code is the standard library's (orthoglide_control imports numpy, scipy
    and python-control only in its design modules): the controller starts in a Python without
    numpy. Its rst_file check (the closed-loop poles) needs python-control (and so numpy and scipy):
    without it the controller reports an error at initialisation that names the package, and the
    host gets no crash."""
    from orthoglide.simulation.scenarios import Scenario

    plan, _, unzipped = write_plan(Scenario(fmu_dir=str(fmu_dir)), tmp_path / "plain", keep="controller")
    _with_shim(unzipped["controller"], "GpcController", executable=str(bare_python))
    done = run_host(plan_host, plan, env={})
    assert done.returncode == 0, done.stderr
    design = unzipped["controller"] / "resources" / "rst_designs" / "gpc_delay0.json"
    plan, _, unzipped = write_plan(Scenario(fmu_dir=str(fmu_dir)), tmp_path / "design", keep="controller",
                                   extra={"controller.rst_file": str(design)})
    _with_shim(unzipped["controller"], "GpcController", executable=str(bare_python))
    done = run_host(plan_host, plan, env={})
    assert done.returncode == 1 and "No module named 'control'" in done.stderr, done.stderr


@pytest.mark.skipif(not Path("/usr/bin/python3").is_file(), reason="no /usr/bin/python3")
def test_a_statically_linked_python_host_keeps_its_own_interpreter(fmu_dir, tmp_path):
    """Debian's /usr/bin/python3 has the interpreter linked in: the shim finds the C API there and
    loads no libpython (a second interpreter); the trajectory FMU (no numpy needed) runs and gives
    the reference position q_ref_1 (vr 3) that FMPy gets in our process."""
    python = "/usr/bin/python3"
    if "libpython" in subprocess.run(["ldd", python], capture_output=True, text=True).stdout:
        pytest.skip(f"{python} links libpython dynamically")
    with zipfile.ZipFile(fmu_dir / "TrajectoryGenerator.fmu") as archive:
        archive.extractall(tmp_path / "fmu")
        guid = archive.read("modelDescription.xml").decode().split('guid="')[1].split('"')[0]
    script = f"""
import ctypes, sys
lib = ctypes.CDLL({str(tmp_path / 'fmu' / 'binaries' / 'linux64' / 'TrajectoryGenerator.so')!r})
LOGGER = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
log = LOGGER(lambda env, name, status, category, message: print("log", message.decode(), file=sys.stderr))
libc = ctypes.CDLL(None)
class Callbacks(ctypes.Structure):
    _fields_ = [("logger", LOGGER), ("allocate", ctypes.c_void_p), ("free", ctypes.c_void_p),
                ("step_finished", ctypes.c_void_p), ("environment", ctypes.c_void_p)]
callbacks = Callbacks(log, ctypes.cast(libc.calloc, ctypes.c_void_p), ctypes.cast(libc.free, ctypes.c_void_p), None, None)
lib.fmi2Instantiate.restype = ctypes.c_void_p
c = lib.fmi2Instantiate(b"trajectory", 1, {guid.encode()!r}, {(tmp_path / 'fmu' / 'resources').as_uri().encode()!r},
                        ctypes.byref(callbacks), 0, 1)
assert c, "no instance"
c = ctypes.c_void_p(c)
lib.fmi2SetupExperiment.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double, ctypes.c_double, ctypes.c_int,
                                    ctypes.c_double]
assert lib.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0) == 0
assert lib.fmi2EnterInitializationMode(c) == 0 and lib.fmi2ExitInitializationMode(c) == 0
value = (ctypes.c_double * 1)()
assert lib.fmi2GetReal(c, (ctypes.c_uint * 1)(3), ctypes.c_size_t(1), value) == 0
lib.fmi2FreeInstance(c)
maps = open("/proc/self/maps").read()
print(repr(value[0]), "/libpython3" in maps)
"""
    done = subprocess.run([python, "-c", script], capture_output=True, text=True, timeout=120,
                          env={k: v for k, v in os.environ.items() if not k.startswith("PYTHON")})
    assert done.returncode == 0, done.stderr[-3000:]
    q_ref_1, libpython_mapped = done.stdout.split()
    assert libpython_mapped == "False"
    from orchestration import FmuComponent

    with FmuComponent("trajectory", fmu_dir / "TrajectoryGenerator.fmu") as fmpy_instance:  # in this process
        fmpy_instance.instantiate()
        fmpy_instance.initialize(0.0)
        assert float(q_ref_1) == fmpy_instance.get_real([3])[0] > 0.2
