"""orthoglide-fmi: build, scenarios, metrics, plots and the ``orthoglide`` command line."""

__version__ = "0.1.0"
