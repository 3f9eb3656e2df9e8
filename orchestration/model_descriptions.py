"""Each FMU's parsed modelDescription.xml, read once per process and file version.

A campaign loads the same few FMUs thousands of times in one worker process; FMPy's
``read_model_description`` unzips and parses the XML each time (about 5 ms per call, measured
here, against about 30 ms for a whole native closed-loop run). The cache key is the file's
resolved path, size and modification time [ns], so a rebuilt FMU is read again. The returned
object is shared: callers only read it.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from fmpy import read_model_description

__all__ = ["model_description"]


def model_description(path: str | Path):
    """FMPy's ``ModelDescription`` of the FMU at ``path`` (parsed once per file version).

    Parameters
    ----------
    path : str or pathlib.Path
        The ``.fmu`` file.
    """
    resolved = Path(path).resolve()
    stat = resolved.stat()
    return _read(str(resolved), stat.st_size, stat.st_mtime_ns)


@lru_cache(maxsize=64)
def _read(path: str, size: int, mtime_ns: int):
    return read_model_description(path)
