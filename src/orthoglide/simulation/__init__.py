"""One closed-loop scenario as a co-simulation: the :class:`~.scenarios.Scenario` and the system
it builds (:mod:`.scenarios`), its run through the FMPy master with a result CSV and JSON
side-car (:mod:`.runner`), and the same loop on the plain Python objects without FMI
(:mod:`.direct`)."""
