"""The SSP of the native FMI 3.0 FMUs (`export-ssp --fmus fmus/native-fmi3`): every XML valid
against the SSP 1.0 schema (FMI 3.0's Float64 and Int32 written as SSP 1.0's Real and Integer),
the system `orthoglide run` simulates; ecos runs it like `orthoglide run --exchange jacobi` of the
same FMUs, and the hosts that cannot load FMI 3.0 FMUs (libcosim, FMPy's simulate_ssp) are refused
before they start, with the reason (exit 2)."""

from __future__ import annotations

import os
import zipfile

import fmpy.ssp
import pytest
from fmpy import read_model_description
from fmpy.ssp.ssd import read_ssd
from lxml import etree

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from host_scenarios import CONTROLLERS, require_host, short_scenario
from orthoglide.analysis.compare import compare_files
from orthoglide.cli.app import main
from orthoglide.errors import HostUnsupported
from orthoglide.interop.hosts import run_host
from orthoglide.interop.ssp import SSP_TYPES, SspError, _format, _ssp_type, export_ssp, read_ssp
from orthoglide.simulation.scenarios import build_system
from test_hosts import TOLERANCE

SCHEMAS = {".ssd": "SystemStructureDescription.xsd", ".ssv": "SystemStructureParameterValues.xsd"}
SSP1_TYPES = {"Real", "Integer", "Boolean", "String", "Enumeration", "Binary"}
NS = {"ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues"}


@pytest.fixture(scope="module")
def fmi3_ssps(native_fmi3_fmu_dir, tmp_path_factory):
    folder = tmp_path_factory.mktemp("fmi3_ssp")
    return {c: export_ssp(short_scenario(c, native_fmi3_fmu_dir), folder / f"{c}.ssp", host="ecos")
            for c in CONTROLLERS}


def _schema(name: str) -> etree.XMLSchema:
    return etree.XMLSchema(file=os.path.join(os.path.dirname(fmpy.ssp.__file__), "schema", name))


def test_the_fmus_declare_fmi3_types(native_fmi3_fmu_dir):
    md = read_model_description(str(native_fmi3_fmu_dir / "GpcController.fmu"))
    assert md.fmiVersion == "3.0"
    assert {v.type for v in md.modelVariables} == {"Float64", "Int32", "String"}  # what the SSP must rename


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_every_xml_validates_against_the_ssp_1_0_schema(fmi3_ssps, controller):
    schemas = {suffix: _schema(name) for suffix, name in SCHEMAS.items()}
    with zipfile.ZipFile(fmi3_ssps[controller]) as zf:
        xmls = [n for n in zf.namelist() if os.path.splitext(n)[1] in SCHEMAS]
        assert sorted(xmls) == ["SystemStructure.ssd", "resources/controller.ssv", "resources/plant.ssv",
                                "resources/trajectory.ssv"]
        for name in xmls:
            root = etree.fromstring(zf.read(name))
            schema = schemas[os.path.splitext(name)[1]]
            assert schema.validate(root), (name, str(schema.error_log))
            typed = [e for e in root.iter() if isinstance(e.tag, str) and etree.QName(e).namespace in NS.values()
                     and etree.QName(e).localname not in ("Parameters", "Parameter", "ParameterSet", "Unit",
                                                          "BaseUnit", "Annotation")]
            assert typed and {etree.QName(e).localname for e in typed} <= SSP1_TYPES, name
    ssd = read_ssd(str(fmi3_ssps[controller]), validate=True)  # FMPy's check too (SSD and bound SSVs)
    assert [c.name for c in ssd.system.elements] == ["trajectory", "controller", "plant"]


def test_connectors_units_and_parameter_values_are_the_jacobi_scenario(fmi3_ssps, native_fmi3_fmu_dir):
    system = read_ssp(fmi3_ssps["gpc"])
    assert len(system.columns) == 27 and len(system.connections) == 12  # every Float64 output, as FMI 2.0
    spec, stop = build_system(short_scenario("gpc", native_fmi3_fmu_dir, exchange="jacobi"))
    for c in spec.components:
        assert {k: v for k, (_, v) in system.component(c.name).parameters.items()} == dict(c.parameters), c.name
    assert system.component("controller").parameters["loop_delay_steps"] == ("Integer", 1)
    assert system.component("plant").parameters["initial_x"][0] == "Real"
    assert system.stop_time == pytest.approx(stop)
    with zipfile.ZipFile(fmi3_ssps["gpc"]) as zf:
        plant = etree.fromstring(zf.read("resources/plant.ssv"))
    units = {p.get("name"): p.find("ssv:Real", NS).get("unit") for p in plant.iterfind(".//ssv:Parameter", NS)
             if p.find("ssv:Real", NS) is not None}
    assert units["initial_x"] == "m"


def test_every_fmi_type_has_its_ssp_1_0_type_or_is_refused():
    fmi3 = ["Float32", "Float64", "Int8", "UInt8", "Int16", "UInt16", "Int32", "UInt32", "Int64", "UInt64",
            "Boolean", "String", "Binary", "Enumeration"]
    assert {t: SSP_TYPES[t] for t in ("Float32", "Float64", "Int64", "UInt8", "Boolean", "String", "Binary")} == {
        "Float32": "Real", "Float64": "Real", "Int64": "Integer", "UInt8": "Integer", "Boolean": "Boolean",
        "String": "String", "Binary": "Binary"}
    assert {_ssp_type(t, "x") for t in fmi3 + ["Real", "Integer"]} <= SSP1_TYPES
    with pytest.raises(SspError, match="x is an FMI Clock, which SSP 1.0 has no type for"):
        _ssp_type("Clock", "x")
    assert _format("Integer", 2**31 - 1, "p") == "2147483647"
    with pytest.raises(SspError, match=r"p = 2147483648 is outside SSP 1.0's Integer range"):
        _format("Integer", 2**31, "p")
    with pytest.raises(SspError, match="p = nan is not finite"):
        _format("Real", float("nan"), "p")


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_ecos_runs_the_fmi3_ssp_like_our_jacobi_master(fmi3_ssps, native_fmi3_fmu_dir, controller, tmp_path):
    require_host("ecos")
    from orthoglide.simulation.runner import run_scenario

    reference = tmp_path / "jacobi.csv"  # orthoglide run --exchange jacobi --fmus fmus/native-fmi3
    run_scenario(short_scenario(controller, native_fmi3_fmu_dir, exchange="jacobi"), reference)
    out = tmp_path / "ecos.csv"
    run_host("ecos", fmi3_ssps[controller], out=out, timeout=120, clean=True)
    rows = compare_files(out, reference, **TOLERANCE["ecos"])
    failed = [(r.column, r.max_abs_deviation, r.at_time) for r in rows if not r.ok]
    assert not failed, failed
    assert len(rows) == 27


LIBCOSIM_WHY, FMPY_WHY = "loads FMI 1.0 and 2.0 FMUs only", "instantiates every FMU that is not FMI 1.0 as an FMI 2.0 one"


@pytest.mark.parametrize("host, why, clean", [("libcosim", LIBCOSIM_WHY, False), ("libcosim", LIBCOSIM_WHY, True),
                                              ("fmpy-ssp", FMPY_WHY, False)])  # FMPy has no --clean-env
def test_a_host_that_cannot_load_fmi3_is_refused_before_it_starts(fmi3_ssps, host, why, clean, tmp_path, capsys):
    out = tmp_path / "out.csv"
    argv = ["host-run", "--host", host, str(fmi3_ssps["gpc"]), "--out", str(out), *(["--clean-env"] if clean else [])]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"orthoglide host-run: error: {host}: cannot run FMI 3.0 FMUs (GpcController.fmu, "
                          "OrthoglidePlant.fmu, TrajectoryGenerator.fmu): "), err
    assert why in err and "use --host ecos" in err and "Traceback" not in err and len(err.splitlines()) == 1
    assert not out.exists()
    with pytest.raises(HostUnsupported):
        run_host(host, fmi3_ssps["gpc"])


@pytest.mark.parametrize("host", ["libcosim", "fmpy-ssp"])
def test_export_ssp_for_such_a_host_is_refused(native_fmi3_fmu_dir, host, tmp_path, capsys):
    out = tmp_path / "x.ssp"
    assert main(["export-ssp", "--fmus", str(native_fmi3_fmu_dir), "--host", host, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"orthoglide export-ssp: error: --host {host}: cannot run FMI 3.0 FMUs"), err
    assert not out.exists() and list(tmp_path.iterdir()) == []
