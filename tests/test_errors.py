"""One error hierarchy: every exception class of the project derives from OrthoglideError and is
defined in its package's errors module; the command line's exit codes are those of the classes'
built-in bases."""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

from orthoglide_errors import OrthoglideError
from test_import_graph import PROJECT_FOLDERS, discover

ROOT = Path(__file__).resolve().parent.parent
BUILTIN_BASES = {"Exception", "ValueError", "RuntimeError", "OSError", "KeyError", "TypeError"}
# Not errors: a stop by a signal is a KeyboardInterrupt, so that every `except KeyboardInterrupt`
# (the CLI's exit 130, the master's partial rows) treats it as one.
SIGNALS = {"KeyboardInterrupt"}


def _exception_classes() -> list[tuple[str, str, list[str]]]:
    """(module, class, base names) of every top-level class of src/ and orchestration/ that derives
    from an exception, read with ast (an FMU script is not imported)."""
    found, exceptions = [], set(BUILTIN_BASES) | SIGNALS
    sources = [(module, ast.parse(path.read_text(encoding="utf-8")))
               for module, path in discover(PROJECT_FOLDERS).items()]
    changed = True
    while changed:  # a class deriving from a project exception is one too, wherever it is defined
        changed = False
        for module, tree in sources:
            for node in tree.body:
                if isinstance(node, ast.ClassDef) and node.name not in exceptions:
                    if {ast.unparse(b).rpartition(".")[2] for b in node.bases} & exceptions:
                        exceptions.add(node.name)
                        changed = True
    for module, tree in sources:
        for node in tree.body:
            bases = [ast.unparse(b) for b in node.bases] if isinstance(node, ast.ClassDef) else []
            if bases and node.name in exceptions - BUILTIN_BASES - SIGNALS \
                    and not {b.rpartition(".")[2] for b in bases} & SIGNALS:
                found.append((module, node.name, bases))
    return found


CLASSES = _exception_classes()


def test_the_scan_finds_the_known_errors():
    names = {name for _, name, _ in CLASSES}
    assert "CampaignInterrupted" not in names  # a KeyboardInterrupt, not an error
    assert {"ParameterError", "FmuError", "ScenarioError", "NativeBuildError", "ClusterError",
            "SchedulerLost", "OrthoglideError"} <= names


@pytest.mark.parametrize("module, name, bases", [c for c in CLASSES if c[1] != "OrthoglideError"],
                         ids=[c[1] for c in CLASSES if c[1] != "OrthoglideError"])
def test_every_error_derives_from_the_base_and_lives_in_its_package_errors_module(module, name, bases):
    assert module.rpartition(".")[2] == "errors", f"{module}.{name}: define it in its package's errors module"
    cls = getattr(importlib.import_module(module), name)
    assert issubclass(cls, OrthoglideError), f"{module}.{name} does not derive from OrthoglideError"


def test_the_base_is_defined_once_and_imports_nothing():
    base = [(m, n) for m, n, _ in CLASSES if n == "OrthoglideError"]
    assert base == [("orthoglide_errors", "OrthoglideError")]
    tree = ast.parse((ROOT / "src" / "orthoglide_errors" / "__init__.py").read_text(encoding="utf-8"))
    assert not [n for n in ast.walk(tree) if isinstance(n, (ast.Import, ast.ImportFrom))]


def test_one_except_catches_errors_of_every_floor():
    from orchestration.errors import SpecError
    from orthoglide.errors import ScenarioError
    from orthoglide_model import RobotParameters

    with pytest.raises(OrthoglideError, match="leg_length_1"):
        RobotParameters(leg_length_1=-1.0)
    for error in (SpecError("bad connection"), ScenarioError("bad scenario")):
        with pytest.raises(OrthoglideError):
            raise error


def test_the_errors_keep_their_builtin_bases():
    """The CLI maps ValueError to exit 2: a usage error stays one."""
    from orthoglide.errors import RunFailed, RunRejected, ScenarioError

    assert issubclass(ScenarioError, ValueError) and issubclass(RunRejected, ValueError)
    assert issubclass(RunFailed, RuntimeError) and not issubclass(RunFailed, ValueError)
