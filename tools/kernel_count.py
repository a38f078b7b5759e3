"""Floating-point operations of the compiled kernel, counted: the kernel's own per-sample
functions (:mod:`upu3.dynamics.kernel`) run uncompiled on numbers that count what is done
with them (``make bench`` prints the counts per method; ``python tools/kernel_count.py``
prints them for the paper's manipulator).
"""

from __future__ import annotations

import math

import numpy as np

from upu3.dynamics import _lagrange_generated as generated
from upu3.dynamics.kernel import MODULES, PER_SAMPLE, PackedModel, new_report, rebind
from upu3.dynamics.kernel import lagrange as kernel_lagrange
from upu3.dynamics.kernel.loops import entry_points
from upu3.model.constants import Model, as_model


class _Counted:
    """A float that counts the floating-point operations done with it."""

    __slots__ = ("value",)
    counts: dict[str, int] = {}

    def __init__(self, value: float) -> None:
        self.value = float(value)

    @classmethod
    def _tally(cls, name: str) -> None:
        cls.counts[name] = cls.counts.get(name, 0) + 1

    def _binary(self, other, name, op):
        self._tally(name)
        other = other.value if isinstance(other, _Counted) else float(other)
        return _Counted(op(self.value, other))

    def _reflected(self, other, name, op):
        self._tally(name)
        return _Counted(op(float(other), self.value))

    def __add__(self, other):
        return self._binary(other, "add", lambda a, b: a + b)

    def __radd__(self, other):
        return self._reflected(other, "add", lambda a, b: a + b)

    def __sub__(self, other):
        return self._binary(other, "add", lambda a, b: a - b)

    def __rsub__(self, other):
        return self._reflected(other, "add", lambda a, b: a - b)

    def __mul__(self, other):
        return self._binary(other, "mul", lambda a, b: a * b)

    def __rmul__(self, other):
        return self._reflected(other, "mul", lambda a, b: a * b)

    def __truediv__(self, other):
        return self._binary(other, "div", lambda a, b: a / b)

    def __rtruediv__(self, other):
        return self._reflected(other, "div", lambda a, b: a / b)

    def __pow__(self, other):
        # Integer powers (SymPy's x**2) compile to multiplications: count them so.
        exponent = other.value if isinstance(other, _Counted) else other
        if float(exponent).is_integer() and 1 <= exponent <= 4:
            for _ in range(int(exponent) - 1):
                self._tally("mul")
        else:
            self._tally("pow")
        return _Counted(self.value**exponent)

    def __neg__(self):
        self._tally("neg")
        return _Counted(-self.value)

    def __abs__(self):
        self._tally("abs")
        return _Counted(abs(self.value))

    def _compare(self, other, op):
        self._tally("compare")
        other = other.value if isinstance(other, _Counted) else float(other)
        return op(self.value, other)

    def __lt__(self, other):
        return self._compare(other, lambda a, b: a < b)

    def __le__(self, other):
        return self._compare(other, lambda a, b: a <= b)

    def __gt__(self, other):
        return self._compare(other, lambda a, b: a > b)

    def __ge__(self, other):
        return self._compare(other, lambda a, b: a >= b)

    def __eq__(self, other):
        return self._compare(other, lambda a, b: a == b)

    __hash__ = None


def _counted_function(name, op):
    def function(*args):
        _Counted._tally(name)
        return _Counted(op(*(a.value if isinstance(a, _Counted) else float(a) for a in args)))

    return function


def count_operations(model: Model, method: str, reactions: bool = False) -> dict[str, int]:
    """Floating-point operations of one sample of ``method`` as the kernel implements it.

    Runs the kernel's batch loop uncompiled, on one sample, with numbers that count
    each operation (the model's constants count too, as the kernel reads them per
    sample), at the manipulator's central pose with a generic velocity and
    acceleration, joints and forces written (and with ``reactions=True`` the joint
    reactions and the holding moment). Returns counts by kind: ``add`` (additions
    and subtractions), ``mul``, ``div``, ``sqrt``, ``atan2``, ``sin``, ``cos``,
    ``abs``, ``neg`` and ``compare`` (the checks), and ``total``, every kind but
    ``compare``. The compiler may fold a few of them.
    """
    if method not in ("recursive", "lagrange"):
        raise ValueError(f"method = {method!r}: must be recursive or lagrange")
    model = as_model(model)
    namespace = {}
    for module in MODULES:
        namespace.update(vars(module))
    namespace.update(
        sqrt=_counted_function("sqrt", math.sqrt),
        atan2=_counted_function("atan2", math.atan2),
        sin=_counted_function("sin", math.sin),
        cos=_counted_function("cos", math.cos),
        abs=_counted_function("abs", abs),
    )
    for name, function in PER_SAMPLE.items():
        namespace[name] = rebind(getattr(function, "py_func", function), namespace)
    for name, function in entry_points(0).items():
        namespace[name] = rebind(function, namespace)
    for name in kernel_lagrange.GENERATED:
        namespace[name] = rebind(getattr(generated, name), namespace)
    packed = PackedModel.from_model(model)

    def counted(values):
        array = np.asarray(values, dtype=float)
        return np.array([_Counted(v) for v in array.ravel()], dtype=object).reshape(array.shape)

    position = counted([model.central_position])
    velocity = counted([[0.1, -0.2, 0.05]])
    acceleration = counted([[0.3, 0.2, -0.4]])
    joints = [np.empty((1, 3, 3), dtype=object) for _ in range(3)]
    force = np.empty((1, 3), dtype=object)
    legs = [np.empty((1, 3, 3), dtype=object) for _ in range(6)]
    reaction_outputs = (*legs, np.empty((1, 3), dtype=object), np.empty((1, 3), dtype=object))
    # Lagrange's batch writes its multipliers after the forces.
    extra = () if method == "recursive" else (np.empty((1, 9), dtype=object),)
    _Counted.counts = {}
    namespace[f"{method}_batch"](
        counted(packed.array), position, velocity, acceleration, *joints, force, *extra,
        *reaction_outputs, new_report(), 0, 1, True, reactions,
    )  # fmt: skip
    counts = dict(sorted(_Counted.counts.items()))
    counts["total"] = sum(v for k, v in counts.items() if k != "compare")
    return counts


if __name__ == "__main__":
    import upu3

    paper = upu3.Manipulator.paper()
    for method in ("recursive", "lagrange"):
        for reactions in (False, True):
            print(method, "with reactions" if reactions else "forces alone",
                  count_operations(paper, method, reactions))  # fmt: skip
