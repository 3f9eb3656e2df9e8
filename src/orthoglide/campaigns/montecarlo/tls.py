"""TLS between the campaign's client and an existing Dask cluster: the client's three files (the CA
that signs the cluster's certificates, the client's certificate and its private key), their
checks before any connection (readable, PEM, in their validity period, the key that of the
certificate), the :class:`distributed.security.Security` they make, and the reason a connection
failed, told apart: nothing listening, no answer, a plain ``tcp://`` client at a TLS scheduler, a
scheduler certificate that the client's CA did not sign, a client certificate that the scheduler
refused. Every message names the option and the file; each is a :class:`~.config.MonteCarloError`."""

from __future__ import annotations

import datetime
import re
import socket
import ssl
from dataclasses import dataclass, fields

from .config import MonteCarloError, check_scheduler_address

__all__ = ["TlsFiles", "resolve_tls", "security", "connection_error", "OPTIONS"]

#: The command-line option of each file (dask scheduler and dask worker use the same names).
OPTIONS = {"ca_file": "--tls-ca-file", "cert": "--tls-cert", "key": "--tls-key"}
_DASK_CONFIG = {"ca_file": "distributed.comm.tls.ca-file", "cert": "distributed.comm.tls.client.cert",
                "key": "distributed.comm.tls.client.key"}
_PROBE_S = 5.0  # the longest a diagnosis after a failed connection waits for the scheduler's port [s]


@dataclass(frozen=True)
class TlsFiles:
    """Paths of the client's CA file (PEM, the cluster's CA), certificate (PEM) and unencrypted key."""

    ca_file: str | None = None
    cert: str | None = None
    key: str | None = None

    def given(self) -> list[str]:
        return [OPTIONS[f.name] for f in fields(self) if getattr(self, f.name) is not None]

    def options(self) -> list[str]:
        """``--tls-ca-file A --tls-cert B --tls-key C`` (the given ones)."""
        return [word for f in fields(self) if getattr(self, f.name) is not None
                for word in (OPTIONS[f.name], str(getattr(self, f.name)))]


def _from_dask_config() -> TlsFiles:
    """The client's TLS files of Dask's own configuration (its YAML files, ``DASK_DISTRIBUTED__…``)."""
    import dask.config

    return TlsFiles(**{name: dask.config.get(key, None) or None for name, key in _DASK_CONFIG.items()})


def resolve_tls(scheduler: str | None, tls: TlsFiles | None) -> TlsFiles | None:
    """The checked TLS files for ``scheduler`` (None for a ``tcp://`` one or a LocalCluster).

    A ``tls://`` scheduler needs all three files, from ``tls`` or else from Dask's configuration;
    ``tls`` files without a ``tls://`` scheduler are refused (they would silently not be used)."""
    given = tls.given() if tls is not None else []
    if scheduler is None:
        if given:
            raise MonteCarloError(f"{', '.join(given)} need --scheduler tls://HOST:PORT (the LocalCluster of a "
                                  "campaign without --scheduler listens on 127.0.0.1 only, without TLS)")
        return None
    address = check_scheduler_address(scheduler)
    if not address.startswith("tls://"):
        if given:
            raise MonteCarloError(f"{', '.join(given)} given but --scheduler = {address!r} is not TLS: use "
                                  f"--scheduler tls://{address.split('://', 1)[1]}")
        return None
    files = tls if given else _from_dask_config()
    missing = [OPTIONS[f.name] for f in fields(files) if getattr(files, f.name) is None]
    if missing:
        raise MonteCarloError(f"--scheduler = {address!r} is TLS: the client needs --tls-ca-file, --tls-cert and "
                              f"--tls-key (missing: {', '.join(missing)}; docs/cluster.md)")
    _check_files(files)
    return files


def _read(option: str, path: str) -> bytes:
    try:
        with open(path, "rb") as handle:
            return handle.read()
    except OSError as err:
        raise MonteCarloError(f"{option} = {path!r}: cannot read it ({err.strerror or err})") from None


def _check_period(option: str, path: str, certificate, now: datetime.datetime) -> None:
    subject = certificate.subject.rfc4514_string() or "no subject"
    if certificate.not_valid_after_utc < now:
        raise MonteCarloError(f"{option} = {path!r}: the certificate ({subject}) expired on "
                              f"{certificate.not_valid_after_utc:%Y-%m-%d %H:%M} UTC; issue a new one")
    if certificate.not_valid_before_utc > now:
        raise MonteCarloError(f"{option} = {path!r}: the certificate ({subject}) is not valid before "
                              f"{certificate.not_valid_before_utc:%Y-%m-%d %H:%M} UTC (is this clock right?)")


def _check_files(files: TlsFiles) -> None:
    """Raise MonteCarloError naming the first unreadable, malformed, expired or mismatched file."""
    from cryptography import x509
    from cryptography.hazmat.primitives import serialization

    now = datetime.datetime.now(datetime.timezone.utc)
    data = {name: _read(OPTIONS[name], getattr(files, name)) for name in OPTIONS}
    try:
        authorities = x509.load_pem_x509_certificates(data["ca_file"])
    except ValueError:
        raise MonteCarloError(f"--tls-ca-file = {files.ca_file!r} holds no PEM certificate") from None
    for authority in authorities:
        _check_period("--tls-ca-file", files.ca_file, authority, now)
    try:
        certificate = x509.load_pem_x509_certificate(data["cert"])
    except ValueError:
        raise MonteCarloError(f"--tls-cert = {files.cert!r} holds no PEM certificate") from None
    _check_period("--tls-cert", files.cert, certificate, now)
    try:
        key = serialization.load_pem_private_key(data["key"], password=None)
    except TypeError:
        raise MonteCarloError(f"--tls-key = {files.key!r} is encrypted with a passphrase: Dask needs an unencrypted "
                              "key file (keep it readable by its owner only)") from None
    except ValueError:
        raise MonteCarloError(f"--tls-key = {files.key!r} holds no PEM private key") from None
    public = serialization.Encoding.DER, serialization.PublicFormat.SubjectPublicKeyInfo
    if key.public_key().public_bytes(*public) != certificate.public_key().public_bytes(*public):
        raise MonteCarloError(f"--tls-key = {files.key!r} is not the key of --tls-cert = {files.cert!r} "
                              "(their public keys differ)")
    try:
        security(files).get_connection_args("client")
    except (ssl.SSLError, OSError, ValueError) as err:  # what OpenSSL refuses beyond the checks above
        raise MonteCarloError(f"{' '.join(files.options())}: {err}") from None


def security(files: TlsFiles):
    """Dask's :class:`~distributed.security.Security` of the client, encryption required."""
    from distributed.security import Security

    return Security(tls_ca_file=files.ca_file, tls_client_cert=files.cert, tls_client_key=files.key,
                    require_encryption=True)


def _chain(err: BaseException):
    seen = set()
    while err is not None and id(err) not in seen:
        seen.add(id(err))
        yield err
        err = err.__cause__ or err.__context__


def _alert(err: BaseException) -> str | None:
    """The TLS alert that the peer sent (e.g. ``TLSV1_ALERT_UNKNOWN_CA``), if the error is one."""
    for link in _chain(err):
        reason = getattr(link, "reason", None)  # an ssl.SSLError's; Dask's errors carry it in their text
        found = re.search(r"\[SSL: ([A-Z0-9_]*ALERT[A-Z0-9_]*)\]", str(link))
        if isinstance(reason, str) and "ALERT" in reason:
            return reason
        if found:
            return found.group(1)
    return None


def _speaks_tls(host: str, port: int, timeout: float) -> bool:
    """Whether ``host:port`` answers a TLS handshake (verifying nothing: only to tell the protocol)."""
    context = ssl.create_default_context()
    context.check_hostname, context.verify_mode = False, ssl.CERT_NONE
    try:
        with socket.create_connection((host, port), timeout=timeout) as raw:
            with context.wrap_socket(raw) as wrapped:
                wrapped.do_handshake()
        return True
    except ssl.SSLError as err:
        return _alert(err) is not None  # the peer answered in TLS, refusing something
    except OSError:
        return False


def _refusal(err: BaseException) -> tuple[str, str] | None:
    """("scheduler", why its certificate failed) or ("client", the alert that refused ours), if ``err`` says so."""
    for link in _chain(err):
        if isinstance(link, ssl.SSLCertVerificationError):
            return "scheduler", link.verify_message
    alert = _alert(err)
    return ("client", alert) if alert else None


def _handshake_refusal(host: str, port: int, files: TlsFiles, timeout: float) -> tuple[str, str] | None:
    """A TLS handshake with the client's own context, then a read: how the scheduler ends it. (A
    refused client certificate comes as an alert after the handshake in TLS 1.3; a client that
    writes at that moment, as Dask's does, may see only the closed connection.)"""
    context = security(files).get_connection_args("client")["ssl_context"]
    try:
        with socket.create_connection((host, port), timeout=timeout) as raw:
            with context.wrap_socket(raw, server_hostname=host) as wrapped:
                wrapped.recv(1)
    except (ssl.SSLError, ssl.CertificateError) as err:
        return _refusal(err)
    except OSError:  # no answer within the timeout: the scheduler waits for Dask's handshake, it accepted us
        return None
    return None


def connection_error(address: str, err: BaseException, timeout: float, files: TlsFiles | None) -> str:
    """Why the client could not connect to ``address``: the scheduler down, or refusing the client."""
    scheme, rest = address.split("://", 1)
    host, _, port = rest.rpartition(":")
    host, port, probe_s = host.strip("[]"), int(port), min(timeout, _PROBE_S)
    try:
        socket.create_connection((host, port), timeout=probe_s).close()
    except ConnectionRefusedError:
        return (f"--scheduler = {address!r}: cannot connect: nothing listens on {host}:{port} (connection refused); "
                "is the scheduler running, at this address?")
    except OSError as probe:
        return (f"--scheduler = {address!r}: cannot connect within {timeout:g} s: {host}:{port} does not answer "
                f"({type(probe).__name__}: {probe}); is the scheduler running, and its port open to this machine?")
    refusal = _refusal(err)
    if refusal is None and scheme == "tls" and files is not None:
        refusal = _handshake_refusal(host, port, files, probe_s)
    if refusal is not None and refusal[0] == "scheduler":
        problem = ("has expired" if "expired" in refusal[1] else
                   f"is not signed by the CA of --tls-ca-file = {files.ca_file!r}")
        return (f"--scheduler = {address!r}: the TLS handshake failed: the scheduler's certificate {problem} "
                f"({refusal[1]}); use the cluster's CA and a valid scheduler certificate")
    if refusal is not None:
        return (f"--scheduler = {address!r}: the scheduler refused the client's certificate in the TLS handshake "
                f"(alert {refusal[1]}): --tls-cert = {files.cert!r} must be signed by the CA the scheduler trusts")
    speaks_tls = _speaks_tls(host, port, probe_s)
    if scheme == "tcp" and speaks_tls:
        return (f"--scheduler = {address!r}: the scheduler refused this client: it requires TLS; use --scheduler "
                f"tls://{rest} with --tls-ca-file, --tls-cert and --tls-key (docs/cluster.md)")
    if scheme == "tls" and not speaks_tls:
        return (f"--scheduler = {address!r}: {host}:{port} accepts connections but not TLS: is the scheduler started "
                f"with --protocol tls and its certificates? (a tcp:// scheduler needs --scheduler tcp://{rest})")
    return (f"--scheduler = {address!r}: reached {host}:{port} but no Dask connection within {timeout:g} s "
            f"({type(err).__name__}: {err})")
