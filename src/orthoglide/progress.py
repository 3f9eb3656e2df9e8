"""The progress display of every command: a tqdm bar on a terminal, plain lines (or nothing) in
logs. All progress output goes to stderr, so that stdout carries only the results."""

from __future__ import annotations

import sys
from typing import Callable

__all__ = ["progress_callback", "task_bar"]


def progress_callback(label: str, unit: str = "step", lines: bool = False) -> Callable[[int, int], None] | None:
    """A progress callback ``(done, total)``: a tqdm bar on a terminal; elsewhere (CI logs) a line
    every 10 % if ``lines``, else nothing (None)."""
    if not sys.stderr.isatty():
        if not lines:
            return None
        shown = [-1]

        def report(done: int, total: int) -> None:
            tenth = 10 * done // max(total, 1)
            if tenth > shown[0]:
                shown[0] = tenth
                print(f"{label}: {done}/{total} {unit}s", file=sys.stderr, flush=True)
        return report

    from tqdm import tqdm

    bar = tqdm(total=None, desc=label, unit=unit, leave=False, file=sys.stderr)

    def update(done: int, total: int) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()
        if done >= total:
            bar.close()
    return update


def task_bar(total: int, label: str, unit: str, enabled: bool = True):
    """A tqdm bar counting ``total`` items (``update(1)`` per item, then ``close()``); silent when
    not ``enabled`` or when stderr is not a terminal."""
    from tqdm import tqdm

    return tqdm(total=total, desc=label, unit=unit, file=sys.stderr, disable=not (enabled and sys.stderr.isatty()))
