"""How deep a command's calls go: the frames of upu3 under ``main`` of ``upu3 solve``, found
with :func:`sys.setprofile` (every Python call of the run, the library's and the app's).

From ``main`` to the call of the compiled kernel (the numba dispatcher, called by
:func:`upu3.dynamics.batch.solve_batch`) at most 6 frames of upu3, and no call under
``main`` deeper than 9: a reader follows a command to its computation in a few steps.
"""

from __future__ import annotations

import contextlib
import functools
import io
import sys
from pathlib import Path

import pytest

import upu3
from upu3.app import cli
from upu3.dynamics import batch

PACKAGE = str(Path(upu3.__file__).resolve().parent)
KERNEL_DEPTH = 6  # main -> ... -> the glue that calls the dispatcher
DEEPEST = 9


@functools.cache
def _module(filename: str) -> str | None:
    """The path of ``filename`` in the package (``dynamics/api.py``), None outside it."""
    path = str(Path(filename).resolve())
    return path[len(PACKAGE) + 1 :] if path.startswith(PACKAGE + "/") else None


def _stack(frame, top) -> list[str] | None:
    """The upu3 frames from ``top`` (a code object) down to ``frame``, as
    ``module:function``; None when ``frame`` is not under ``top``."""
    stack = []
    while frame is not None:
        code = frame.f_code
        module = _module(code.co_filename)
        if module is not None:
            stack.append(f"{module}:{code.co_name}")
        if code is top:
            return stack[::-1]
        frame = frame.f_back
    return None


def profile_depths(argv: list[str]) -> tuple[list[str], list[list[str]]]:
    """``main(argv)`` profiled: the deepest stack of upu3 frames under ``main``, and each
    stack that reached the kernel's glue (:func:`~upu3.dynamics.batch.solve_batch`)."""
    deepest: list[str] = []
    kernel: list[list[str]] = []
    top, glue = cli.main.__code__, batch.solve_batch.__code__

    def profile(frame, event, _arg):
        nonlocal deepest
        if event != "call":
            return
        stack = _stack(frame, top)
        if stack is None:
            return
        if len(stack) > len(deepest):
            deepest = stack
        if frame.f_code is glue:
            kernel.append(stack)

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        sys.setprofile(profile)
        try:
            status = cli.main(argv)
        finally:
            sys.setprofile(None)
    assert status in (0, None) and out.getvalue()
    return deepest, kernel


@pytest.fixture(scope="module")
def depths():
    upu3.solve_motion(upu3.Manipulator.paper(), upu3.paper_motion("combined"), [0.0, 1.0])
    return profile_depths(["solve", "--case", "combined"])


def test_the_library_reaches_the_kernel_in_three_frames(depths):
    # From the public entry (solve_motion_chunks, whose iterator the app consumes) to the
    # glue that calls numba's dispatcher: the entry, the core, the glue at most.
    _, kernel = depths
    assert kernel, "the compiled kernel was not called"
    for stack in kernel:
        library = stack[next(i for i, where in enumerate(stack) if where.startswith("dynamics/")) :]
        assert len(library) <= 3, " -> ".join(stack)
        assert library[-1] == "dynamics/batch.py:solve_batch"


def test_solve_reaches_the_kernel_in_six_frames(depths):
    _, kernel = depths
    longest = max(kernel, key=len)
    assert len(longest) <= KERNEL_DEPTH, " -> ".join(longest)


def test_no_call_under_main_is_more_than_nine_frames_deep(depths):
    deepest, _ = depths
    assert len(deepest) <= DEEPEST, " -> ".join(deepest)
