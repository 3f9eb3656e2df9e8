# Sphinx configuration of the documentation site; built by scripts/build_docs.py (make docs), which
# stages this folder with README.md, docs/*.md and the examples into one source folder.
import orthoglide

project = "orthoglide-fmi"
author = "the orthoglide-fmi authors"
release = version = orthoglide.__version__
extensions = ["myst_parser", "sphinx.ext.autodoc", "numpydoc"]
source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
exclude_patterns = ["_build"]
myst_heading_anchors = 3  # README's #platforms and the like
myst_enable_extensions = ["dollarmath"]
autodoc_member_order = "bysource"
autodoc_typehints = "none"  # numpydoc's Parameters sections carry the types and units
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
html_theme = "alabaster"
html_theme_options = {"nosidebar": False, "page_width": "1100px", "font_family": "sans-serif",
                      "head_font_family": "sans-serif"}
html_copy_source = False
html_show_sourcelink = False
html_last_updated_fmt = None
