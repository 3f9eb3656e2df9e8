"""Source of the OrthoglidePlant FMU (the script ``OrthoglidePlant.py`` is what pythonfmu bundles)."""
