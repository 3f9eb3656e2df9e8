"""FMPy's own SSP runner, ``fmpy.ssp.simulation.simulate_ssp``, as a host.

What FMPy 0.3 does, and what this driver does about it (docs/hosts/fmpy-ssp.md):

- **Jacobi.** Every component sets its inputs from the connector values, steps, and reads its
  outputs; the connections are applied after all components stepped. A feed-through output is
  thus read after ``do_step`` without new inputs: one more sample of loop delay than in a
  dependency-ordered master (exactly ``orthoglide run --exchange jacobi``). Kept as is.
- **Parameter bindings ignored.** ``simulate_ssp`` applies only a ``parameter_set`` argument
  (names ``component.variable``) and cannot set String parameters; the driver replaces FMPy's
  ``set_parameters`` by one that applies each component's SSD-bound SSV values, every FMI type.
- **Connections start at 0.** Every input would get 0.0 at the first step (a controller
  measuring q = 0 m). The driver starts every connector at the value its FMU reports after
  ``fmi2ExitInitializationMode`` and propagates them through the feed-through paths before the
  first step (one read-propagate-set round per component): the dependency-ordered exchange our
  Jacobi master does at t0, as libcosim and ecos do through the initialisation. It records that
  t0 row.
- **Rows.** ``simulate_ssp`` labels the values after the step from t with t and accumulates the
  time; the driver labels row i with ``t0 + (i + 1)·h`` and asks for ``n - 1/2`` steps of time
  so that exactly n steps run.

The run happens in a child Python process (a crash of an FMU or a hang cannot take the caller
down; the timeout kills it).
"""

from __future__ import annotations

import sys
import tempfile
from pathlib import Path

import numpy as np


from ...errors import HostUnsupported
from .common import read_system, DEFAULT_TIMEOUT, HostError, HostRun, check_columns, run_process

__all__ = ["run", "available", "HOST"]

HOST = "fmpy-ssp"


def available() -> tuple[bool, str]:
    try:
        import fmpy.ssp.simulation  # noqa: F401
    except ImportError as err:
        return False, f"fmpy.ssp is not importable: {err}"
    return True, ""


def run(ssp: str | Path, stop_time: float | None = None, timeout: float = DEFAULT_TIMEOUT,
        proxy: bool = False, clean: bool = False) -> HostRun:
    """Simulate ``ssp`` with FMPy's ``simulate_ssp`` on its default experiment; return our columns."""
    if proxy:
        raise HostUnsupported(HOST, "--proxy is only available with --host ecos (FMPy has no out-of-process mode)")
    if clean:
        raise HostUnsupported(HOST, "--clean-env needs a host without Python: ecos or libcosim (FMPy is Python)")
    system, h, stop, steps = read_system(HOST, ssp, stop_time)
    with tempfile.TemporaryDirectory(prefix="orthoglide-fmpy-ssp-") as tmp:
        result = Path(tmp) / "result.npz"
        command = [sys.executable, "-m", "orthoglide.interop.hosts.fmpy_ssp", str(Path(ssp).resolve()), str(result),
                   repr(system.start_time), repr(h), str(steps)]
        output, wall = run_process(HOST, command, tmp, _child_env(), timeout)
        if not result.exists():
            raise HostError(HOST, "simulate_ssp wrote no result", output)
        with np.load(result, allow_pickle=False) as npz:
            names = [str(n) for n in npz["names"]]
            data = npz["data"]
    check_columns(HOST, system.columns, names, output)
    index = [names.index(c) for c in system.columns]
    rows = data[:, [0, *[i + 1 for i in index]]]
    if len(rows) != steps + 1:
        raise HostError(HOST, f"expected {steps + 1} rows, got {len(rows)}", output)
    notes = ["Jacobi exchange (FMPy simulate_ssp)",
             "connectors start at the FMUs' outputs after initialisation (FMPy: 0), one exchange at t0",
             "SSD parameter bindings applied by the driver (FMPy ignores them)"]
    return HostRun(HOST, ["time", *system.columns], rows, command, wall, notes)


def _child_env() -> dict:
    import os

    env = dict(os.environ)
    env.setdefault("PYTHONHASHSEED", "0")
    return env


# -- child process ------------------------------------------------------------------------------
def _child(ssp: str, out: str, start_time: float, step_size: float, steps: int) -> int:
    import fmpy.ssp.simulation as sim
    from fmpy.ssp.ssd import find_connectors, find_components, get_connections

    from ..ssp import read_ssp as read

    system = read(ssp, validate=False)
    bound = {c.name: c.parameters for c in system.components}
    original_instantiate = sim.instantiate_fmu
    state = {"done": 0, "t0_row": None}

    def set_parameters(component, parameter_set):  # replaces FMPy's: SSD bindings, every type
        fmu = component.fmu
        for name, (fmi_type, value) in bound.get(component.name, {}).items():
            variable = component.variables.get(name)
            if variable is None:
                raise RuntimeError(f"{component.name}: the SSV binds {name!r}, which the FMU does not declare")
            vr = [variable.valueReference]
            if variable.type == "Real":
                fmu.setReal(vr, [float(value)])
            elif variable.type in ("Integer", "Enumeration"):
                fmu.setInteger(vr, [int(value)])
            elif variable.type == "Boolean":
                fmu.setBoolean(vr, [bool(value)])
            elif variable.type == "String":
                fmu.setString(vr, [str(value)])

    def instantiate(component, ssp_unzipdir, start_time, stop_time=None, parameter_set=None):
        original_instantiate(component, ssp_unzipdir, start_time, stop_time, parameter_set)
        state["done"] += 1
        root = component.parent
        while root.parent is not None:
            root = root.parent
        components = find_components(root)
        if state["done"] == len(components):
            # every FMU is initialised: start the connectors at their outputs and propagate them
            # through the feed-through paths (one read-propagate-set round per component, as
            # libcosim and ecos do through the initialisation; our master: ordered exchange at t0)
            for _ in components:
                for c in components:
                    for connector in c.connectors:
                        if connector.kind == "output":
                            connector.value = sim.get_value(c, connector.name)
                for start, end in get_connections(root):
                    end.value = start.value
                for c in components:
                    for connector in c.connectors:
                        if connector.kind == "input":
                            sim.set_value(c, connector.name, connector.value)
            state["t0_row"] = [start_time, *[c.value for c in find_connectors(root)]]

    sim.set_parameters = set_parameters
    sim.instantiate_fmu = instantiate
    marker = object()  # truthy: makes simulate_ssp call set_parameters for every component
    result = sim.simulate_ssp(ssp, start_time=start_time, stop_time=start_time + (steps - 0.5) * step_size,
                              step_size=step_size, parameter_set=marker)
    names = list(result.dtype.names[1:])
    values = np.array([[float(row[n]) for n in names] for row in result[:steps]], dtype=float)
    times = start_time + step_size * np.arange(1, len(values) + 1)
    data = np.column_stack([times, values])
    t0 = np.array([state["t0_row"]], dtype=float)
    np.savez(out, names=np.array(names), data=np.vstack([t0, data]))
    return 0


if __name__ == "__main__":
    ssp_path, out_path, t0_text, h_text, steps_text = sys.argv[1:6]
    sys.exit(_child(ssp_path, out_path, float(t0_text), float(h_text), int(steps_text)))
