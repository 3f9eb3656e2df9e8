"""The zip of an SSP, the same bytes wherever and whenever it is written: its entries in a fixed
order (the system structure, then per component its parameter set and its FMU), each dated like
the newest entry of the FMUs it carries (the FMUs' own build date, docs/design.md §12, not the
clock of the export), with Unix mode 0644 whatever the platform; the system structure and the
parameter sets deflated, the FMUs stored (:func:`stored_fmu`)."""

from __future__ import annotations

import io
import zipfile
from pathlib import Path
from typing import Mapping, Sequence

__all__ = ["write_ssp_archive", "stored_fmu", "newest_entry_date"]

_EARLIEST = (1980, 1, 1, 0, 0, 0)  # the earliest date a zip entry can hold


def stored_fmu(path: str | Path) -> bytes:
    """The FMU at ``path`` with every entry stored uncompressed (same names, order, dates and
    contents), as pythonfmu packs its FMUs. Hosts unzip every FMU of an SSP at each run; measured
    (docs/hosts/libcosim.md): a 10-step libcosim run of the native GPC SSP took 24 ms with the
    native FMUs deflated and 18 ms with them stored; ecos (which unzips with the ``unzip``
    program) did not change. The SSP grows from 0.7 to 1.8 MB.

    Parameters
    ----------
    path : str or pathlib.Path
        An FMU.
    """
    with zipfile.ZipFile(path) as fmu:
        entries = fmu.infolist()
        if all(e.compress_type == zipfile.ZIP_STORED for e in entries):
            return Path(path).read_bytes()
        buffer = io.BytesIO()
        with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as stored:
            for entry in entries:
                stored.writestr(entry, fmu.read(entry), compress_type=zipfile.ZIP_STORED)
    return buffer.getvalue()


def newest_entry_date(fmus: Sequence[str | Path]) -> tuple[int, int, int, int, int, int]:
    """The newest date (year, month, day, hour, minute, second) of an entry of ``fmus``.

    Parameters
    ----------
    fmus : sequence of path
        FMU files.
    """
    newest = _EARLIEST
    for path in fmus:
        with zipfile.ZipFile(path) as fmu:
            newest = max([newest, *(tuple(e.date_time) for e in fmu.infolist())])
    return newest


def _entry(name: str, date: tuple, compress_type: int) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name, date)
    info.compress_type = compress_type
    info.create_system = 3  # Unix, on every platform: the attributes below are a Unix mode
    info.external_attr = 0o100644 << 16
    return info


def write_ssp_archive(path: str | Path, ssd: str, parameter_sets: Mapping[str, str],
                      fmus: Mapping[str, tuple[str, Path]]) -> Path:
    """Write the SSP zip ``path``.

    Parameters
    ----------
    path : str or pathlib.Path
        The archive to write.
    ssd : str
        ``SystemStructure.ssd``.
    parameter_sets : mapping
        Component name -> its SSV document, written as ``resources/<name>.ssv``.
    fmus : mapping
        Component name -> (its path inside the archive, the FMU file), in the system's order.
    """
    date = newest_entry_date([fmu for _, fmu in fmus.values()])
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr(_entry("SystemStructure.ssd", date, zipfile.ZIP_DEFLATED), ssd)
        for name, (source, fmu) in fmus.items():
            zf.writestr(_entry(f"resources/{name}.ssv", date, zipfile.ZIP_DEFLATED), parameter_sets[name])
            zf.writestr(_entry(source, date, zipfile.ZIP_STORED), stored_fmu(fmu))
    return Path(path)
