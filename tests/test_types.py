"""Types that check (issue 25, item 8): every annotation of the public API resolves at run
time, as typing.get_type_hints (and the tools built on it) reads it."""

from __future__ import annotations

import inspect
import typing

import numpy.typing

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
                if inspect.isfunction(value) and (key == "__init__" or not key.startswith("_"))
            ]
        for label, member in members:
            try:
                typing.get_type_hints(member)
            except NameError as error:
                unresolved.append(f"{label}: {error}")
    assert not unresolved, unresolved
    hints = typing.get_type_hints(upu3.inverse_dynamics)
    assert hints["manipulator"] == upu3.Manipulator | upu3.Model
    # the choices are Literals, the arrays ArrayLike (lists are accepted, as documented)
    assert typing.get_args(hints["method"]) == tuple(upu3.METHODS)
    assert typing.get_args(hints["engine"]) == tuple(upu3.ENGINES)
    assert typing.get_args(typing.get_type_hints(upu3.Solver.__init__)["method"]) == tuple(
        upu3.METHODS
    )
    assembly = typing.get_type_hints(upu3.forward_kinematics)["assembly"]
    assert typing.get_args(assembly) == ("below", "above")
    # ArrayLike prints as a Union of list, Sequence, ... on some numpy releases and as
    # the bare alias name on others (numpy >= 2.3 on Python 3.13): compare the object
    assert hints["position"] == numpy.typing.ArrayLike
