"""The repository explains itself: no file points at a document outside it or at a tracker issue,
and every repository path that a file names exists."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TEXT_SUFFIXES = {".py", ".md", ".c", ".h", ".txt", ".toml", ".sh", ".patch", ".json", ".csv", ""}
# the outside design notes (the repository's own is docs/design.md) and tracker numbers
OUTSIDE = re.compile(r"(?-i:DESIGN\.md)|\.\./shared/|\b(?:issue|ticket)s? ?#?\d+\b", re.IGNORECASE)
PATH = re.compile(r"(?<![\w./-])((?:docs|native|references|src|tests|bench|orchestration|scripts)/[\w./-]*\w"
                  r"\.(?:md|py|c|h|csv|sh|patch))\b")  # not .json: bench writes its results there


def tracked_files() -> list[Path]:
    listing = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
    files = [ROOT / name for name in listing.stdout.splitlines()]
    return [f for f in files if f.is_file() and f.suffix in TEXT_SUFFIXES]


FILES = tracked_files()


def test_the_listing_covers_code_docs_and_c():
    names = {f.relative_to(ROOT).as_posix() for f in FILES}
    assert {"README.md", "docs/design.md", "native/common/robot.c", "orchestration/master.py"} <= names


def _lines_matching(pattern: re.Pattern, path: Path):
    for number, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
        for match in pattern.finditer(line):
            yield number, match.group(0 if pattern is OUTSIDE else 1)


def test_no_file_names_a_document_outside_the_repository_or_a_tracker_issue():
    this = Path(__file__).resolve()
    found = [f"{f.relative_to(ROOT)}:{n}: {text}" for f in FILES if f != this
             for n, text in _lines_matching(OUTSIDE, f)]
    assert not found, "write the reason into the repository instead:\n" + "\n".join(found)


@pytest.mark.parametrize("suffix", [".md", ".py", ".c"])
def test_every_repository_path_named_exists(suffix):
    missing = [f"{f.relative_to(ROOT)}:{n}: {path}" for f in FILES if f.suffix == suffix
               for n, path in _lines_matching(PATH, f) if not (ROOT / path).exists()]
    assert not missing, "these files name paths that are not in the repository:\n" + "\n".join(missing)
