"""The committed reference results (references/) against every build: each FMU of each flavour
(pythonfmu, native FMI 2.0, native FMI 3.0) carries its model's references under FMI-LS-REF and
reproduces them alone in FMPy bit for bit; the paper's default closed loop is reproduced by every
flavour with both exchanges and by the export-fmu closed-loop FMU, compared with ``orthoglide
compare``; a difference is reported with the model, the column, the time and its size; an update
remakes the same bytes."""

from __future__ import annotations

import csv
import json
import shutil
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.validation import validate_fmu

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus.ls_ref import LS_NAMESPACE, LS_REF_FOLDER, MANIFEST_PATH
from orthoglide.cli.app import main
from orthoglide.environment import lock_sha256, locked_versions
from orthoglide.references import (CLOSED_LOOP, MODEL_REFERENCES, REFERENCES_ROOT, check_model, embedded_references,
                                   model_reference)
from orthoglide.references.closed_loop import CLOSED_LOOP_FOLDER, run_closed_loop, run_container

MODELS = [m.model_identifier for m in MODEL_REFERENCES]
FLAVOURS = ["python", "native", "native-fmi3"]
# FMI-LS-REF 1.0.0-alpha.1: the roles a <Related> element may have (experiment and serialized-state
# may carry a sub-role)
ROLES = {"document", "requirement", "specification", "model", "parameter", "system", "testcase", "experiment",
         "result", "method", "rationale", "report", "request", "delivery", "configuration", "signature",
         "serialized-state", "other"}


@pytest.fixture(scope="module")
def folders(fmu_dir, native_fmu_dir, native_fmi3_fmu_dir):
    return {"python": fmu_dir, "native": native_fmu_dir, "native-fmi3": native_fmi3_fmu_dir}


def _header(path: Path) -> list[str]:
    return path.read_text().splitlines()[0].split(",")


@pytest.mark.parametrize("model", MODELS)
def test_committed_references_are_small_csvs_named_as_the_model_declares(fmu_dir, model):
    entry = model_reference(model)
    md = read_model_description(str(fmu_dir / f"{model}.fmu"))
    causality = {v.name: v.causality for v in md.modelVariables}
    for name in entry.files():
        path = REFERENCES_ROOT / model / name
        header = _header(path)
        assert all(h.startswith('"') and h.endswith('"') for h in header), (name, header)
        columns = [h.strip('"') for h in header]
        wanted = "input" if name.endswith("_in.csv") else "output"
        assert columns[0] == "time" and all(causality.get(c) == wanted for c in columns[1:]), (name, columns)
        assert len(columns) <= 11 and path.stat().st_size <= 1_000_000, name
        rows = np.loadtxt(path, delimiter=",", skiprows=1)
        assert rows.shape == (401, len(columns)) and rows[-1, 0] == float(md.defaultExperiment.stopTime), name
        if name.endswith("_driven_out.csv") or entry.driven is None:  # a result that moves (a controller
            assert max(np.ptp(rows[:, i]) for i in range(1, len(columns))) > 0, name  # alone at rest does not)
    assert sorted(p.name for p in (REFERENCES_ROOT / model).iterdir()) == sorted(entry.files())


def test_driven_references_exercise_the_model(fmu_dir):
    """The input files move, and so do the results: the plant's platform and every force."""
    plant = np.genfromtxt(REFERENCES_ROOT / "OrthoglidePlant" / "OrthoglidePlant_driven_out.csv", delimiter=",",
                          names=True)
    assert min(np.ptp(plant[c]) for c in ("x", "y", "z")) > 1e-3  # [m]
    for model in ("CtcController", "GpcController", "RgpcController"):
        forces = np.genfromtxt(REFERENCES_ROOT / model / f"{model}_driven_out.csv", delimiter=",", names=True)
        assert min(np.ptp(forces[f"force_{i}"]) for i in (1, 2, 3)) > 1.0, model  # [N]


def _manifest(fmu: Path) -> ET.Element:
    with zipfile.ZipFile(fmu) as archive:
        return ET.fromstring(archive.read(MANIFEST_PATH))


@pytest.mark.parametrize("flavour", FLAVOURS)
@pytest.mark.parametrize("model", MODELS)
def test_every_fmu_carries_its_references_under_fmi_ls_ref(folders, flavour, model):
    fmu = folders[flavour] / f"{model}.fmu"
    assert validate_fmu(str(fmu)) == []
    root = _manifest(fmu)
    ls = f"{{{LS_NAMESPACE}}}"
    assert root.tag == "fmiReferences"
    assert root.get(f"{ls}fmi-ls-name") == "org.fmi-standard.fmi-ls-ref"
    assert root.get(f"{ls}fmi-ls-version") == "1.0.0-alpha.1"
    assert root.get(f"{ls}fmi-ls-description") == \
        "Layered Standard providing information on related files included in an FMU."
    related = root.findall("Related")
    assert sorted(r.get("source") for r in related) == sorted(model_reference(model).files())
    with zipfile.ZipFile(fmu) as archive:
        for r in related:
            assert r.get("type") == "text/csv" and r.get("role").split("/")[0] in ROLES and r.get("description")
            shipped = archive.read(f"{LS_REF_FOLDER}/{r.get('source')}")
            assert shipped == (REFERENCES_ROOT / model / r.get("source")).read_bytes()  # the committed bytes
    roles = {r.get("source"): r.get("role") for r in related}
    assert roles[f"{model}_out.csv"] == "result"
    if f"{model}_in.csv" in roles:
        assert roles[f"{model}_in.csv"] == "other" and roles[f"{model}_driven_out.csv"] == "result"


@pytest.mark.parametrize("flavour", FLAVOURS)
@pytest.mark.parametrize("model", MODELS)
def test_every_fmu_reproduces_its_own_references_alone_bit_for_bit(folders, flavour, model, tmp_path):
    fmu = folders[flavour] / f"{model}.fmu"
    differences = check_model(fmu, model_reference(model), embedded_references(fmu, tmp_path))
    assert not differences, "\n".join(map(str, differences))


def _reference(entry) -> Path:
    return REFERENCES_ROOT / CLOSED_LOOP_FOLDER / f"{entry.name}.csv"


def _compare(result: Path, reference: Path, capsys) -> None:
    capsys.readouterr()
    code = main(["compare", str(result), str(reference), "--rtol", "0", "--atol", "0"])
    assert code == 0, capsys.readouterr().out  # the table names the column, the time and the difference


@pytest.mark.parametrize("flavour", FLAVOURS)
@pytest.mark.parametrize("entry", CLOSED_LOOP, ids=[c.name for c in CLOSED_LOOP])
def test_the_closed_loop_reproduces_its_reference(folders, flavour, entry, tmp_path, capsys):
    out = run_closed_loop(entry, folders[flavour], tmp_path / "run.csv")
    _compare(out, _reference(entry), capsys)


def test_the_export_fmu_closed_loop_reproduces_the_ordered_reference(native_fmi3_fmu_dir, tmp_path, capsys):
    (entry,) = [c for c in CLOSED_LOOP if c.scenario.exchange == "ordered"]
    _compare(run_container(entry, native_fmi3_fmu_dir, tmp_path / "container.csv"), _reference(entry), capsys)


def test_the_closed_loop_references_record_the_scenario_and_its_uncertainty():
    from orthoglide.simulation.scenarios import PAPER_UNCERTAINTY

    for entry in CLOSED_LOOP:
        meta = json.loads(_reference(entry).with_suffix(".json").read_text())
        assert meta["plant_uncertainty"] == dict(PAPER_UNCERTAINTY)
        assert meta["scenario"]["controller"] == "rgpc" and meta["scenario"]["seed"] == 0
        assert meta["exchange"] == entry.scenario.exchange
        assert meta["loop_delay_steps"] == (1 if entry.scenario.exchange == "jacobi" else 0)
        assert _header(_reference(entry))[0] == '"time"'


def _perturbed_copy(tmp_path: Path, model: str, column: str, row: int, delta: float) -> tuple[Path, float]:
    copy = tmp_path / "references"
    shutil.copytree(REFERENCES_ROOT / model, copy / model)
    path = copy / model / f"{model}_driven_out.csv"
    lines = list(csv.reader(path.read_text().splitlines()))
    j = lines[0].index(column)
    lines[row + 1][j] = repr(float(lines[row + 1][j]) + delta)
    path.write_text("\n".join('"' + '","'.join(lines[0]) + '"' if i == 0 else ",".join(line)
                              for i, line in enumerate(lines)) + "\n")
    return copy, float(lines[row + 1][0])


def test_a_difference_names_the_model_the_column_the_time_and_its_size(native_fmu_dir, tmp_path, capsys):
    copy, at = _perturbed_copy(tmp_path, "GpcController", "force_2", 100, 1e-6)
    (difference,) = check_model(native_fmu_dir / "GpcController.fmu", model_reference("GpcController"),
                                copy / "GpcController")
    assert (difference.column, difference.time) == ("force_2", at) and difference.size == pytest.approx(1e-6)
    text = str(difference)
    assert "GpcController" in text and "'force_2'" in text and f"t = {at:g} s" in text and "1e-06" in text
    code = main(["references", "--fmus", str(native_fmu_dir.parent), "--references", str(copy),
                 "--only", "GpcController"])
    out = capsys.readouterr().out
    assert code == 1 and "DIFFERS  GpcController (python)" in out and "'force_2'" in out


def test_an_update_remakes_the_same_bytes_and_reports_what_moved(fmu_dir, tmp_path, capsys):
    copy, _ = _perturbed_copy(tmp_path, "CtcController", "force_1", 10, 0.5)
    shutil.copytree(REFERENCES_ROOT / "TrajectoryGenerator", copy / "TrajectoryGenerator")
    assert main(["references", "--update", "--fmus", str(fmu_dir), "--references", str(copy),
                 "--only", "CtcController", "TrajectoryGenerator"]) == 0
    out = capsys.readouterr().out
    assert "unchanged  " + str(copy / "TrajectoryGenerator" / "TrajectoryGenerator_out.csv") in out
    assert "changed    " + str(copy / "CtcController" / "CtcController_driven_out.csv") in out
    assert "'force_1' differs by 0.5 at t = 0.025 s" in out  # the review: what the update moved
    assert "new        " + str(copy / "environment.json") in out
    environment = json.loads((copy / "environment.json").read_text())  # what the update ran in
    assert sorted(environment["references"]) == ["CtcController", "TrajectoryGenerator"]
    assert environment["lock"] == {"file": "requirements/lock.txt", "sha256": lock_sha256(), "off_lock": {}}
    assert environment["versions"]["cvxpy"] == locked_versions()["cvxpy"] and environment["numpy_simd"]["baseline"]
    for model in ("CtcController", "TrajectoryGenerator"):
        for name in model_reference(model).files():
            assert (copy / model / name).read_bytes() == (REFERENCES_ROOT / model / name).read_bytes(), name


def test_bad_requests_exit_2(fmu_dir, tmp_path, capsys):
    assert main(["references", "--only", "Pid"]) == 2
    assert "unknown reference(s) ['Pid']" in capsys.readouterr().err
    assert main(["references", "--fmus", str(tmp_path)]) == 2
    assert "holds no build" in capsys.readouterr().err
