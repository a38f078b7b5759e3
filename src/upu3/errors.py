"""Exceptions raised by upu3 for bad input.

Every error names the parameter, the value it received and the rule it broke,
so that the command line can print it as one line.
"""

from __future__ import annotations


class Upu3Error(ValueError):
    """Base class of every user-facing error of upu3."""


class ConfigError(Upu3Error):
    """A manipulator description (TOML file or constructor argument) is invalid."""


class MotionError(Upu3Error):
    """A motion, a time grid or an array of samples is invalid."""


class UnreachablePoseError(Upu3Error):
    """A platform pose cannot be reached by one of the legs."""


class SingularPoseError(Upu3Error):
    """A platform pose is at (or numerically at) a singular configuration."""


class NearSingularWarning(UserWarning):
    """A pose is close to a singular configuration: results lose accuracy there."""
