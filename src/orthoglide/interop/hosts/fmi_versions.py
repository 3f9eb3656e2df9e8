"""Which FMI versions each host can run, and the refusal of an SSP whose FMUs a host cannot load,
before the host is started (``orthoglide export-ssp --host`` and ``orthoglide host-run``).

Measured on SSPs of the native FMI 3.0 FMUs (``--fmus fmus/native-fmi3``; docs/compatibility.md):
ecos 0.7.2 runs them and equals ``orthoglide run --exchange jacobi`` within its 6 printed decimals;
libcosim and FMPy's ``simulate_ssp`` cannot load them. Only what was measured is refused: a version
without an entry is left to the host.
"""

from __future__ import annotations

import io
import zipfile
from pathlib import Path
from typing import Iterable, Mapping

from lxml import etree

__all__ = ["REFUSED", "refusal", "fmu_versions"]

#: host -> FMI version -> why the host cannot run an FMU of that version
REFUSED: Mapping[str, Mapping[str, str]] = {
    "libcosim": {"3.0": "libcosim (libcosimpy 0.0.6, whose C library the --clean-env host uses too) loads "
                        "FMI 1.0 and 2.0 FMUs only: it stops with 'Unsupported FMI version'"},
    "fmpy-ssp": {"3.0": "FMPy's simulate_ssp (FMPy 0.3.32) instantiates every FMU that is not FMI 1.0 as an "
                        "FMI 2.0 one (FMU2Slave), which finds no FMI 2.0 binary in an FMI 3.0 FMU"},
}


def refusal(host: str, versions: Mapping[str, str], hosts: Iterable[str]) -> str | None:
    """Why ``host`` cannot run FMUs of ``versions`` ({FMU: FMI version}), or None if it can (as far
    as measured). The reason names the FMUs, the host's limit and those of ``hosts`` that can."""
    refused = REFUSED.get(host, {})
    bad = {fmu: v for fmu, v in versions.items() if v in refused}
    if not bad:
        return None
    version = next(iter(bad.values()))
    others = [h for h in hosts if version not in REFUSED.get(h, {})]
    return (f"cannot run FMI {version} FMUs ({', '.join(sorted(bad))}): {refused[version]}; "
            f"use --host {' or --host '.join(others)}, or the FMI 2.0 FMUs (--flavour python or native)")


def fmu_versions(ssp: str | Path, sources: Iterable[str]) -> dict[str, str]:
    """{FMU file name: fmiVersion of its modelDescription.xml} of the FMUs at ``sources`` (paths
    inside the archive ``ssp``). An FMU whose version cannot be read is left out: the host then
    reports what is wrong with it in its own words."""
    versions = {}
    with zipfile.ZipFile(ssp) as archive:
        for source in sources:
            try:
                with zipfile.ZipFile(io.BytesIO(archive.read(source))) as fmu:
                    root = etree.fromstring(fmu.read("modelDescription.xml"))
            except (zipfile.BadZipFile, KeyError, etree.XMLSyntaxError):
                continue
            versions[Path(source).name] = root.get("fmiVersion", "")
    return versions
