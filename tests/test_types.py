"""Types that check (issue 25, item 8): every annotation of the public API resolves at run
time, as typing.get_type_hints (and the tools built on it) reads it."""

from __future__ import annotations

import inspect
import typing

import upu3


def test_every_public_annotation_resolves():
    unresolved = []
    for name in upu3.__all__:
        item = getattr(upu3, name)
        if not callable(item):
            continue
        members = [(name, item)]
        if inspect.isclass(item):
            members += [
                (f"{name}.{key}", value)
                for key, value in vars(item).items()
                if inspect.isfunction(value) and not key.startswith("_")
            ]
        for label, member in members:
            try:
                typing.get_type_hints(member)
            except NameError as error:
                unresolved.append(f"{label}: {error}")
    assert not unresolved, unresolved
    hints = typing.get_type_hints(upu3.inverse_dynamics)
    assert hints["manipulator"] == upu3.Manipulator | upu3.Model
