"""Build the documentation site: the user's guide (README.md, docs/*.md), the examples with their
figures and the API reference from the numpydoc docstrings, as HTML that opens from disk.

    python scripts/build_docs.py [--out build/docs] [--figures DIR | --run-examples] [--strict]

The Sphinx source is staged in ``OUT/source``: docs/site/ (conf.py, index, API pages), README.md as
``guide.md``, docs/*.md and docs/hosts/*.md, one page per script of examples/ (its docstring, its
code, its figure from ``--figures``), then built into ``OUT/html``. ``--run-examples`` first runs
every example into ``OUT/figures``. ``--strict``: Sphinx warnings are errors. Every build then
checks each internal link of the HTML (files and ``#anchors``) and exits 1 naming the broken ones.
"""

from __future__ import annotations

import argparse
import ast
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = ROOT / "examples"


def example_scripts() -> list[Path]:
    """The example scripts, in name order."""
    return sorted(EXAMPLES.glob("*.py"))


def run_examples(figures: Path, fmus: str = "fmus", extra: dict[str, list[str]] | None = None) -> dict[str, str]:
    """Run every example with ``--out figures``; name -> what it printed (stdout).

    Raises
    ------
    RuntimeError
        Naming the example that failed, with its output.
    """
    printed = {}
    for script in example_scripts():
        argv = [sys.executable, str(script), "--out", str(figures), "--fmus", fmus, *(extra or {}).get(script.stem, [])]
        done = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
        if done.returncode != 0:
            raise RuntimeError(f"example {script.name} failed (exit {done.returncode}):\n{done.stdout}\n{done.stderr}")
        printed[script.stem] = done.stdout
    return printed


def _example_page(script: Path, figures: Path) -> str:
    doc = ast.get_docstring(ast.parse(script.read_text(encoding="utf-8"))) or script.stem
    title, _, body = doc.partition("\n")
    figure = figures / f"{script.stem}.png"
    lines = [f"# {title.strip()}", "", body.strip(), "", f"Source: `examples/{script.name}`", "",
             f"```{{literalinclude}} _code/{script.name}", ":language: python", "```", ""]
    if figure.is_file():
        lines += [f"```{{image}} _figures/{figure.name}", f":alt: the figure of {script.name}", "```", ""]
    else:
        lines += [f"*(No figure here: this site was built without running the examples; `make docs` runs them.)*", ""]
    return "\n".join(lines)


def stage(source: Path, figures: Path | None) -> None:
    """Write the Sphinx source folder ``source`` (replaced if present)."""
    if source.exists():
        shutil.rmtree(source)
    shutil.copytree(ROOT / "docs" / "site", source)
    guide = (ROOT / "README.md").read_text(encoding="utf-8")
    (source / "guide.md").write_text(guide, encoding="utf-8")
    for page in sorted((ROOT / "docs").glob("*.md")) + sorted((ROOT / "docs" / "hosts").glob("*.md")):
        target = source / page.relative_to(ROOT / "docs")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(page, target)
    (source / "examples" / "_code").mkdir(parents=True)
    if figures is not None and figures.is_dir():
        shutil.copytree(figures, source / "examples" / "_figures", ignore=shutil.ignore_patterns("*.csv", "*.json",
                                                                                               "*.ssp", "*.fmu"))
    names = []
    for script in example_scripts():
        shutil.copyfile(script, source / "examples" / "_code" / script.name)
        (source / "examples" / f"{script.stem}.md").write_text(
            _example_page(script, figures if figures is not None else source / "none"), encoding="utf-8")
        names.append(script.stem)
    index = ["# Examples", "", "Each script answers one question; it runs from the repository's root after "
             "`make fmus` (`.venv/bin/python examples/NAME.py`) and writes its figure into `--out` "
             "(default `results/examples`).", "", "```{toctree}", ":maxdepth: 1", "", *names, "```", ""]
    (source / "examples" / "index.md").write_text("\n".join(index), encoding="utf-8")


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links: list[str] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        values = dict(attrs)
        if "id" in values:
            self.ids.add(values["id"])
        if tag == "a" and "name" in values:
            self.ids.add(values["name"])
        for key in ("href", "src"):
            if values.get(key):
                self.links.append(values[key])


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8", errors="replace"))
    return parser


def check_links(html: Path) -> list[str]:
    """Every broken internal link of the HTML pages under ``html``: ``page: link (reason)``.

    A link is internal when it has no scheme (``http:``, ``mailto:``, ...); it must name a file
    under ``html`` and, with a ``#fragment``, an element with that id in it. Absolute paths would
    not open from disk: they are broken too.
    """
    pages = {p: _parse(p) for p in sorted(html.rglob("*.html"))}
    broken = []
    for page, parsed in pages.items():
        for link in parsed.links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc:
                continue
            if parts.path.startswith("/"):
                broken.append(f"{page.relative_to(html)}: {link} (an absolute path)")
                continue
            target = (page.parent / unquote(parts.path)).resolve() if parts.path else page.resolve()
            if not target.is_file():
                broken.append(f"{page.relative_to(html)}: {link} (no such file)")
                continue
            if parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{page.relative_to(html)}: {link} (no anchor #{parts.fragment})")
    return broken


def build(out: Path, figures: Path | None, strict: bool) -> tuple[int, list[str]]:
    """Stage and build the site into ``out/html``; (Sphinx's exit code, broken internal links)."""
    from sphinx.cmd.build import build_main

    source = out / "source"
    stage(source, figures)
    argv = ["-b", "html", "-q", "-d", str(out / "doctrees"), str(source), str(out / "html")]
    if strict:
        argv[2:2] = ["-W", "--keep-going"]
    argv[0:0] = ["-E"]  # a fresh environment: every page read again, every warning shown
    code = build_main(argv)
    return code, (check_links(out / "html") if code == 0 else [])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="build/docs", help="output folder (default: build/docs)")
    parser.add_argument("--figures", default=None, help="folder of the examples' figures (default: OUT/figures)")
    parser.add_argument("--run-examples", action="store_true", help="run every example into OUT/figures first")
    parser.add_argument("--fmus", default="fmus", help="folder of the built FMUs, for --run-examples")
    parser.add_argument("--strict", action="store_true", help="Sphinx warnings are errors")
    args = parser.parse_args(argv)
    out = Path(args.out).resolve()
    figures = Path(args.figures).resolve() if args.figures else out / "figures"
    if args.run_examples:
        for name, text in run_examples(figures, args.fmus).items():
            print(f"example {name}: {text.strip().splitlines()[-1]}")
    code, broken = build(out, figures, args.strict)
    if code != 0:
        print(f"build_docs: sphinx failed (exit {code})", file=sys.stderr)
        return 1
    if broken:
        print("build_docs: broken internal links:\n  " + "\n  ".join(broken), file=sys.stderr)
        return 1
    print(f"built {out / 'html' / 'index.html'} ({sum(1 for _ in (out / 'html').rglob('*.html'))} pages, "
          "every internal link checked)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
