"""Exceptions raised by loco-drake.

Every user-facing check raises a subclass of :class:`LocoDrakeError`.  Bad input is a
:class:`ConfigError`, which is also a :class:`ValueError`, so callers that catch
``ValueError`` keep working; its message names the offending field and value.
"""


class LocoDrakeError(Exception):
    """Base class of all loco-drake errors."""


class ConfigError(LocoDrakeError, ValueError):
    """An input or configuration value is invalid (message names field and value)."""


class InfeasibleError(ConfigError):
    """A parameter set admits no feasible plan (e.g. a target out of reach)."""


class SimulationError(LocoDrakeError):
    """A simulation stopped before its end: it diverged (a non-finite state, a Drake or
    solver error) or a system failed while stepping (e.g. a dead controller worker)."""
