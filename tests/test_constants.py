"""Every shared constant has one declaration: its value is written as a literal only where it is
declared, and every other module (Python or C) reads it from there.

A second literal of, say, the sample time Te = 2.5e-3 s is a hand copy: the day the declaration
moves, the copy silently keeps the old value. The product, its benchmarks and scripts are read
(the tests may well write an expected value out). Python code is read with :mod:`ast` (a value in a
docstring or a doctest is text, not a copy); the hand-written C sources are read as text, since
their constants come from the headers generated out of the Python declarations.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from orthoglide_control.sampling import SAMPLE_TIME
from orthoglide_model.parameters import NOMINAL_FORCE, NOMINAL_LEG_LENGTH

ROOT = Path(__file__).resolve().parent.parent

#: (name, value, the one file that may write the value as a literal)
DECLARATIONS = (
    ("SAMPLE_TIME", SAMPLE_TIME, "src/orthoglide_control/sampling.py"),
    ("NOMINAL_FORCE", NOMINAL_FORCE, "src/orthoglide_model/parameters.py"),
    ("NOMINAL_LEG_LENGTH", NOMINAL_LEG_LENGTH, "src/orthoglide_model/parameters.py"),
)


def python_files() -> list[Path]:
    files = [path for name in ("src", "orchestration", "bench", "scripts") for path in (ROOT / name).rglob("*.py")]
    return sorted(p for p in files if not any(part.endswith(".egg-info") for part in p.parts))


def float_literals(path: Path, value: float) -> list[int]:
    """Lines of ``path`` where the float ``value`` is written as a literal (not in a string)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return sorted(n.lineno for n in ast.walk(tree)
                  if isinstance(n, ast.Constant) and type(n.value) is float and n.value == value)


def c_literal_lines(path: Path, value: float) -> list[int]:
    """Lines of the C source ``path`` that write ``value`` as a decimal literal (``2.5e-3``, ``0.0025``)."""
    number = re.compile(r"(?<![\w.])(\d+\.?\d*(?:[eE][-+]?\d+)?|\.\d+(?:[eE][-+]?\d+)?)(?![\w.])")
    code = re.sub(r"/\*.*?\*/|//[^\n]*", lambda m: "\n" * m.group().count("\n"), path.read_text(), flags=re.S)
    return [i for i, line in enumerate(code.splitlines(), 1)
            if any(("." in m or "e" in m.lower()) and float(m) == value for m in number.findall(line))]


@pytest.mark.parametrize("name, value, home", DECLARATIONS, ids=[d[0] for d in DECLARATIONS])
def test_a_python_constant_is_written_only_where_it_is_declared(name, value, home):
    copies = {str(p.relative_to(ROOT)): lines for p in python_files()
              if str(p.relative_to(ROOT)) != home and (lines := float_literals(p, value))}
    assert float_literals(ROOT / home, value), f"{name} = {value!r} is no longer declared in {home}"
    assert not copies, f"hand copies of {name} = {value!r} (import it from {home}): {copies}"


@pytest.mark.parametrize("name, value, home", DECLARATIONS, ids=[d[0] for d in DECLARATIONS])
def test_the_c_sources_take_the_constants_from_the_generated_headers(name, value, home):
    sources = sorted([*(ROOT / "native").rglob("*.c"), *(ROOT / "native").rglob("*.h")])
    copies = {str(p.relative_to(ROOT)): lines for p in sources if (lines := c_literal_lines(p, value))}
    assert sources
    assert not copies, f"C hand copies of {name} = {value!r} (generate them from {home}): {copies}"


def test_the_scan_finds_a_copy(tmp_path):
    # the scanners themselves: a literal is found, in code but not in a string or a comment
    py = tmp_path / "m.py"
    py.write_text('"""Te = 2.5e-3 s."""\nTE = 2.5e-3\nTEXT = "0.0025"\n')
    c = tmp_path / "m.c"
    c.write_text("/* Te = 2.5e-3 */\nstatic const double te = 0.0025; // 2.5e-3\nint n = 25;\n")
    assert float_literals(py, SAMPLE_TIME) == [2]
    assert c_literal_lines(c, SAMPLE_TIME) == [2]
