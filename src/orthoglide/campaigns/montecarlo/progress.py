"""The progress of a Monte Carlo campaign: samples done, simulations per second, time left.

A sample is done when every controller's task on it has finished (or failed). The rate is the
simulations (runs) finished by this call over its elapsed time; the time left is the runs still to
do at that rate. On a terminal: a tqdm bar on stderr; elsewhere (CI logs, a redirected stderr): a
plain line every 10 % of the samples; nothing when disabled.
"""

from __future__ import annotations

import math
import sys
import time
from typing import Callable

__all__ = ["CampaignProgress", "format_duration"]


def format_duration(seconds: float) -> str:
    """``1h02m``, ``3m05s``, ``42s`` or ``?`` (unknown) for a duration in seconds."""
    if not math.isfinite(seconds) or seconds < 0:
        return "?"
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600}h{s % 3600 // 60:02d}m"
    if s >= 60:
        return f"{s // 60}m{s % 60:02d}s"
    return f"{s}s"


class CampaignProgress:
    """Counts samples and runs as tasks finish and shows them.

    Parameters
    ----------
    samples : int
        Samples of the campaign N.
    done_samples : int
        Samples already complete before this call (``--resume``).
    runs_to_do : int
        Simulations this call is expected to run (3 per task).
    enabled : bool
        Show anything at all.
    clock : callable
        Monotonic time [s] (a parameter for tests).
    """

    def __init__(self, samples: int, done_samples: int, runs_to_do: int, enabled: bool = True,
                 clock: Callable[[], float] = time.perf_counter):
        self.samples, self.done_samples = samples, done_samples
        self.runs_to_do, self.runs_done = runs_to_do, 0
        self._open: dict[int, int] = {}  # sample -> tasks of it not finished yet (bounded by the in-flight ones)
        self._clock, self._start = clock, clock()
        self._shown_tenth = 10 * done_samples // max(samples, 1)
        self._bar = None
        self._lines = enabled and not sys.stderr.isatty()
        if enabled and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=samples, initial=done_samples, desc="montecarlo", unit="sample",
                             file=sys.stderr,  # tqdm puts ", " before the postfix
                             bar_format="{desc}: {n}/{total} samples |{bar}|{postfix}")

    def expect(self, sample: int, tasks: int) -> None:
        """Sample ``sample`` has ``tasks`` tasks to run in this call."""
        self._open[sample] = tasks

    @property
    def rate(self) -> float:
        """Runs finished per second of this call [1/s] (nan before the first)."""
        elapsed = self._clock() - self._start
        return self.runs_done / elapsed if self.runs_done and elapsed > 0 else math.nan

    @property
    def time_left(self) -> float:
        """Estimated seconds until the last run [s] (nan while the rate is unknown)."""
        rate = self.rate
        return max(self.runs_to_do - self.runs_done, 0) / rate if rate > 0 else math.nan

    def status(self) -> str:
        return (f"{self.done_samples}/{self.samples} samples, {self.rate:.1f} runs/s, "
                f"{format_duration(self.time_left)} left")

    def task_done(self, sample: int, runs: int, planned_runs: int) -> None:
        """One task of ``sample`` finished after ``runs`` simulations (of ``planned_runs``: a task that
        failed early leaves fewer runs to do)."""
        self.runs_done += runs
        self.runs_to_do -= planned_runs - runs
        left = self._open.get(sample, 1) - 1
        if left > 0:
            self._open[sample] = left
        else:
            self._open.pop(sample, None)
            self.done_samples += 1
        self._show()

    def _show(self) -> None:
        if self._bar is not None:
            self._bar.n = self.done_samples
            self._bar.set_postfix_str(f"{self.rate:.1f} runs/s, {format_duration(self.time_left)} left")
        elif self._lines:
            tenth = 10 * self.done_samples // max(self.samples, 1)
            if tenth > self._shown_tenth:
                self._shown_tenth = tenth
                print(f"montecarlo: {self.status()}", file=sys.stderr, flush=True)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
