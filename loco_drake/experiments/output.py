"""Result directories that are written whole or not at all, and the files inside them.

A run writes into a fresh temporary directory beside ``--out`` (``.<name>.<random>.tmp``);
:meth:`ResultDirectory.commit` replaces ``--out`` by it with two renames, during which
SIGINT is held back, so ``--out`` is always either the previous result or the new one.
A failure or SIGINT before the commit removes the temporary directory and leaves the
previous result untouched. Opening the directory checks that ``--out`` can be written
before anything is simulated.

Only the standard library and numpy are used here, so every command can import it cheaply.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import shutil
import signal
import tempfile
import threading
from dataclasses import asdict, is_dataclass
from pathlib import Path

import numpy as np

from loco_drake.errors import ConfigError

#: Name of the metrics file in a result directory.
METRICS_FILE = "metrics.json"


class ResultDirectory:
    """A result directory ``out`` written atomically.

    Usage::

        with ResultDirectory(out) as result:
            write_metrics(result.path / "metrics.json", metrics)
            result.commit()          # out is now the new result

    Leaving the ``with`` block without :meth:`commit` (an exception, a SIGINT) removes the
    temporary directory; ``out`` keeps its previous content.

    Args:
        out: the result directory. It may exist (it is replaced as a whole), but it must
            not be a file, and its parent must be a writable directory (created if absent).

    Raises:
        ConfigError: ``out`` names a file, or its parent cannot be created or written.
    """

    def __init__(self, out) -> None:
        self.out = Path(out)
        self.path: Path | None = None
        self.committed = False

    def __enter__(self):
        self.path = _make_temporary_dir(self.out)
        return self

    def __exit__(self, *exc) -> None:
        if not self.committed and self.path is not None:
            shutil.rmtree(self.path, ignore_errors=True)

    def commit(self) -> Path:
        """Replace ``out`` by the written directory; returns ``out``."""
        if self.path is None or self.committed:
            raise RuntimeError("commit() needs an open, uncommitted ResultDirectory")
        with _sigint_held():
            old = None
            if self.out.exists() or self.out.is_symlink():
                old = self.out.with_name(f".{self.out.name}.{os.getpid()}.old")
                shutil.rmtree(old, ignore_errors=True)
                os.replace(self.out, old)
            os.replace(self.path, self.out)
            self.committed = True
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
        return self.out


def check_output_dir(out) -> Path:
    """Check that ``out`` can become a result directory (see :class:`ResultDirectory`);
    returns it as a ``Path``. Creates the missing parents."""
    out = Path(out)
    probe = _make_temporary_dir(out)
    shutil.rmtree(probe, ignore_errors=True)
    return out


def _make_temporary_dir(out: Path) -> Path:
    if out.exists() and not out.is_dir():
        raise ConfigError(f"--out={str(out)!r} is a file, not a directory")
    parent = out.absolute().parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        path = Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=".tmp", dir=parent))
        os.chmod(path, 0o777 & ~_umask())  # mkdtemp makes it private; a result is not
        return path
    except OSError as exc:
        reason = exc.strerror or type(exc).__name__
        raise ConfigError(f"--out={str(out)!r} cannot be written: {reason} "
                          f"({exc.filename or parent})") from exc


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextlib.contextmanager
def _sigint_held():
    """Defer SIGINT (in the main thread) until the block has finished."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    received = []
    previous = signal.signal(signal.SIGINT, lambda *args: received.append(args))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if received and callable(previous):
            previous(*received[0])
        elif received:
            raise KeyboardInterrupt


def to_jsonable(value):
    """Convert numpy scalars/arrays, paths, tuples, dataclasses to JSON types; NaN/inf → None."""
    if isinstance(value, dict):
        return {str(k): to_jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [to_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return to_jsonable(value.tolist())
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        v = float(value)
        return v if math.isfinite(v) else None
    if isinstance(value, Path):
        return str(value)
    if is_dataclass(value) and not isinstance(value, type):
        return to_jsonable(asdict(value))
    if value is None or isinstance(value, str):
        return value
    raise ConfigError(f"metrics value {value!r} of type {type(value).__name__} is not JSON-able")


def write_metrics(path, metrics: dict) -> Path:
    """Write ``metrics`` as indented JSON to ``path`` (parents created); return the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(to_jsonable(metrics), indent=2, allow_nan=False) + "\n")
    return path


def default_out_dir(command: str, scenario: str) -> Path:
    """The default output directory ``out/<command>/<scenario>/`` (relative, not created)."""
    return Path("out") / command / scenario


def save_signal_log(path, **arrays) -> Path:
    """Save named signal arrays to a compressed ``.npz`` file (parents created).

    Example: ``save_signal_log(out / "log.npz", t=t, com=com, dcm=dcm)``.
    """
    if not arrays:
        raise ConfigError("save_signal_log needs at least one array")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, **{k: np.asarray(v) for k, v in arrays.items()})
    return path
