"""Progress of a campaign: cases done, fell, failed and running.

On a terminal it is a ``tqdm`` bar of cases with the counts as its postfix; otherwise a
plain line at the first update, then whenever
:data:`~loco_drake.experiments.progress.LOG_INTERVAL_S` seconds of wall time have passed,
and at the end, each with the ETA from the rate of the cases run so far (the cases read
back from an earlier run do not count towards the rate).
"""

from __future__ import annotations

import math
import sys
import time

from loco_drake.experiments.progress import LOG_INTERVAL_S
from loco_drake.tools.validation import check_positive


class CampaignProgress:
    """Progress of ``total`` cases (an estimate in bisection mode, updated as it goes).

    Args:
        total: cases expected.
        label: text before the counts.
        stream: output stream (default ``sys.stderr``).
        log_interval: [s] wall time between plain lines.
    """

    def __init__(self, total: int, label: str = "campaign", stream=None,
                 log_interval: float = LOG_INTERVAL_S) -> None:
        self.total = max(int(total), 0)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.log_interval = check_positive("log_interval", log_interval)
        isatty = getattr(self.stream, "isatty", None)
        self.is_tty = bool(isatty()) if callable(isatty) else False
        self.done = self.fell = self.failed = self.running = self.resumed = 0
        self._start = time.perf_counter()
        self._next_log = self._start
        self._closed = False
        self._printed = None
        self._bar = None
        if self.is_tty:
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, desc=label, unit="case", file=self.stream,
                             dynamic_ncols=True, leave=True)

    def update(self, *, done: int, fell: int, failed: int, running: int,
               resumed: int = 0, total: int | None = None) -> None:
        """Report the counts: cases ``done`` (``resumed`` of them read back), of them
        ``fell`` (not survived) and ``failed`` (an error), and ``running``."""
        self.done, self.fell, self.failed = done, fell, failed
        self.running, self.resumed = running, resumed
        if total is not None:
            self.total = max(int(total), done)
        if self._bar is not None:
            self._bar.total = self.total
            self._bar.n = done
            self._bar.set_postfix_str(f"fell={fell} failed={failed} running={running}",
                                      refresh=False)
            self._bar.refresh()
            return
        now = time.perf_counter()
        if now >= self._next_log or (self.total and done >= self.total):
            self._line(now)
            self._next_log = now + self.log_interval

    def eta(self, now: float | None = None) -> float:
        """[s] estimated wall time left, from the mean rate of the cases run (inf before
        the first)."""
        now = time.perf_counter() if now is None else now
        ran = self.done - self.resumed
        if ran <= 0:
            return math.inf
        return (now - self._start) * max(self.total - self.done, 0) / ran

    def _line(self, now: float) -> None:
        eta = self.eta(now)
        eta_text = "?" if not math.isfinite(eta) else f"{eta:.0f}s"
        self.stream.write(f"{self.label}: {self.done}/{self.total} cases done, "
                          f"{self.fell} fell, {self.failed} failed, {self.running} running "
                          f"({now - self._start:.1f}s wall, ETA {eta_text})\n")
        self.stream.flush()
        self._printed = (self.done, self.fell, self.failed, self.running)

    def close(self) -> None:
        """Finish the bar (off a terminal: a last line, unless it would repeat one)."""
        if self._closed:
            return
        self._closed = True
        if self._bar is not None:
            self._bar.close()
        elif self._printed != (self.done, self.fell, self.failed, self.running):
            self._line(time.perf_counter())

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()
