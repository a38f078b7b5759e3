"""The version of upu3 (one place; the package and the command line read it)."""

__version__ = "0.1.0"
