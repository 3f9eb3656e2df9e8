"""A Dask cluster as a user starts one: ``dask scheduler`` and ``dask worker`` as separate processes,
each listening on 127.0.0.1 only on a free port, each in its own process group, all stopped by
their id when the test ends, whether it passed or not. (``--no-dashboard`` still leaves each
process an HTTP server, on every interface unless ``--dashboard-address`` says otherwise: it is
bound to 127.0.0.1 too.)"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

BIN = Path(sys.executable).parent
LOOPBACK_HTTP = "127.0.0.1:0"  # the HTTP server of a Dask process (health, info pages): loopback, a free port
START_TIMEOUT_S = 60.0  # a loaded 2-core machine starts a Dask process in a few seconds


class DaskProcesses:
    """Starts Dask processes and the campaign's command line; remembers every process it started."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.started: list[subprocess.Popen] = []

    def spawn(self, argv: list[str], name: str, env: dict | None = None, **kwargs) -> subprocess.Popen:
        """Start ``argv`` in a new process group (its pid is the group id), output to ``name``.log."""
        log = open(self.folder / f"{name}.log", "wb")
        try:
            proc = subprocess.Popen(argv, stdout=kwargs.pop("stdout", log), stderr=kwargs.pop("stderr", log),
                                    stdin=subprocess.DEVNULL, start_new_session=True,
                                    env={**os.environ, **(env or {})}, cwd=self.folder, **kwargs)
        finally:
            log.close()
        self.started.append(proc)
        return proc

    def log(self, name: str) -> str:
        path = self.folder / f"{name}.log"
        return path.read_text(errors="replace") if path.exists() else ""

    def scheduler(self, name: str = "scheduler", tls: list[str] | None = None) -> tuple[str, subprocess.Popen]:
        """A ``dask scheduler`` on 127.0.0.1 and a free port; its address once it listens. ``tls``: its
        ``--tls-*`` options (it then speaks TLS only)."""
        info = self.folder / f"{name}.json"
        protocol = ["--protocol", "tls", *tls] if tls else []
        proc = self.spawn([str(BIN / "dask"), "scheduler", "--host", "127.0.0.1", "--port", "0",
                           "--no-dashboard", "--dashboard-address", LOOPBACK_HTTP, "--scheduler-file", str(info),
                           *protocol], name)
        deadline = time.monotonic() + START_TIMEOUT_S
        while (address := self._written_address(info)) is None:
            if proc.poll() is not None or time.monotonic() > deadline:
                raise RuntimeError(f"dask scheduler did not start:\n{self.log(name)}")
            time.sleep(0.05)
        assert address.startswith(("tls" if tls else "tcp") + "://127.0.0.1:"), address
        return address, proc

    @staticmethod
    def _written_address(info: Path) -> str | None:
        """The address in the scheduler file once it is whole (Dask writes it in place: a loaded
        machine can show it empty or cut)."""
        try:
            return json.loads(info.read_text())["address"]
        except (OSError, ValueError, KeyError):
            return None

    def worker(self, address: str, name: str, python: str | None = None,
               env: dict | None = None, tls: list[str] | None = None) -> subprocess.Popen:
        """A ``dask worker`` (nanny + one worker process, one thread) on 127.0.0.1, named ``name``;
        ``tls``: its ``--tls-*`` options."""
        command = [python, "-m", "distributed.cli.dask_worker"] if python else [str(BIN / "dask"), "worker"]
        local = self.folder / f"{name}-space"
        local.mkdir(exist_ok=True)
        return self.spawn([*command, address, "--host", "127.0.0.1", "--nthreads", "1", "--nworkers", "1",
                           "--no-dashboard", "--dashboard-address", LOOPBACK_HTTP, "--name", name,
                           "--local-directory", str(local),
                           "--death-timeout", "60", *(tls or [])], name, env=env)

    def wait_for_workers(self, address: str, names: set[str], security=None) -> dict[str, str]:
        """Wait until the workers ``names`` joined the scheduler; name -> worker address."""
        from distributed import Client

        deadline = time.monotonic() + START_TIMEOUT_S
        with Client(address, timeout=START_TIMEOUT_S, security=security) as client:
            while True:
                workers = client.scheduler_info(n_workers=-1)["workers"]
                found = {w["name"]: addr for addr, w in workers.items() if w["name"] in names}
                if set(found) == names:
                    return found
                if time.monotonic() > deadline:
                    raise RuntimeError(f"workers {sorted(names - set(found))} did not join {address}")
                time.sleep(0.1)

    def campaign(self, argv: list[str], name: str) -> subprocess.Popen:
        """``orthoglide campaign montecarlo ARGV`` in its own process group (stdout, stderr to files)."""
        out, err = open(self.folder / f"{name}.out", "wb"), open(self.folder / f"{name}.err", "wb")
        try:
            return self.spawn([str(BIN / "orthoglide"), "campaign", "montecarlo", *argv], name, stdout=out,
                              stderr=err)
        finally:
            out.close()
            err.close()

    def output(self, name: str) -> tuple[str, str]:
        return ((self.folder / f"{name}.out").read_text(), (self.folder / f"{name}.err").read_text())

    @staticmethod
    def wait_until(condition, timeout: float, what: str, poll: float = 0.02):
        """Poll ``condition()`` until true (its value is returned) or fail after ``timeout`` seconds."""
        deadline = time.monotonic() + timeout
        while True:
            value = condition()
            if value:
                return value
            if time.monotonic() > deadline:
                raise AssertionError(f"timed out after {timeout:g} s waiting for {what}")
            time.sleep(poll)

    @staticmethod
    def kill(proc: subprocess.Popen, sig: int = signal.SIGKILL) -> None:
        """Send ``sig`` to the process group of ``proc`` (a nanny and its worker die together)."""
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            pass

    def stop_all(self) -> None:
        """SIGTERM every process group started, then SIGKILL what is left after 10 s."""
        for proc in self.started:
            if proc.poll() is None:
                self.kill(proc, signal.SIGTERM)
        deadline = time.monotonic() + 10.0
        for proc in self.started:
            try:
                proc.wait(timeout=max(deadline - time.monotonic(), 0.1))
            except subprocess.TimeoutExpired:
                pass
            self.kill(proc, signal.SIGKILL)  # the group may hold children of a process that exited
            try:
                proc.wait(timeout=5)
            except subprocess.TimeoutExpired:
                pass


@pytest.fixture
def dask_processes(tmp_path):
    """Start Dask processes for one test; every one of them is stopped when the test ends."""
    processes = DaskProcesses(tmp_path)
    try:
        yield processes
    finally:
        processes.stop_all()

