"""Reading the ``VectorLogSink``\\ s of a built diagram."""

from __future__ import annotations

import numpy as np


def read_logs(logs: dict, root_context, time_key: str = "state"):
    """The sample times of ``logs[time_key]`` and a reader of the others.

    Returns:
        ``(t, rows)``: ``t`` (T,) [s]; ``rows(name)`` the samples of ``logs[name]`` as rows
        (T, n), cut to the length of ``t``, or None when there is no such log.
    """
    data = {name: sink.FindLog(root_context) for name, sink in logs.items()}
    t = np.asarray(data[time_key].sample_times())
    n = t.size

    def rows(name):
        return data[name].data().T[:n] if name in data else None

    return t, rows
