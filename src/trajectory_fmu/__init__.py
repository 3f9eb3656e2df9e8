"""Source of the TrajectoryGenerator FMU (the script ``TrajectoryGenerator.py`` is what pythonfmu bundles)."""
