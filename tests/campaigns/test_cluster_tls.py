"""The Monte Carlo campaign on a real Dask cluster with mutual TLS (``dask scheduler --protocol tls``
and ``dask worker`` with certificates of a throwaway CA, on 127.0.0.1 only), through its command
line: the same samples as on the LocalCluster, clients without the right certificate refused
quickly and clearly, a stopped client resumed over TLS; and the checks of the client's TLS files
before it connects."""

from __future__ import annotations

import json
import shlex
import signal
import socket
import ssl
import subprocess
import sys
from pathlib import Path

import pytest
from tls_certificates import Authority

from orthoglide.campaigns.montecarlo.store import finished_keys
from orthoglide.cli import main

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="process groups and signals are POSIX")

OUTPUTS = ("samples.csv", "failures.csv", "summary.csv", "claims.csv", "claims_per_sample.csv", "SUMMARY.md",
           "boxplots.png")
REFUSAL_S = 60  # a refused client exits well within this (it must not hang) [s]


def _argv(samples: int, fmu_dir: Path, out: Path, *extra: str) -> list[str]:
    return ["--samples", str(samples), "--controllers", "ctc", "--seed", "5", "--fmus", str(fmu_dir),
            "--out", str(out), "--cluster-timeout", "30", *extra]


def _refused_without_traceback(processes, name: str, *phrases: str) -> str:
    _, err = processes.output(name)
    assert "Traceback" not in err and "cannot connect" not in err, err  # not read as a scheduler that is down
    for phrase in phrases:
        assert phrase in err, err
    return err


def _handshake_alert(address: str, context: ssl.SSLContext) -> str:
    """The TLS alert with which the scheduler ends a handshake (TLS 1.3 sends it after the client's Finished)."""
    host, port = address.split("://", 1)[1].rsplit(":", 1)
    with socket.create_connection((host, int(port)), timeout=10) as raw:
        with context.wrap_socket(raw, server_hostname=host) as tls:
            try:
                tls.recv(1)
            except ssl.SSLError as err:
                return err.reason
    return "none"


def _listening(pid: int) -> set[tuple[str, int]]:
    """(address, port) of every listening TCP socket of process ``pid`` and its children (a nanny's worker)."""
    import psutil

    parent = psutil.Process(pid)
    return {(c.laddr.ip, c.laddr.port) for p in (parent, *parent.children(recursive=True))
            for c in p.net_connections(kind="inet") if c.status == psutil.CONN_LISTEN}


def test_a_campaign_over_mutual_tls_refusals_and_resume(dask_processes, fmu_dir, native_fmu_dir, tmp_path):
    from distributed.security import Security

    ca, other = Authority(tmp_path / "ca"), Authority(tmp_path / "other-ca", "another CA")
    client, intruder = ca.issue("client"), other.issue("intruder")
    address, scheduler = dask_processes.scheduler(tls=ca.issue("scheduler").options())
    workers = [dask_processes.worker(address, name, tls=ca.issue(name).options()) for name in ("w1", "w2")]
    dask_processes.wait_for_workers(address, {"w1", "w2"}, security=Security(
        tls_ca_file=str(client.ca_file), tls_client_cert=str(client.cert), tls_client_key=str(client.key),
        require_encryption=True))

    # every process listens on the loopback only (the TLS port, and the HTTP server that --no-dashboard leaves)
    for proc in (scheduler, *workers):
        listening = _listening(proc.pid)
        assert listening and {host for host, _ in listening} == {"127.0.0.1"}, listening

    # the scheduler asks every client for a certificate of its CA: without one the handshake fails
    bare = ssl.create_default_context(cafile=str(ca.ca_file))
    bare.check_hostname = False
    assert _handshake_alert(address, bare) == "TLSV13_ALERT_CERTIFICATE_REQUIRED"

    # refusals, all at once: a plain tcp:// client, no certificate, a certificate of another CA (with
    # the cluster's CA, or with its own, which does not sign the scheduler's)
    port = address.rsplit(":", 1)[1]
    runs = {"plain": ["--scheduler", f"tcp://127.0.0.1:{port}"],
            "no-certificate": ["--scheduler", address, "--tls-ca-file", str(ca.ca_file)],
            "foreign-cert": ["--scheduler", address, "--tls-ca-file", str(ca.ca_file), "--tls-cert", str(intruder.cert),
                             "--tls-key", str(intruder.key)],
            "foreign-ca": ["--scheduler", address, *intruder.options()]}
    started = {name: dask_processes.campaign(_argv(2, fmu_dir, tmp_path / name, *extra), name)
               for name, extra in runs.items()}
    for name, run in started.items():
        assert run.wait(timeout=REFUSAL_S) == 2, dask_processes.output(name)
        assert not finished_keys(tmp_path / name)
    _refused_without_traceback(dask_processes, "plain", "the scheduler refused this client: it requires TLS",
                               f"use --scheduler {address}")
    _refused_without_traceback(dask_processes, "no-certificate", "the client needs --tls-ca-file, --tls-cert and "
                               "--tls-key (missing: --tls-cert, --tls-key")
    _refused_without_traceback(dask_processes, "foreign-cert", "the scheduler refused the client's certificate in the "
                               "TLS handshake (alert TLSV1_ALERT_UNKNOWN_CA)", str(intruder.cert))
    _refused_without_traceback(dask_processes, "foreign-ca", "the scheduler's certificate is not signed by the CA of "
                               f"--tls-ca-file = {str(other.ca_file)!r}")

    # the campaign over TLS, its settings from a cluster file (paths relative to it), equals the LocalCluster's
    n = 60
    settings = tmp_path / "cluster.json"
    settings.write_text(json.dumps({"scheduler": address, "tls_ca_file": "ca/ca.pem", "tls_cert": "ca/client.pem",
                                    "tls_key": "ca/client-key.pem"}))
    reference, local = tmp_path / "reference", tmp_path / "local"
    tls_run = dask_processes.campaign(_argv(n, fmu_dir, reference, "--config", str(settings)), "reference")
    assert tls_run.wait(timeout=180) == 0, dask_processes.output("reference")
    assert "on 2 worker(s)" in dask_processes.output("reference")[0]
    local_run = dask_processes.campaign(_argv(n, fmu_dir, local, "--workers", "2"), "local")
    assert local_run.wait(timeout=180) == 0, dask_processes.output("local")
    assert (reference / "samples.csv").read_bytes() == (local / "samples.csv").read_bytes()

    # SIGTERM to the client over TLS, then the resume command it prints: the same files
    stopped = tmp_path / "stopped"
    run = dask_processes.campaign(_argv(n, fmu_dir, stopped, "--scheduler", address, *client.options()), "stopped")
    dask_processes.wait_until(lambda: len(finished_keys(stopped)) >= 3, 120, "3 finished tasks")
    run.send_signal(signal.SIGTERM)
    assert run.wait(timeout=60) == 128 + signal.SIGTERM
    _, err = dask_processes.output("stopped")
    assert "stopped by SIGTERM" in err and "Traceback" not in err, err
    done = len(finished_keys(stopped))
    assert 3 <= done < n, "the campaign ended before SIGTERM"
    command = shlex.split(err.split("resume with:", 1)[1].strip().splitlines()[0])
    assert command[-1] == "--resume" and command[command.index("--tls-cert") + 1] == str(client.cert)
    resumed = subprocess.run([str(Path(sys.executable).parent / "orthoglide"), *command[1:]], capture_output=True,
                             text=True, timeout=180)
    assert resumed.returncode == 0, resumed.stderr
    assert f"{done} resumed" in resumed.stdout
    for name in OUTPUTS:
        assert (stopped / name).read_bytes() == (reference / name).read_bytes(), name


@pytest.fixture(scope="module")
def authority(tmp_path_factory):
    return Authority(tmp_path_factory.mktemp("tls") / "ca")


@pytest.mark.parametrize("case, message", [
    ("missing", "--tls-cert = '{folder}/absent.pem': cannot read it (No such file or directory)"),
    ("folder", "--tls-key = '{folder}': cannot read it (Is a directory)"),
    ("not-pem", "--tls-ca-file = '{folder}/not-pem.txt' holds no PEM certificate"),
    ("other-key", "--tls-key = '{folder}/other-key.pem' is not the key of --tls-cert = '{folder}/client.pem' "
                  "(their public keys differ)"),
    ("expired", "--tls-cert = '{folder}/expired.pem': the certificate (CN=expired) expired on "),
    ("no-tls-scheduler", "--tls-ca-file, --tls-cert, --tls-key given but --scheduler = 'tcp://127.0.0.1:1' is not "
                         "TLS: use --scheduler tls://127.0.0.1:1"),
    ("no-scheduler", "--tls-ca-file, --tls-cert, --tls-key need --scheduler tls://HOST:PORT"),
    ("config-key", "unknown key(s) ['tls_password']; allowed: scheduler, tls_ca_file"),
])
def test_bad_tls_files_are_usage_errors_named_before_connecting(case, message, authority, fmu_dir, native_fmu_dir,
                                                                tmp_path, capsys):
    folder = authority.folder
    good = authority.issue("client")
    files = {"ca_file": good.ca_file, "cert": good.cert, "key": good.key}
    scheduler = ["--scheduler", "tls://127.0.0.1:1"]  # nothing listens there: no check may get so far
    if case == "missing":
        files["cert"] = folder / "absent.pem"
    elif case == "folder":
        files["key"] = folder
    elif case == "not-pem":
        files["ca_file"] = folder / "not-pem.txt"
        files["ca_file"].write_text("not a certificate\n")
    elif case == "other-key":
        files["key"] = authority.issue("other").key
    elif case == "expired":
        expired = authority.issue("expired", valid_days=-1)
        files["cert"], files["key"] = expired.cert, expired.key
    elif case == "no-tls-scheduler":
        scheduler = ["--scheduler", "tcp://127.0.0.1:1"]
    elif case == "no-scheduler":
        scheduler = []
    options = ["--tls-ca-file", str(files["ca_file"]), "--tls-cert", str(files["cert"]), "--tls-key", str(files["key"])]
    if case == "config-key":
        (tmp_path / "cluster.json").write_text(json.dumps({"scheduler": "tls://127.0.0.1:1", "tls_password": "x"}))
        options = ["--config", str(tmp_path / "cluster.json")]
    code = main(["campaign", "montecarlo", *_argv(1, fmu_dir, tmp_path / "out"), *scheduler, *options])
    err = capsys.readouterr().err
    assert code == 2 and message.format(folder=folder) in err and "Traceback" not in err, err
