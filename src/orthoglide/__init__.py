"""orthoglide-fmi, the application layer over the model, control and FMU packages.

Subpackages by concern: :mod:`.cli` (the ``orthoglide`` command line), :mod:`.simulation` (one
scenario through the FMPy master), :mod:`.analysis` (metrics, figures, reports),
:mod:`.campaigns` (the paper campaign, Monte Carlo), :mod:`.interop` (SSP, third-party hosts);
:mod:`.build` builds the FMUs and :mod:`.progress` is the one progress display. Imports go one
way (cli -> campaigns -> analysis/interop -> simulation); tests/test_import_graph.py keeps it so.
"""

__version__ = "0.1.0"
