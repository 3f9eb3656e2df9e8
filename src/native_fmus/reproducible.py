"""Reproducible FMU bytes: one build date, tokens derived from the content, normalised zip archives,
and the versions of the toolchain that made the binaries.

The same commit built with the same toolchain gives byte-identical FMUs, whatever the machine,
folder, time, time zone, locale, umask or CPU features. What would vary, and what fixes it:

- the date: ``generationDateAndTime`` and every zip entry's time are the build's
  :func:`source_date_epoch`: ``SOURCE_DATE_EPOCH`` if set (the Reproducible Builds convention),
  else the committer time of the checkout's ``HEAD``, else :data:`FALLBACK_EPOCH` (a build outside a
  git checkout, e.g. from an exported tarball, is dated 1980-01-01T00:00:00Z: reproducible, and
  plainly not a real date). Uncommitted changes keep ``HEAD``'s date; their content still changes
  the token;
- the GUID / instantiationToken: :func:`content_token`, a name-based UUID over every entry of the
  FMU written with :data:`PLACEHOLDER_TOKEN` in its place (so it is computed before a native binary,
  which has the token compiled in, exists), instead of a random one;
- the archive: :func:`write_zip` writes the entries sorted by name, dated by the epoch, mode 0644
  (0755 under ``binaries/``), Unix attributes, deflate at zlib's default level, no directory
  entries; neither the file system's order, the files' times nor the umask reach it;
- the binaries: no path or time goes into them (``-ffile-prefix-map``, ``-Wl,--no-insert-timestamp``
  for mingw-w64's PE files, output names relative to the compiler's working folder, since ld's
  automatic image base of a DLL hashes the output name): :mod:`native_fmus.platforms` and
  :mod:`fmu_support.loader`. :func:`tool_versions` gives the compilers' versions for the manifests.
"""

from __future__ import annotations

import calendar
import hashlib
import os
import re
import shutil
import subprocess
import time
import uuid
import zipfile
import zlib
from pathlib import Path
from typing import Iterable, Mapping, Sequence

from .errors import BuildDateError

__all__ = ["EPOCH_VARIABLE", "FALLBACK_EPOCH", "PLACEHOLDER_TOKEN", "source_date_epoch", "generation_date_and_time",
           "content_token", "read_entries", "folder_entries", "write_zip", "set_root_attribute", "seal_fmu", "tool_versions", "zlib_version",
           "BuildDateError", "REPOSITORY_ROOT"]

EPOCH_VARIABLE = "SOURCE_DATE_EPOCH"
FALLBACK_EPOCH = 315532800  # 1980-01-01T00:00:00Z, the earliest time a zip entry can hold
_LATEST_ZIP_YEAR = 2107
PLACEHOLDER_TOKEN = "{00000000-0000-0000-0000-000000000000}"
# the namespace of the tokens' name-based UUIDs (uuid5 of this project's name in the URL namespace)
_TOKEN_NAMESPACE = uuid.uuid5(uuid.NAMESPACE_URL, "orthoglide-fmi FMU content")
REPOSITORY_ROOT = Path(__file__).resolve().parent.parent.parent


def _git(root: Path, *args: str) -> str | None:
    try:
        done = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True,
                              env={**os.environ, "LC_ALL": "C"})
    except OSError:  # no git on this machine
        return None
    return done.stdout.strip() if done.returncode == 0 else None


def source_date_epoch(root: Path | str = REPOSITORY_ROOT) -> int:
    """The build's date [s since 1970-01-01T00:00:00Z]: ``$SOURCE_DATE_EPOCH``, else the committer
    time of ``HEAD`` of the git checkout whose top folder is ``root``, else :data:`FALLBACK_EPOCH`.

    BuildDateError when ``SOURCE_DATE_EPOCH`` is set but not a whole number of seconds within the
    dates a zip entry can hold (1980 to 2107).
    """
    value = os.environ.get(EPOCH_VARIABLE, "").strip()
    if value:
        latest = calendar.timegm((_LATEST_ZIP_YEAR, 12, 31, 23, 59, 58))
        if not value.isdigit() or not FALLBACK_EPOCH <= int(value) <= latest:
            raise BuildDateError(f"{EPOCH_VARIABLE}={value!r}: expected whole seconds since 1970-01-01T00:00:00Z "
                                 f"from {FALLBACK_EPOCH} (1980, the earliest zip date) to {latest} ({_LATEST_ZIP_YEAR}), "
                                 "or unset it to date the build by its git commit")
        return int(value)
    root = Path(root).resolve()
    top = _git(root, "rev-parse", "--show-toplevel")
    if top is None or Path(top).resolve() != root:  # not a checkout of this project (a tarball, an install)
        return FALLBACK_EPOCH
    committed = _git(root, "log", "-1", "--format=%ct", "HEAD")
    return int(committed) if committed and committed.isdigit() else FALLBACK_EPOCH


def generation_date_and_time(epoch: int) -> str:
    """``epoch`` [s] as a modelDescription's ``generationDateAndTime`` (ISO 8601, UTC): ``1980-01-01T00:00:00Z``."""
    return time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(epoch))


def content_token(entries: Mapping[str, bytes], extra: Sequence[str] = ()) -> str:
    """The GUID / instantiationToken of an FMU whose files are ``entries`` (archive path -> bytes, the
    token written as :data:`PLACEHOLDER_TOKEN`), plus ``extra`` texts that decide its bytes and are
    in no entry (the compilers' versions): ``{uuid}``, a name-based UUID (version 5) of their SHA-256."""
    digest = hashlib.sha256()
    for name in sorted(entries):
        data = entries[name]
        digest.update(f"{name}\0{len(data)}\0".encode())
        digest.update(data)
    for text in extra:
        digest.update(f"\0{text}".encode())
    return "{" + str(uuid.uuid5(_TOKEN_NAMESPACE, digest.hexdigest())) + "}"


def read_entries(archive: Path | str) -> dict[str, bytes]:
    """Archive path -> bytes of every file of the zip ``archive`` (directory entries left out)."""
    with zipfile.ZipFile(archive) as source:
        names = [info.filename for info in source.infolist() if not info.is_dir()]
        if len(set(names)) != len(names):
            raise ValueError(f"{archive} holds {sorted({n for n in names if names.count(n) > 1})} more than once")
        return {name: source.read(name) for name in names}


def folder_entries(folder: Path | str) -> dict[str, bytes]:
    """Archive path (relative, ``/``-separated) -> bytes of every file under ``folder``."""
    folder = Path(folder)
    return {path.relative_to(folder).as_posix(): path.read_bytes() for path in folder.rglob("*") if path.is_file()}


def _zip_date(epoch: int) -> tuple[int, int, int, int, int, int]:
    return time.gmtime(max(epoch, FALLBACK_EPOCH))[:6]


def write_zip(path: Path | str, entries: Mapping[str, bytes], epoch: int) -> Path:
    """Write ``entries`` (archive path -> bytes) as the zip ``path``: sorted by name, every entry
    dated ``epoch`` [s] (UTC), mode 0644 (0755 under ``binaries/``), deflated; returns ``path``."""
    date = _zip_date(epoch)
    with zipfile.ZipFile(path, "w") as archive:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.create_system = 3  # Unix: the attributes below are a Unix mode
            info.external_attr = (0o100755 if name.startswith("binaries/") else 0o100644) << 16
            archive.writestr(info, entries[name])
    return Path(path)


def set_root_attribute(xml: bytes, name: str, value: str) -> bytes:
    """``xml`` (a modelDescription) with the attribute ``name`` of its root element set to ``value``
    (added when absent); the rest of the text unchanged."""
    text = xml.decode("utf-8")
    root = re.search(r"<fmiModelDescription\b[^>]*>", text)
    if root is None:
        raise ValueError("no <fmiModelDescription> element")
    element = root.group(0)
    pattern = re.compile(rf'(\s{re.escape(name)}=")[^"]*(")')
    if pattern.search(element):
        element = pattern.sub(lambda m: f"{m.group(1)}{value}{m.group(2)}", element, count=1)
    else:
        element = element[:len("<fmiModelDescription")] + f' {name}="{value}"' + element[len("<fmiModelDescription"):]
    return (text[:root.start()] + element + text[root.end():]).encode("utf-8")


def seal_fmu(fmu: Path | str, epoch: int, token_attribute: str = "guid", token_files: Iterable[str] = (),
             extra: Sequence[str] = ()) -> str:
    """Rewrite the zipped FMU ``fmu`` reproducibly: ``generationDateAndTime`` from ``epoch`` [s], the
    ``token_attribute`` of modelDescription.xml (and every :data:`PLACEHOLDER_TOKEN` in the entries
    ``token_files``) set to :func:`content_token` of its content, and the archive by :func:`write_zip`.
    Returns the token."""
    entries = read_entries(fmu)
    description = set_root_attribute(entries["modelDescription.xml"], "generationDateAndTime",
                                     generation_date_and_time(epoch))
    entries["modelDescription.xml"] = set_root_attribute(description, token_attribute, PLACEHOLDER_TOKEN)
    token = content_token(entries, extra)
    for name in ("modelDescription.xml", *token_files):
        entries[name] = entries[name].replace(PLACEHOLDER_TOKEN.encode(), token.encode())
    write_zip(fmu, entries, epoch)
    return token


def _first_line(command: Sequence[str]) -> str:
    try:
        done = subprocess.run(list(command), capture_output=True, text=True, env={**os.environ, "LC_ALL": "C"})
    except OSError:
        return "not found"
    lines = (done.stdout or done.stderr).strip().splitlines()
    return lines[0].strip() if done.returncode == 0 and lines else "not found"


def _debian_packages(executables: Iterable[str]) -> dict[str, str]:
    """Executable (real path) -> "package version" of the Debian package that installed it, for
    those that dpkg knows (none without dpkg)."""
    paths = sorted(set(executables))
    if not paths or shutil.which("dpkg-query") is None:
        return {}
    owners = subprocess.run(["dpkg-query", "-S", *paths], capture_output=True, text=True,
                            env={**os.environ, "LC_ALL": "C"}).stdout
    package_of = {}
    for line in owners.splitlines():
        package, _, path = line.partition(": ")
        if path in paths and "," not in package:
            package_of[path] = package.split(":")[0]
    if not package_of:
        return {}
    listed = subprocess.run(["dpkg-query", "-W", "-f=${Package} ${Version}\\n", *sorted(set(package_of.values()))],
                            capture_output=True, text=True, env={**os.environ, "LC_ALL": "C"}).stdout
    version_of = dict(line.split(" ", 1) for line in listed.splitlines() if " " in line)
    return {path: f"{package} {version_of[package]}" for path, package in package_of.items() if package in version_of}


def tool_versions(commands: Mapping[str, Sequence[str]]) -> dict[str, str]:
    """Name -> version of each tool: the first line that its ``command`` (e.g. ``["gcc", "--version"]``)
    prints, or "not found", followed by the Debian package and its version when dpkg installed the
    executable (mingw-w64's ``--version`` says only "12-win32")."""
    found = {name: shutil.which(command[0]) for name, command in commands.items()}
    packages = _debian_packages(os.path.realpath(path) for path in found.values() if path)
    versions = {}
    for name, command in commands.items():
        version = _first_line(command) if found[name] else "not found"
        package = packages.get(os.path.realpath(found[name])) if found[name] else None
        versions[name] = f"{version} (Debian {package})" if package and version != "not found" else version
    return versions


def zlib_version() -> str:
    """The version of the zlib that deflates the zip entries (it decides their bytes too)."""
    return zlib.ZLIB_RUNTIME_VERSION
