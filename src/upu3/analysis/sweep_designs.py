"""The designs a sweep names, by design number: the grid's points and the random draws
(:func:`design_values`), without making the others; and the Pareto front of the results
(:func:`pareto_front`; :func:`pareto_designs` for any metrics, the structural ones
included). The specification is :mod:`upu3.analysis.sweep`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from ..errors import Upu3Error

if TYPE_CHECKING:
    from .sweep import SweepSpec


def design_table(spec: SweepSpec, start: int = 0, stop: int | None = None) -> dict[str, list]:
    """The swept values of designs ``start .. stop - 1`` (default all), key by key
    (:func:`design_values` of that range)."""
    stop = spec.size if stop is None else stop
    return design_values(spec, range(start, stop))


def design_values(spec: SweepSpec, ids: Sequence[int] | np.ndarray) -> dict[str, list]:
    """The swept values of the designs ``ids`` (any order, any subset), key by key.

    Design ``d`` is grid point ``d // count`` (``itertools.product`` order of the lists,
    the first key slowest) and draw ``d % count``; draw ``j`` is row ``j`` of
    ``default_rng(seed).random((count, k))`` scaled to the ``k`` ranges, so that a
    design's values do not depend on the other designs asked for. Only the rows asked
    for are drawn (the generator is advanced to each run of consecutive draws), so the
    memory and time are those of ``len(ids)``, whatever ``count``.
    """
    ids = np.asarray(ids, dtype=np.int64).reshape(-1)
    columns: dict[str, list] = {}
    if spec.grid:
        lists = list(spec.grid.values())
        points = np.unravel_index(ids // spec.count, [len(values) for values in lists])
        for k, key in enumerate(spec.grid):
            columns[key] = [lists[k][index] for index in points[k].tolist()]
    if spec.random:
        rows = _draws(spec.seed, len(spec.random), ids % spec.count)
        for k, (key, (low, high)) in enumerate(spec.random.items()):
            columns[key] = (low + (high - low) * rows[:, k]).tolist()
    return columns


def _draws(seed: int, width: int, draws: np.ndarray) -> np.ndarray:
    """Rows ``draws`` of ``default_rng(seed).random((count, width))``, shape
    (len(draws), width), without drawing the others: each run of consecutive rows from a
    generator advanced to its start (a double is one step of PCG64, the generator of
    ``default_rng``)."""
    wanted, where = np.unique(draws, return_inverse=True)
    rows = np.empty((len(wanted), width))
    breaks = np.flatnonzero(np.diff(wanted) != 1) + 1
    for run in np.split(np.arange(len(wanted)), breaks):
        if not len(run):
            continue
        generator = np.random.Generator(np.random.PCG64(seed))
        generator.bit_generator.advance(int(wanted[run[0]]) * width)
        rows[run] = generator.random((len(run), width))
    return rows[where.reshape(-1)]


def pareto_front(force: np.ndarray, condition: np.ndarray) -> np.ndarray:
    """The designs no other design beats on both counts, smaller being better: indices
    into the (D,) arrays ``force`` (largest peak force, N) and ``condition`` (worst
    condition number), by increasing force. NaN entries (designs that err) are left out.

    A design is on the front when every design with a force at most its own has a larger
    condition number (ties in force: the better condition only).
    """
    force = np.asarray(force, dtype=float)
    condition = np.asarray(condition, dtype=float)
    valid = np.flatnonzero(np.isfinite(force) & np.isfinite(condition))
    order = valid[np.lexsort((condition[valid], force[valid]))]
    front = []
    best = np.inf
    for index in order:
        if condition[index] < best:
            front.append(index)
            best = condition[index]
    return np.array(front, dtype=int)


# The sweep's metrics for which a larger value is the better (the structural ones); every
# other metric is better smaller.
LARGER_IS_BETTER = frozenset(
    {"min_stiffness", "lowest_frequency", "min_clearance", "min_buckling_margin"}
)


def pareto_designs(
    rows: dict[str, Sequence[float]],
    objectives: Sequence[str],
    *,
    larger: Sequence[bool] | None = None,
) -> np.ndarray:
    """The designs no other design beats on every one of ``objectives`` (names of the
    sweep's metrics): indices into the rows, by the first objective from best to worst
    (ties by the next). A design with a NaN objective (it erred) is left out.

    Parameters
    ----------
    rows : mapping of str to sequence of float
        The metrics of D designs (a sweep's rows or its DataFrame), each D values, in their
        SI units (the front does not depend on them).
    objectives : sequence of str
        Two or more metric names, e.g. ``("peak_force", "min_stiffness")``.
    larger : sequence of bool, optional
        Per objective, whether a larger value is the better (default: the metrics of
        :data:`LARGER_IS_BETTER` larger, every other smaller).
    """
    if len(objectives) < 2:
        raise Upu3Error(f"objectives = {list(objectives)!r}: give two or more metrics")
    if larger is None:
        larger = [name in LARGER_IS_BETTER for name in objectives]
    if len(larger) != len(objectives):
        raise Upu3Error(
            f"larger = {list(larger)!r}: one sense for each of the {len(objectives)} objectives"
        )
    values = np.stack(
        [
            np.asarray(rows[name], dtype=float) * (-1.0 if up else 1.0)
            for name, up in zip(objectives, larger, strict=True)
        ],
        -1,
    )  # (D, K), every column better smaller
    valid = np.flatnonzero(np.all(~np.isnan(values), axis=1))
    if values.shape[1] == 2:
        front = _front_of_two(values, valid)
    else:
        front = []
        for index in valid:
            others = values[valid]
            dominated = np.any(
                np.all(others <= values[index], axis=1) & np.any(others < values[index], axis=1)
            )
            if not dominated:
                front.append(index)
        front = np.array(front, dtype=int)
    return front[np.lexsort(values[front].T[::-1])] if front.size else front


def _front_of_two(values: np.ndarray, valid: np.ndarray) -> np.ndarray:
    """The non-dominated rows of the (D, 2) ``values`` (both better smaller) among
    ``valid``, in O(D log D): by increasing first value, a row is on the front when its
    second value is below that of every row before it (or it repeats the last row kept
    exactly, which nothing then dominates)."""
    order = valid[np.lexsort((values[valid, 1], values[valid, 0]))]
    first, second = values[order, 0], values[order, 1]
    # The best second value before each row, and the last row that lowered it (kept).
    before = np.concatenate([[np.inf], np.minimum.accumulate(second)[:-1]])
    lower = second < before
    last_kept = np.maximum.accumulate(np.where(lower, np.arange(order.size), 0))
    repeat = (second == second[last_kept]) & (first == first[last_kept])
    return order[lower | repeat].astype(int)


# The objectives of a sweep's Pareto front when none are given (upu3 sweep's default).
DEFAULT_OBJECTIVES = ("peak_force", "worst_condition")
# The columns of a sweep's rows that are not objectives (no order on them).
NOT_OBJECTIVES = frozenset({"reachable", "error"})


def parse_objectives(text: str, metrics: Sequence[str]) -> tuple[tuple[str, bool], ...]:
    """``upu3 sweep --objectives``' value, checked: comma-separated metric names, each
    optionally ``:min`` or ``:max`` (the better end; default ``max`` for
    :data:`LARGER_IS_BETTER`, ``min`` for every other) -> ``((name, larger), ...)``.

    Parameters
    ----------
    text : str
        E.g. ``"peak_force,min_stiffness"`` or ``"peak_power:min,min_clearance:max"``.
    metrics : sequence of str
        The metrics the sweep's rows have (:attr:`SweepSpec.metrics`): an objective not
        among them is refused, naming them.
    """
    available = [name for name in metrics if name not in NOT_OBJECTIVES]
    chosen: list[tuple[str, bool]] = []
    for item in text.split(","):
        name, _, sense = item.strip().partition(":")
        if name not in available:
            hint = ""
            if name in LARGER_IS_BETTER:
                hint = " (its section is not in the sweep's model)"
            raise Upu3Error(
                f"--objectives {text!r}: {name!r} is not a metric of this sweep{hint}; "
                f"the metrics: {', '.join(available)}"
            )
        if sense not in ("", "min", "max"):
            raise Upu3Error(
                f"--objectives {text!r}: {item.strip()!r}: the sense is min or max, not {sense!r}"
            )
        if any(name == seen for seen, _ in chosen):
            raise Upu3Error(f"--objectives {text!r}: {name!r} is given twice")
        chosen.append((name, sense == "max" if sense else name in LARGER_IS_BETTER))
    if len(chosen) < 2:
        raise Upu3Error(f"--objectives {text!r}: give two or more metrics, comma-separated")
    return tuple(chosen)
