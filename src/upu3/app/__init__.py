"""The command line (``upu3``), ``upu3 reproduce`` and its figures. The library never
imports this package."""
