"""The SSP export: schema-valid, self-contained, and exactly the system `orthoglide run` simulates
with the exchange of the host it targets."""

from __future__ import annotations

import argparse
import zipfile
from pathlib import Path

import pytest
from fmpy.ssp.ssd import read_ssd

from host_scenarios import short_scenario
from orthoglide.simulation.scenarios import build_system
from orthoglide.interop.ssp import HOSTS, SspError, export_ssp, read_ssp

UNITS = {"q_ref_preview": "m", "q_meas": "m", "qd_meas": "m/s", "force": "N"}


@pytest.fixture(scope="module")
def gpc_ssp(fmu_dir, tmp_path_factory):
    return export_ssp(short_scenario("gpc", fmu_dir), tmp_path_factory.mktemp("ssp") / "gpc.ssp", host="ecos")


def test_validates_against_the_ssp_schema(gpc_ssp):
    ssd = read_ssd(str(gpc_ssp), validate=True)
    assert ssd.version == "1.0"
    assert [c.name for c in ssd.system.elements] == ["trajectory", "controller", "plant"]


def test_contains_the_fmus_and_one_bound_parameter_set_per_component(gpc_ssp):
    with zipfile.ZipFile(gpc_ssp) as zf:
        names = set(zf.namelist())
    assert {"resources/TrajectoryGenerator.fmu", "resources/GpcController.fmu",
            "resources/OrthoglidePlant.fmu"} <= names
    ssd = read_ssd(str(gpc_ssp), validate=True)
    for component in ssd.system.elements:
        assert component.source in names
        (binding,) = component.parameterBindings
        assert binding.source == f"resources/{component.name}.ssv" and binding.source in names
        (pset,) = binding.parameterValues
        assert pset.name == "default" and pset.parameters


def test_parameter_values_are_the_jacobi_scenario(gpc_ssp, fmu_dir):
    spec, stop = build_system(short_scenario("gpc", fmu_dir, exchange="jacobi"))
    system = read_ssp(gpc_ssp)
    for c in spec.components:
        bound = {k: v for k, (_, v) in system.component(c.name).parameters.items()}
        assert bound == dict(c.parameters), c.name
    assert system.component("controller").parameters["loop_delay_steps"] == ("Integer", 1)
    assert system.component("trajectory").parameters["preview_steps"] == ("Integer", 11)
    assert system.stop_time == pytest.approx(stop) and system.step_size == 2.5e-3
    assert system.export["exchange"] == "jacobi" and system.export["host"] == "ecos"


def test_connections_with_units(gpc_ssp):
    ssd = read_ssd(str(gpc_ssp), validate=True)
    assert len(ssd.system.connections) == 12
    with zipfile.ZipFile(gpc_ssp) as zf:
        from lxml import etree

        root = etree.fromstring(zf.read("SystemStructure.ssd"))
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
          "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon"}
    unit = {}
    for comp in root.iterfind(".//ssd:Component", ns):
        for con in comp.iterfind("ssd:Connectors/ssd:Connector", ns):
            real = con.find("ssc:Real", ns)
            unit[(comp.get("name"), con.get("name"))] = None if real is None else real.get("unit")
    defined = {u.get("name") for u in root.iterfind("ssd:Units/ssc:Unit", ns)}
    for c in ssd.system.connections:
        a, b = unit[(c.startElement, c.startConnector)], unit[(c.endElement, c.endConnector)]
        assert a == b == UNITS[c.endConnector.rsplit("_", 1)[0]], (c.startConnector, a, b)
        assert a in defined


@pytest.mark.parametrize("host", HOSTS)
def test_every_host_gets_the_jacobi_designs_unless_overridden(fmu_dir, tmp_path, host):
    system = read_ssp(export_ssp(short_scenario("ctc", fmu_dir), tmp_path / "a.ssp", host=host))
    assert system.component("controller").parameters["loop_delay_steps"][1] == 1
    forced = short_scenario("gpc", fmu_dir, params={"controller.loop_delay_steps": 0})
    system = read_ssp(export_ssp(forced, tmp_path / "b.ssp", host=host))
    assert system.component("controller").parameters["loop_delay_steps"][1] == 0


def test_bad_requests_are_refused(fmu_dir, tmp_path):
    with pytest.raises(SspError, match="supported"):
        export_ssp(short_scenario("gpc", fmu_dir), tmp_path / "x.ssp", host="simulink")
    with pytest.raises(SspError, match=r"\.ssp"):
        export_ssp(short_scenario("gpc", fmu_dir), tmp_path / "x.zip")
    (tmp_path / "junk.ssp").write_bytes(b"not a zip")
    with pytest.raises(SspError, match="not a zip"):
        read_ssp(tmp_path / "junk.ssp")


def test_export_ssp_command(fmu_dir, tmp_path, capsys):
    from orthoglide.cli.hosts import add_export_ssp_parser

    parser = argparse.ArgumentParser(prog="orthoglide")
    add_export_ssp_parser(parser.add_subparsers(dest="command"))
    out = tmp_path / "cli.ssp"
    args = parser.parse_args(["export-ssp", "--controller", "rgpc", "--max-acceleration", "2", "--stop-time",
                              "0.05", "--fmus", str(fmu_dir), "--host", "libcosim", "--out", str(out)])
    assert args.func(args) == 0
    system = read_ssp(out)
    assert system.export["host"] == "libcosim"
    assert system.component("controller").source == "resources/RgpcController.fmu"
    assert "--exchange" not in parser.format_help()


def test_the_same_fmus_give_the_same_ssp_bytes(fmu_dir, tmp_path, monkeypatch):
    """Exported twice, 2 s apart, under another time zone and umask, the FMU files touched in
    between: the same bytes, every entry dated like the newest entry of the FMUs, mode 0644."""
    import os
    import shutil
    import time

    from orthoglide.interop.ssp_archive import newest_entry_date

    folder = shutil.copytree(fmu_dir, tmp_path / "fmus")
    first = export_ssp(short_scenario("gpc", folder), tmp_path / "a.ssp", host="ecos").read_bytes()
    time.sleep(2)
    for fmu in folder.glob("*.fmu"):
        os.utime(fmu)
    monkeypatch.setenv("TZ", "Asia/Kolkata")
    time.tzset()
    old_mask = os.umask(0o077)
    try:
        second = export_ssp(short_scenario("gpc", folder), tmp_path / "b.ssp", host="ecos")
    finally:
        os.umask(old_mask)
        monkeypatch.undo()
        time.tzset()
    assert second.read_bytes() == first
    with zipfile.ZipFile(second) as zf:
        fmus = [tmp_path / "fmus" / Path(n).name for n in zf.namelist() if n.endswith(".fmu")]
        assert {tuple(i.date_time) for i in zf.infolist()} == {newest_entry_date(fmus)}
        assert {i.external_attr >> 16 for i in zf.infolist()} == {0o100644}
