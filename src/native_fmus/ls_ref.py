"""FMI-LS-REF in every FMU: the model's committed reference results in
``extra/org.fmi-standard.fmi-ls-ref/`` with their ``fmi-ls-manifest.xml``.

The layered standard FMI-LS-REF (``org.fmi-standard.fmi-ls-ref``, version 1.0.0-alpha.1) describes
files shipped with an FMU by a ``<Related type source role description>`` element each, in a
manifest whose root ``<fmiReferences>`` carries ``fmi-ls:fmi-ls-name``, ``fmi-ls:fmi-ls-version``
and ``fmi-ls:fmi-ls-description`` (the schema requires all three, the last with a fixed text) in the
namespace ``http://fmi-standard.org/fmi-ls-manifest``. The files of ``references/<model>/`` in the
repository (written by ``orthoglide references --update``) go into every build of that model, the
pythonfmu one and the native FMI 2.0 and 3.0 ones alike, since all three reproduce them bit for bit:

- ``<model>_out.csv``, role ``result``: the DefaultExperiment, the FMU alone, inputs at their start
  values (as Reference-FMUs ship it);
- ``<model>_in.csv``, role ``other``: the input file of the driven experiment (the FMI Cross-Check's
  name). FMI-LS-REF has no role for an input file outside an experiment file (``experiment`` names an
  experiment description, whose format is still a draft), so it is ``other`` and its description
  names the result it drives;
- ``<model>_driven_out.csv``, role ``result``: the DefaultExperiment with the inputs of
  ``<model>_in.csv`` (linear interpolation; the file holds every communication point).

Both builders call one function: :func:`write_ls_ref` into the staged folder of a native FMU,
:func:`add_ls_ref` into the zip that pythonfmu wrote. A model without a folder in ``references/``
gets no manifest. :func:`references_hash` goes into the builds' manifests, so that a build made
before the references changed is known to be stale.
"""

from __future__ import annotations

import hashlib
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

__all__ = ["REFERENCES_ROOT", "LS_REF_FOLDER", "MANIFEST_PATH", "LS_NAMESPACE", "LS_NAME", "LS_VERSION",
           "reference_files", "manifest_xml", "ls_ref_entries", "write_ls_ref", "add_ls_ref", "references_hash"]

REFERENCES_ROOT = Path(__file__).resolve().parent.parent.parent / "references"
LS_REF_FOLDER = "extra/org.fmi-standard.fmi-ls-ref"
MANIFEST_PATH = f"{LS_REF_FOLDER}/fmi-ls-manifest.xml"
LS_NAMESPACE = "http://fmi-standard.org/fmi-ls-manifest"
LS_NAME = "org.fmi-standard.fmi-ls-ref"
LS_VERSION = "1.0.0-alpha.1"
LS_DESCRIPTION = "Layered Standard providing information on related files included in an FMU."  # fixed by the XSD

_RUN_ALONE = ("run alone in FMPy (fmpy.simulate_fmu with the DefaultExperiment's start, stop and step size), "
              "outputs recorded at every communication point; this FMU reproduces it bit for bit on x86_64 Linux")
# file name suffix -> (role, description)
_KINDS = {
    "_driven_out.csv": ("result", "Outputs of the DefaultExperiment driven by the inputs of {model}_in.csv, "
                                  + _RUN_ALONE),
    "_out.csv": ("result", "Outputs of the DefaultExperiment with every input at its start value, " + _RUN_ALONE),
    "_in.csv": ("other", "Input file (time first, one row per communication point) of the experiment whose "
                         "result is {model}_driven_out.csv"),
}


def _kind(model_identifier: str, name: str) -> tuple[str, str] | None:
    for suffix, (role, description) in _KINDS.items():
        if name == f"{model_identifier}{suffix}":
            return role, description.format(model=model_identifier)
    return None


def reference_files(model_identifier: str, root: Path = REFERENCES_ROOT) -> list[Path]:
    """The reference CSVs of ``model_identifier`` in ``root/<model>/`` that FMI-LS-REF ships,
    sorted by name (an unknown file in the folder is an error: it would be shipped undescribed)."""
    folder = Path(root) / model_identifier
    if not folder.is_dir():
        return []
    files = sorted(p for p in folder.iterdir() if p.is_file())
    unknown = [p.name for p in files if _kind(model_identifier, p.name) is None]
    if unknown:
        raise ValueError(f"{folder}: unknown file(s) {unknown}; a reference folder holds "
                         f"{', '.join(model_identifier + s for s in _KINDS)}")
    return files


def manifest_xml(model_identifier: str, names: list[str]) -> bytes:
    """``fmi-ls-manifest.xml`` describing the files ``names`` of ``model_identifier``."""
    ET.register_namespace("fmi-ls", LS_NAMESPACE)
    root = ET.Element("fmiReferences", {f"{{{LS_NAMESPACE}}}fmi-ls-name": LS_NAME,
                                        f"{{{LS_NAMESPACE}}}fmi-ls-version": LS_VERSION,
                                        f"{{{LS_NAMESPACE}}}fmi-ls-description": LS_DESCRIPTION})
    for name in names:
        role, description = _kind(model_identifier, name)
        ET.SubElement(root, "Related", type="text/csv", source=name, role=role, description=description)
    ET.indent(root, space="\t")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def ls_ref_entries(model_identifier: str, root: Path = REFERENCES_ROOT) -> dict[str, bytes]:
    """Archive path -> content of the FMI-LS-REF files of ``model_identifier`` (empty: none)."""
    files = reference_files(model_identifier, root)
    if not files:
        return {}
    entries = {f"{LS_REF_FOLDER}/{p.name}": p.read_bytes() for p in files}
    entries[MANIFEST_PATH] = manifest_xml(model_identifier, [p.name for p in files])
    return entries


def write_ls_ref(fmu_folder: Path, model_identifier: str, root: Path = REFERENCES_ROOT) -> int:
    """Write the FMI-LS-REF files into the staged (unzipped) FMU ``fmu_folder``; how many."""
    entries = ls_ref_entries(model_identifier, root)
    for name, data in entries.items():
        target = Path(fmu_folder) / name
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(data)
    return len(entries)


def add_ls_ref(fmu: Path, model_identifier: str, root: Path = REFERENCES_ROOT) -> int:
    """Append the FMI-LS-REF files to the zipped FMU ``fmu`` (which has none yet); how many."""
    entries = ls_ref_entries(model_identifier, root)
    if entries:
        with zipfile.ZipFile(fmu, "a", zipfile.ZIP_DEFLATED) as archive:
            present = set(archive.namelist())
            clash = sorted(present & set(entries))
            if clash:
                raise ValueError(f"{fmu} already holds {clash}")
            for name, data in entries.items():
                archive.writestr(name, data)
    return len(entries)


def references_hash(root: Path = REFERENCES_ROOT) -> str:
    """SHA-256 over the relative paths and contents of the files that the FMUs ship (those of
    :func:`reference_files`; the closed-loop references and the README are not in any FMU)."""
    root = Path(root)
    digest = hashlib.sha256()
    shipped = [p for p in root.glob("*/*") if p.is_file() and _kind(p.parent.name, p.name) is not None]
    for path in sorted(shipped):
        digest.update(f"{path.relative_to(root).as_posix()}\n".encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()
