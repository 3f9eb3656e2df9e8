"""Another C runtime's libm may round sin, cos, tanh, hypot, log and pow one ulp differently: the
documented platform tolerance (orthoglide.references.platform_tolerance) covers that, measured here
by rebuilding every native FMU with one ulp added to each such call and running the closed-loop
references: they no longer match bit for bit, and stay within the tolerance."""

from __future__ import annotations

import shutil
import zipfile
from pathlib import Path

import pytest

from native_fmus.compiler import compile_linux64
from orthoglide.cli.app import main
from orthoglide.references import CLOSED_LOOP, REFERENCES_ROOT
from orthoglide.references.closed_loop import CLOSED_LOOP_FOLDER, run_closed_loop
from orthoglide.references.platform_tolerance import PLATFORM_ATOL, PLATFORM_RTOL

# one ulp up on every libm call of the models that C99 does not require to be correctly rounded
ULP_HEADER = """#include <math.h>
#define sin(x) nextafter((sin)(x), INFINITY)
#define cos(x) nextafter((cos)(x), INFINITY)
#define tanh(x) nextafter((tanh)(x), INFINITY)
#define hypot(x, y) nextafter((hypot)((x), (y)), INFINITY)
#define log(x) nextafter((log)(x), INFINITY)
#define pow(x, y) nextafter((pow)((x), (y)), INFINITY)
"""


def _rebuilt_with_one_ulp(fmu: Path, dest: Path, header: Path) -> None:
    unpacked = dest / f"{fmu.stem}_unpacked"
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(unpacked)
    compile_linux64(unpacked / "sources", unpacked / "binaries" / "linux64" / f"{fmu.stem}.so",
                    extra_flags=["-include", str(header)])
    with zipfile.ZipFile(dest / fmu.name, "w", zipfile.ZIP_DEFLATED) as archive:
        for path in sorted(unpacked.rglob("*")):
            if path.is_file():
                archive.write(path, path.relative_to(unpacked).as_posix())
    shutil.rmtree(unpacked)


@pytest.fixture(scope="module")
def one_ulp_fmus(native_fmu_dir, tmp_path_factory) -> Path:
    dest = tmp_path_factory.mktemp("one_ulp")
    header = dest / "one_ulp.h"
    header.write_text(ULP_HEADER)
    for fmu in sorted(Path(native_fmu_dir).glob("*.fmu")):
        _rebuilt_with_one_ulp(fmu, dest, header)
    return dest


@pytest.mark.parametrize("entry", CLOSED_LOOP, ids=[c.name for c in CLOSED_LOOP])
def test_one_ulp_of_libm_moves_the_closed_loop_within_the_platform_tolerance(one_ulp_fmus, entry, tmp_path, capsys):
    result = run_closed_loop(entry, one_ulp_fmus, tmp_path / "run.csv")
    reference = REFERENCES_ROOT / CLOSED_LOOP_FOLDER / f"{entry.name}.csv"
    assert main(["compare", str(result), str(reference), "--rtol", "0", "--atol", "0"]) != 0  # the ulp is seen
    capsys.readouterr()
    code = main(["compare", str(result), str(reference), "--rtol", str(PLATFORM_RTOL), "--atol", str(PLATFORM_ATOL)])
    assert code == 0, capsys.readouterr().out
