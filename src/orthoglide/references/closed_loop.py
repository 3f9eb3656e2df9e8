"""The closed-loop references: the paper's default scenario through our master, and through the
``export-fmu`` closed-loop FMU, against ``references/closed_loop/<name>.csv``.

Each reference holds :data:`~orthoglide.references.experiments.CLOSED_LOOP_COLUMNS` of one run made
with the pythonfmu FMUs; its side-car ``<name>.json`` records the scenario, the plant's uncertainty
set (the values of ``PAPER_UNCERTAINTY`` that the run used), the exchange, the design and preview it
selects, the sample time and the command that compares a run with it. A run of the same scenario
with any flavour (pythonfmu, native FMI 2.0, native FMI 3.0) and the same exchange reproduces it bit
for bit, and so does the container FMU of ``orthoglide export-fmu`` for the ordered exchange (the only
one it performs); each is compared with :func:`orthoglide.analysis.compare.compare_files`, the
engine of ``orthoglide compare``.
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import asdict
from pathlib import Path

import numpy as np

from ..simulation.runner import run_scenario
from ..simulation.scenarios import PAPER_UNCERTAINTY, SAMPLE_TIME, stop_time
from .alone import Difference, compare_csv, write_csv
from .experiments import CLOSED_LOOP_COLUMNS, ClosedLoopReference

__all__ = ["CLOSED_LOOP_FOLDER", "sidecar", "run_closed_loop", "run_container", "write_closed_loop_reference",
           "check_closed_loop", "check_container"]

CLOSED_LOOP_FOLDER = "closed_loop"  # under references/


def sidecar(entry: ClosedLoopReference) -> dict:
    """What the reference ``entry`` is: scenario, uncertainty set, exchange, how to compare."""
    scenario = entry.scenario
    settings = {k: (dict(v) if k == "params" else v) for k, v in asdict(scenario).items() if k != "fmu_dir"}
    return {"scenario": settings,
            "plant_uncertainty": dict(PAPER_UNCERTAINTY) if scenario.uncertainty else {},
            "plant_uncertainty_source": "orthoglide.simulation.scenarios.PAPER_UNCERTAINTY (relative errors [1], "
                                        "leg length errors [m])",
            "exchange": scenario.exchange, "loop_delay_steps": scenario.loop_delay_steps,
            "preview_steps": scenario.preview_steps, "sample_time_s": SAMPLE_TIME,
            "stop_time_s": stop_time(scenario), "columns": list(CLOSED_LOOP_COLUMNS),
            "made_with": "orthoglide references --update (the pythonfmu FMUs)",
            "compare": f"orthoglide compare RUN.csv references/{CLOSED_LOOP_FOLDER}/{entry.name}.csv "
                       "--rtol 0 --atol 0"}


def run_closed_loop(entry: ClosedLoopReference, fmu_dir: Path, out: Path) -> Path:
    """Run ``entry``'s scenario with the FMUs of ``fmu_dir``; write its reference columns to ``out``."""
    result = run_scenario(entry.scenario.replace(fmu_dir=str(fmu_dir)))
    return write_csv(out, CLOSED_LOOP_COLUMNS, np.column_stack([result.column(c) for c in CLOSED_LOOP_COLUMNS]))


def run_container(entry: ClosedLoopReference, fmi3_dir: Path, out: Path) -> Path:
    """Export ``entry``'s scenario as one FMU (``orthoglide export-fmu``, from the native FMI 3.0
    FMUs of ``fmi3_dir``), simulate it with ``fmpy.simulate_fmu`` and write the reference columns."""
    from fmpy import simulate_fmu

    from ..interop.container import CONTAINER_EXCHANGE, export_fmu

    if entry.scenario.exchange != CONTAINER_EXCHANGE:
        raise ValueError(f"{entry.name}: the container performs the {CONTAINER_EXCHANGE} exchange only")
    with tempfile.TemporaryDirectory(prefix="orthoglide_ref_loop_") as tmp:
        fmu = export_fmu(entry.scenario.replace(fmu_dir=str(fmi3_dir)), Path(tmp) / f"{entry.name}.fmu")
        result = simulate_fmu(str(fmu), output=list(CLOSED_LOOP_COLUMNS[1:]))
    return write_csv(out, CLOSED_LOOP_COLUMNS, np.column_stack([result[c] for c in CLOSED_LOOP_COLUMNS]))


def write_closed_loop_reference(entry: ClosedLoopReference, fmu_dir: Path, folder: Path) -> list[Path]:
    """Write ``folder/<name>.csv`` (made with ``fmu_dir``) and its side-car ``<name>.json``."""
    csv = run_closed_loop(entry, fmu_dir, folder / f"{entry.name}.csv")
    meta = folder / f"{entry.name}.json"
    meta.write_text(json.dumps(sidecar(entry), indent=2, sort_keys=True) + "\n")
    return [csv, meta]


def check_closed_loop(entry: ClosedLoopReference, fmu_dir: Path, references: Path) -> list[Difference]:
    """Run ``entry`` with ``fmu_dir`` and compare it with ``references/closed_loop/<name>.csv``."""
    with tempfile.TemporaryDirectory(prefix="orthoglide_ref_loop_") as tmp:
        out = run_closed_loop(entry, fmu_dir, Path(tmp) / f"{entry.name}.csv")
        return compare_csv(f"closed loop {entry.name} ({fmu_dir})", out,
                           references / CLOSED_LOOP_FOLDER / f"{entry.name}.csv")


def check_container(entry: ClosedLoopReference, fmi3_dir: Path, references: Path) -> list[Difference]:
    """The container FMU of ``entry`` against ``references/closed_loop/<name>.csv``."""
    with tempfile.TemporaryDirectory(prefix="orthoglide_ref_loop_") as tmp:
        out = run_container(entry, fmi3_dir, Path(tmp) / f"{entry.name}.csv")
        return compare_csv(f"closed loop {entry.name} (export-fmu container of {fmi3_dir})", out,
                           references / CLOSED_LOOP_FOLDER / f"{entry.name}.csv")
