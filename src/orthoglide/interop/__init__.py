"""The FMUs outside our master: the SSP 1.0 export and reader (:mod:`.ssp`) and the third-party
co-simulation hosts that run it (:mod:`.hosts`: ecos, libcosim, FMPy's ``simulate_ssp``)."""
