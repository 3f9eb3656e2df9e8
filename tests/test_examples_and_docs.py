"""examples/: every script runs (with small sizes), prints its answer and draws its figure; the
documentation site builds from them with no Sphinx warning, and every internal link of its HTML
resolves (scripts/build_docs.py, what `make docs` runs)."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
_spec = importlib.util.spec_from_file_location("build_docs", ROOT / "scripts" / "build_docs.py")
build_docs = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build_docs)

#: each example with small sizes (a few seconds each)
SMALL = {
    "how_good_is_this_run": ["--stop-time", "0.15"],
    "my_controller_against_the_papers": ["--stop-time", "0.15"],
    "load_mass_sweep": ["--masses", "1", "2", "--controllers", "gpc", "rgpc", "--stop-time", "0.3"],
    "ssp_in_ecos": ["--stop-time", "0.1"],
    "controller_fmu_around_my_plant": ["--stop-time", "0.15"],
}
PNG = b"\x89PNG\r\n\x1a\n"


def _number(pattern: str, text: str) -> float:
    match = re.search(pattern, text, re.MULTILINE)
    assert match, f"{pattern!r} not in:\n{text}"
    return float(match.group(1))


def _check_how_good(text: str) -> None:
    assert 0.0 < _number(r"^total RMSE eq\. 22: ([\d.]+) mm", text) < 0.2
    assert 1.0 < _number(r"force noise: ([\d.]+) N$", text) < 100.0  # RGPC: about 19 N
    assert [line.split()[0] for line in text.splitlines()[2:6]] == ["x", "y", "z", "total"]


def _check_my_controller(text: str) -> None:
    assert re.search(r"^best tracking: (paper's CTC|paper's RGPC|my CTC)", text, re.MULTILINE), text
    mine = _number(r"^my CTC \(ω_r = 80 rad/s\)\s+[\d.]+\s+([\d.]+)", text)
    papers = _number(r"^paper's CTC\s+[\d.]+\s+([\d.]+)", text)
    assert mine > papers  # the faster loop pays in force noise


def _check_sweep(text: str) -> None:
    for controller in ("gpc", "rgpc"):
        assert 1.7 < _number(rf"^{controller}: peak error x([\d.]+) for mass x2$", text) < 2.4


def _check_ecos(text: str) -> None:
    assert "ecos and our master agree on all 27 columns: True" in text


def _check_my_plant(text: str) -> None:
    assert 0.0 < _number(r"RMSE eq\. 22 over the motion: ([\d.]+) mm", text) < 0.2
    assert text.startswith("60 steps of 2.5 ms")


CHECKS = {"how_good_is_this_run": _check_how_good, "my_controller_against_the_papers": _check_my_controller,
          "load_mass_sweep": _check_sweep, "ssp_in_ecos": _check_ecos,
          "controller_fmu_around_my_plant": _check_my_plant}


@pytest.fixture(scope="module")
def examples(fmu_dir, tmp_path_factory):
    """(figures folder, name -> printed text) of every example, run once."""
    figures = tmp_path_factory.mktemp("example_figures")
    return figures, build_docs.run_examples(figures, str(fmu_dir), SMALL)


def test_every_example_is_run_and_checked():
    assert {p.stem for p in build_docs.example_scripts()} == set(SMALL) == set(CHECKS)


@pytest.mark.parametrize("name", sorted(SMALL))
def test_example_prints_its_answer_and_draws_its_figure(examples, name):
    figures, printed = examples
    CHECKS[name](printed[name])
    figure = figures / f"{name}.png"
    assert f"figure: {figure}" in printed[name]
    assert figure.read_bytes()[:8] == PNG


def test_docs_build_with_no_warning_and_every_internal_link_resolves(examples, tmp_path):
    figures, _ = examples
    code, broken = build_docs.build(tmp_path, figures, strict=True)
    assert code == 0 and broken == []
    html = tmp_path / "html"
    assert 'id="orthoglide.run"' in (html / "api.html").read_text(encoding="utf-8")  # the API reference
    assert 'id="orthoglide.analysis.metrics.rmse_eq22"' in (html / "analysis.html").read_text(encoding="utf-8")
    for name in SMALL:
        page = (html / "examples" / f"{name}.html").read_text(encoding="utf-8")
        assert f'src="../_images/{name}.png"' in page, name
    assert (html / "guide.html").is_file() and (html / "design.html").is_file()


def test_the_link_check_names_a_missing_file_a_missing_anchor_and_an_absolute_path(tmp_path):
    (tmp_path / "a.html").write_text('<p id="here"></p><a href="#here">ok</a><a href="b.html#there">1</a>'
                                     '<a href="c.html">2</a><img src="/abs.png"><a href="https://example.org">ok</a>'
                                     '<a href="b.html#elsewhere">ok</a>')
    (tmp_path / "b.html").write_text('<p id="elsewhere"></p>')
    assert build_docs.check_links(tmp_path) == ["a.html: b.html#there (no anchor #there)",
                                                "a.html: c.html (no such file)",
                                                "a.html: /abs.png (an absolute path)"]
