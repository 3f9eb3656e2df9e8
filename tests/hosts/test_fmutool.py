"""A second, independent checker: ``fmutool -check`` of fmu-manipulation-toolbox (PyPI) finds no
error and no warning in any built FMU (pythonfmu, native FMI 2.0, native FMI 3.0): its XSD
conformity check and its semantic checks of the FMI 2 and FMI 3 rules. It runs in-process through
the checkers that ``-check`` applies (a process per FMU costs about 2 s of imports); the command
line itself runs once, on a good FMU and on a broken copy that it must refuse."""

from __future__ import annotations

import logging
import shutil
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmu_manipulation_toolbox import checker as fmutool_checker  # a test dependency (pyproject.toml)
from fmu_manipulation_toolbox.operations import FMU

from fmi3_support import native_fmi3_fmu_dir  # noqa: F401  (fixture)
from native_fmus import NATIVE_MODELS

MODELS = [m.model_identifier for m in NATIVE_MODELS]
FMUTOOL = shutil.which("fmutool") or str(Path(__file__).resolve().parents[2] / ".venv" / "bin" / "fmutool")


class _Records(logging.Handler):
    def __init__(self):
        super().__init__(level=logging.INFO)
        self.records: list[logging.LogRecord] = []

    def emit(self, record):
        self.records.append(record)


def _check(fmu: Path) -> list[tuple[str, str]]:
    """(level, message) of everything fmutool's checkers log on ``fmu``."""
    logger = logging.getLogger("fmu_manipulation_toolbox")
    handler, level = _Records(), logger.level
    logger.addHandler(handler)
    logger.setLevel(logging.INFO)
    try:
        with FMU(str(fmu)) as opened:
            for checker in fmutool_checker.get_checkers():
                opened.apply_operation(checker(), None)
    finally:
        logger.removeHandler(handler)
        logger.setLevel(level)
    return [(r.levelname, r.getMessage()) for r in handler.records]


@pytest.fixture(scope="module")
def folders(fmu_dir, native_fmu_dir, native_fmi3_fmu_dir):
    return {"python": (fmu_dir, "2"), "native": (native_fmu_dir, "2"), "native-fmi3": (native_fmi3_fmu_dir, "3")}


@pytest.mark.parametrize("flavour", ["python", "native", "native-fmi3"])
@pytest.mark.parametrize("model", MODELS)
def test_fmutool_check_finds_nothing(folders, flavour, model):
    folder, version = folders[flavour]
    messages = _check(folder / f"{model}.fmu")
    assert [m for m in messages if m[0] != "INFO"] == []
    assert ("INFO", f"This FMU seems to be compliant with FMI-{version}.0.") in messages
    assert ("INFO", f"No semantic error against the FMI-{version} standard.") in messages


def test_the_fmutool_command_passes_ours_and_refuses_a_broken_one(native_fmu_dir, tmp_path):
    good = subprocess.run([FMUTOOL, "-input", str(native_fmu_dir / "GpcController.fmu"), "-check"],
                          capture_output=True, text=True, timeout=120)
    assert good.returncode == 0 and "No semantic error against the FMI-2 standard." in good.stdout, good.stdout
    broken = tmp_path / "GpcController.fmu"
    with zipfile.ZipFile(native_fmu_dir / "GpcController.fmu") as source, zipfile.ZipFile(broken, "w") as target:
        for info in source.infolist():
            data = source.read(info)
            if info.filename == "modelDescription.xml":
                data = data.replace(b'causality="output"', b'causality="outptu"', 1)
            target.writestr(info, data)
    bad = subprocess.run([FMUTOOL, "-input", str(broken), "-check"], capture_output=True, text=True, timeout=120)
    assert bad.returncode != 0 and "force_1" in bad.stdout and "outptu" in bad.stdout, bad.stdout
