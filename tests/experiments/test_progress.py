"""Progress: plain lines with an ETA at least every few seconds of wall time."""

import io

from loco_drake.experiments import progress as progress_module
from loco_drake.experiments.progress import ProgressBar


class _Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_plain_lines_come_every_log_interval_with_an_eta(monkeypatch):
    """Off a terminal, a line is printed at the first update, then once per
    ``log_interval`` of wall time (not per share of the total), and at the end; each line
    carries the ETA from the mean rate so far."""
    clock = _Clock()
    monkeypatch.setattr(progress_module.time, "perf_counter", clock)
    stream = io.StringIO()
    bar = ProgressBar(1000.0, "walk flat", stream=stream, log_interval=5.0)
    for step in range(1, 61):  # 60 updates, 1 s of wall time each, 1 unit of progress each
        clock.now += 1.0
        bar.update(float(step))
    bar.update(1000.0)
    bar.close()
    lines = stream.getvalue().splitlines()
    assert len(lines) == 12 + 1  # at 1, 6, ..., 56 s of wall time, and the end
    assert lines[0].startswith("walk flat: 0% (1.00/1000.00, 1.0s wall, ETA 999s)")
    assert "(56.00/1000.00, 56.0s wall, ETA 944s)" in lines[-2]  # 1 unit/s, 944 left
    assert lines[-1].startswith("walk flat: 100%") and lines[-1].endswith("ETA 0s)")


def test_tty_uses_a_tqdm_bar():
    """On a terminal the bar is tqdm's, drawn in place with the unit and remaining time."""

    class Tty(io.StringIO):
        def isatty(self):
            return True

    stream = Tty()
    with ProgressBar(2.0, "stand", stream=stream) as bar:
        bar.update(1.0)
        bar.update(2.0)
    text = stream.getvalue()
    assert "\r" in text and "stand" in text and "2.00/2.00 s" in text
