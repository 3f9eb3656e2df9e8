"""What is computed from result CSVs: the paper's metrics (:mod:`.metrics`,
:mod:`.force_metrics`, :mod:`.load_step`, :mod:`.table`), its figures
(:mod:`.plots`), the paper campaign's REPORT.md and claims (:mod:`.report`) and the comparison of
two results (:mod:`.compare`). Plain numpy/pandas/matplotlib, no FMI."""
