"""Self-containment of both flavours: the SSP of the native FMUs, and that of the pythonfmu FMUs,
runs in ecos and in libcosim with a clean environment (as ``env -i``: no LD_PRELOAD, PYTHONHOME or
PYTHONPATH, no Python on PATH; libcosim through its C library in a C host, no Python in the
process) and equals `orthoglide run --exchange jacobi` of the pythonfmu FMUs, within each host's
tolerance (see test_hosts.py)."""

from __future__ import annotations

import os

import numpy as np
import pytest

from host_scenarios import CONTROLLERS, require_host, short_scenario
from orthoglide.analysis.compare import compare_files
from orthoglide.interop.hosts import HostError, run_host
from orthoglide.interop.hosts.common import clean_environment
from orthoglide.interop.ssp import export_ssp
from test_hosts import TOLERANCE

CLEAN_HOSTS = ("ecos", "libcosim")


@pytest.fixture(scope="session")
def native_ssps(native_fmu_dir, fmu_dir, tmp_path_factory):
    """controller -> SSP of the native FMUs for a Jacobi host (same scenario as host_cases)."""
    folder = tmp_path_factory.mktemp("native_ssps")
    return {c: export_ssp(short_scenario(c, native_fmu_dir), folder / f"{c}_native.ssp", host="ecos")
            for c in CONTROLLERS}


def test_clean_environment_has_nothing_of_python(tmp_path):
    env = clean_environment([tmp_path])
    assert env == {"PATH": str(tmp_path)}
    (tmp_path / "python3").write_text("")
    with pytest.raises(HostError, match="a Python is on PATH"):
        clean_environment([tmp_path])


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("host", CLEAN_HOSTS)
def test_native_ssp_in_a_clean_environment_matches_our_jacobi_master(host, controller, native_ssps, host_cases,
                                                                     tmp_path):
    require_host(host)
    _, reference = host_cases[controller]  # orthoglide run --exchange jacobi, pythonfmu FMUs
    out = tmp_path / f"{host}_{controller}.csv"
    run = run_host(host, native_ssps[controller], out=out, timeout=120, clean=True)
    assert any("clean environment" in note for note in run.notes)
    rows = compare_files(out, reference, **TOLERANCE[host])
    failed = [(r.column, r.max_abs_deviation, r.at_time) for r in rows if not r.ok]
    assert not failed, failed
    assert len(rows) == 27


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("host", CLEAN_HOSTS)
def test_pythonfmu_ssp_in_a_clean_environment_matches_our_jacobi_master(host, controller, host_cases, tmp_path):
    """The pythonfmu SSP needs no LD_PRELOAD, PYTHONHOME or PYTHONPATH either: the FMUs' shim loads
    the libpython they were built against and starts it with the build's virtual environment. In
    ecos, and in libcosim's C host with no Python in the process, it equals our Jacobi master."""
    require_host(host)
    ssp, reference = host_cases[controller]
    out = tmp_path / f"{host}_{controller}.csv"
    run = run_host(host, ssp, out=out, timeout=120, clean=True)
    assert any("clean environment" in note for note in run.notes)
    rows = compare_files(out, reference, **TOLERANCE[host])
    failed = [(r.column, r.max_abs_deviation, r.at_time) for r in rows if not r.ok]
    assert not failed, failed
    assert len(rows) == 27


def test_fmpy_is_no_clean_host(native_ssps):
    with pytest.raises(HostError, match="needs a host without Python"):
        run_host("fmpy-ssp", native_ssps["ctc"], clean=True)


@pytest.mark.parametrize("host, option, message", [
    ("fmpy-ssp", "--clean-env", "--clean-env needs a host without Python: ecos or libcosim (FMPy is Python)"),
    ("fmpy-ssp", "--proxy", "--proxy is only available with --host ecos (FMPy has no out-of-process mode)"),
    ("libcosim", "--proxy", "--proxy is only available with --host ecos")])
def test_an_option_the_host_lacks_is_a_usage_error(native_ssps, host, option, message, tmp_path, capsys):
    from orthoglide.cli import main

    out = tmp_path / "out.csv"
    assert main(["host-run", "--host", host, str(native_ssps["ctc"]), "--out", str(out), option]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"orthoglide host-run: error: {host}: {message}") and "Traceback" not in err, err
    assert not out.exists()


def test_no_python_variable_leaks_into_the_host(native_ssps, monkeypatch):
    require_host("ecos")
    monkeypatch.setenv("PYTHONPATH", "/nonexistent")
    monkeypatch.setenv("LD_PRELOAD", "/nonexistent/libpython.so")
    run = run_host("ecos", native_ssps["gpc"], timeout=120, clean=True)  # a preload that fails would abort
    assert run.data.shape[0] == 41 and "LD_PRELOAD" in os.environ


def test_ecos_logs_exactly_the_columns_the_driver_reads(native_ssps, monkeypatch):
    """The CSV configuration (--csvConfig) makes ecos write the iteration counter, the time and the
    one column per output that the driver reports (the delivered input for a connected output):
    nothing more (ecos's default is every variable of every FMU), nothing less."""
    require_host("ecos")
    from orthoglide.interop.hosts import ecos
    from orthoglide.interop.ssp import read_ssp

    system = read_ssp(native_ssps["gpc"])
    logged = ecos.logged_columns(system)
    assert len(logged) == len(system.columns) == 27
    fed = {f"{s}.{sv}": f"{d}.{dv}" for s, sv, d, dv in system.connections}
    assert logged[system.columns.index("controller.force_1")] == "plant.force_1"
    assert all(c not in fed or logged[j] == fed[c] for j, c in enumerate(system.columns))
    written = []
    read_csv = ecos._read_csv
    monkeypatch.setattr(ecos, "_read_csv", lambda path: written.append(read_csv(path)[0]) or read_csv(path))
    before = os.sched_getaffinity(0)
    run = run_host("ecos", native_ssps["gpc"], timeout=120, clean=True)
    assert os.sched_getaffinity(0) == before  # the pinning of the host did not stay on this thread
    assert any("--noParallel" in n for n in run.notes) and "--csvConfig" in run.command
    assert run.command[run.command.index("--path") + 1].endswith("system")  # the SSP unpacked by the driver
    [names] = written
    assert names[:2] == ["iterations", "time"]
    assert sorted(names[2:]) == sorted(logged)


def test_ecos_fails_clearly_when_its_csv_lacks_a_column_the_driver_reads(native_ssps, monkeypatch):
    require_host("ecos")
    from orthoglide.interop.hosts import ecos

    config = ecos.csv_config
    monkeypatch.setattr(ecos, "csv_config", lambda columns: config([c for c in columns if c != "plant.q_2"]))
    with pytest.raises(HostError, match=r"lacks column\(s\) \['plant.q_2'\]"):
        run_host("ecos", native_ssps["gpc"], timeout=120, clean=True)


def test_libcosim_c_host_gives_the_same_table_on_one_cpu_and_on_all(native_ssps, tmp_path):
    """The C host keeps itself on one CPU by default (libcosim's worker pool hands every step to
    another core otherwise); the values do not depend on it, to the bit, and the table it writes
    is the documented one (magic, rows, columns, little-endian float64)."""
    require_host("libcosim")
    from orthoglide.interop.hosts.common import run_process
    from orthoglide.interop.hosts.libcosim import c_host, read_table
    from orthoglide.interop.ssp import read_ssp

    columns = read_ssp(native_ssps["rgpc"]).columns
    tables = {}
    for mode in ((), ("--all-cpus",)):
        out = tmp_path / f"{'all' if mode else 'one'}.bin"
        run_process("libcosim", [str(c_host()), *mode, str(native_ssps["rgpc"]), "2500000", "40", str(out), *columns],
                    tmp_path, clean_environment(), timeout=120)
        raw = out.read_bytes()
        assert raw[:8] == b"OGTABLE1" and len(raw) == 24 + 8 * 41 * 27
        tables[mode] = read_table(out)
    assert tables[()].shape == (41, 27)
    np.testing.assert_array_equal(tables[()], tables[("--all-cpus",)])
    q1 = tables[()][:, columns.index("plant.q_1")]
    assert np.all(np.abs(q1 - q1[0]) < 0.05) and np.all(np.isfinite(tables[()]))


def test_libcosim_result_table_is_checked(tmp_path):
    from orthoglide.interop.hosts.libcosim import read_table

    bad = tmp_path / "bad.bin"
    bad.write_bytes(b"not a table at all, really not")
    with pytest.raises(HostError, match="not a result table"):
        read_table(str(bad))
    bad.write_bytes(b"OGTABLE1" + (2).to_bytes(8, "little") + (3).to_bytes(8, "little") + b"\0" * 40)
    with pytest.raises(HostError, match="64 bytes for 2 x 3"):
        read_table(bad)


def test_the_ssp_carries_the_native_fmus_with_their_entries_stored(native_ssps, native_fmu_dir):
    """Hosts unzip every FMU at each run: the SSP stores the native FMUs' entries uncompressed (as
    pythonfmu packs its FMUs), with the same names, order and bytes as the built FMUs."""
    import io
    import zipfile

    with zipfile.ZipFile(native_ssps["gpc"]) as ssp:
        for name in ("TrajectoryGenerator", "GpcController", "OrthoglidePlant"):
            inner = ssp.getinfo(f"resources/{name}.fmu")
            assert inner.compress_type == zipfile.ZIP_STORED
            with zipfile.ZipFile(io.BytesIO(ssp.read(inner))) as packed, \
                    zipfile.ZipFile(native_fmu_dir / f"{name}.fmu") as built:
                assert [e.filename for e in packed.infolist()] == [e.filename for e in built.infolist()]
                assert all(e.compress_type == zipfile.ZIP_STORED for e in packed.infolist())
                for entry in built.infolist():
                    assert packed.read(entry.filename) == built.read(entry), entry.filename
                    assert packed.getinfo(entry.filename).external_attr == entry.external_attr


@pytest.mark.parametrize("host", CLEAN_HOSTS)
def test_all_cpus_gives_the_same_result_as_one_cpu(host, native_ssps, tmp_path):
    """``host-run --all-cpus`` lets the host spread over every CPU: the same values, to the bit,
    and the side-car and notes say which way it ran."""
    import json

    from orthoglide.cli.app import main

    require_host(host)
    default = run_host(host, native_ssps["gpc"], timeout=120, clean=True)
    out = tmp_path / f"{host}_all.csv"
    assert main(["host-run", "--host", host, str(native_ssps["gpc"]), "--clean-env", "--all-cpus",
                 "--out", str(out)]) == 0
    spread = run_host(host, native_ssps["gpc"], timeout=120, clean=True, all_cpus=True)
    np.testing.assert_array_equal(default.data, spread.data)
    assert any("every CPU" in note for note in spread.notes)
    assert not any("every CPU" in note for note in default.notes)
    assert json.loads(out.with_name(out.name + ".json").read_text())["all_cpus"] is True


def test_libcosim_c_host_steps_inline_on_one_cpu(native_ssps, tmp_path):
    """On one CPU the C host answers get_nprocs() with 1 (its affinity), so libcosim's worker pool
    has no thread and the slaves step inline: a handful of voluntary context switches for 2000
    steps, against two per step with the pool (--all-cpus on a machine of several CPUs)."""
    require_host("libcosim")
    import subprocess

    from orthoglide.interop.hosts.libcosim import c_host
    from orthoglide.interop.ssp import read_ssp

    columns = read_ssp(native_ssps["ctc"]).columns

    def switches(*mode: str) -> int:
        child = subprocess.Popen([str(c_host()), *mode, str(native_ssps["ctc"]), "2500000", "2000",
                                  str(tmp_path / "out.bin"), *columns], env=clean_environment(), cwd=tmp_path)
        _, status, usage = os.wait4(child.pid, 0)
        assert status == 0
        return usage.ru_nvcsw

    assert "get_nprocs" in subprocess.run(["nm", "-D", "--defined-only", str(c_host())], capture_output=True,
                                          text=True, check=True).stdout
    inline = switches()
    assert inline < 200
    if len(os.sched_getaffinity(0)) > 1:
        assert switches("--all-cpus") > 2000  # the pool's hand-off, which the default avoids
