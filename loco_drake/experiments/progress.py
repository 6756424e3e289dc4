"""Progress of a simulation: a tqdm bar on a terminal, plain lines with an ETA otherwise."""

from __future__ import annotations

import math
import sys
import time

from loco_drake.tools.validation import check_positive

#: Wall time [s] between two plain progress lines (not on a terminal).
LOG_INTERVAL_S = 5.0


class ProgressBar:
    """Progress of a quantity from 0 to ``total`` (e.g. simulated time [s]).

    On a terminal it is a ``tqdm`` bar (rate and ETA); when the stream is not a terminal (a
    log file, CI) it prints a plain line, with the ETA, at the start, then whenever
    ``log_interval`` seconds of wall time have passed, and at the end.

    Args:
        total: value that means "done" (> 0).
        label: text printed before the bar.
        stream: output stream (default ``sys.stderr``).
        log_interval: [s] wall time between plain lines.
        unit: unit of ``total`` shown on the bar.
    """

    def __init__(self, total: float, label: str = "", stream=None,
                 log_interval: float = LOG_INTERVAL_S, unit: str = "s") -> None:
        self.total = check_positive("total", total)
        self.label = label
        self.stream = stream if stream is not None else sys.stderr
        self.log_interval = check_positive("log_interval", log_interval)
        isatty = getattr(self.stream, "isatty", None)
        self.is_tty = bool(isatty()) if callable(isatty) else False
        self._start = time.perf_counter()
        self._next_log = self._start
        self._value = 0.0
        self._closed = False
        self._bar = None
        if self.is_tty:
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, desc=label, unit=unit, file=self.stream,
                             dynamic_ncols=True, leave=True,
                             bar_format="{l_bar}{bar}| {n:.2f}/{total:.2f} {unit} "
                                        "[{elapsed}<{remaining}]")

    def update(self, value: float) -> None:
        """Report progress ``value`` (same unit as ``total``)."""
        value = min(max(float(value), 0.0), self.total)
        if self._bar is not None:
            self._bar.update(value - self._value)
            self._value = value
            return
        self._value = value
        now = time.perf_counter()
        if now >= self._next_log or value >= self.total:
            self._line(now)
            self._next_log = now + self.log_interval

    def eta(self, now: float | None = None) -> float:
        """[s] estimated wall time left, from the mean rate so far (inf before progress)."""
        now = time.perf_counter() if now is None else now
        if self._value <= 0.0:
            return math.inf
        return (now - self._start) * (self.total - self._value) / self._value

    def _line(self, now: float) -> None:
        eta = self.eta(now)
        eta_text = "?" if not math.isfinite(eta) else f"{eta:.0f}s"
        self.stream.write(f"{self.label}: {100 * self._value / self.total:.0f}% "
                          f"({self._value:.2f}/{self.total:.2f}, {now - self._start:.1f}s wall,"
                          f" ETA {eta_text})\n")
        self.stream.flush()

    def close(self) -> None:
        """Finish the bar."""
        if not self._closed and self._bar is not None:
            self._bar.close()
        self._closed = True

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class NoProgress:
    """The :class:`ProgressBar` interface doing nothing (``progress=False``)."""

    def update(self, value: float) -> None:
        """Ignore ``value``."""

    def close(self) -> None:
        """Nothing to finish."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None
