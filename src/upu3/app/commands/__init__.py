"""The commands of ``upu3``, one module each: ``register(subparsers)`` adds the command,
its options and help, and ``run(args)`` carries it out: it reads its inputs (for a
command that takes a motion, :meth:`upu3.app.inputs.RunInputs.from_args`), calls one
library function, and formats what it returns. No physics here: the Python API gives
the same answers. :func:`upu3.app.cli.build_parser` assembles them, in the order of
``upu3 --help``.
"""
