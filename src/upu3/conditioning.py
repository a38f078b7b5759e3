"""Every singularity test of the library, in one place.

Three dimensionless condition numbers decide how close a pose is to a singularity:
gimbal lock of a base universal joint, the actuation matrix (parallel singularity) and
the legs' constraint couples (constraint singularity). :class:`ConditionLimits` says
when to warn and when to refuse; :func:`check_condition` applies it. The same module
says which rotations the legs leave free (:func:`free_rotations`): the one definition
of "free" that the mobility report, both dynamics methods and forward dynamics use.
"""

from __future__ import annotations

import math
import warnings
from contextvars import ContextVar
from dataclasses import dataclass

import numpy as np

from .errors import MotionError, NearSingularWarning, SingularPoseError, at_sample, show
from .spatial import cross

# Joints closer than this (relative) to a singularity are refused.
SINGULAR_TOLERANCE = 1e-10


# A singular value of the unit constraint couples below this fraction of the largest is
# zero to round-off (the couples come out of rotation matrices to about 1e-16): the
# platform is free about that direction. Between this and 1 / ConditionLimits.error the
# pose is refused as a constraint singularity, so no result ever jumps from one to the other.
FREE_TOLERANCE = 1e-12


DEFAULT_WARNING = 1e3  # condition number: about three digits of the forces are lost


# The one definition of "condition number" the commands print and --help states: what
# check, workspace, solve's warnings and a sweep's worst_condition all mean by it.
CONDITION_NUMBER_DEFINITION = (
    "condition number: ||M||_F ||M^-1||_F of the actuation matrix M, whose rows are the "
    "legs' unit vectors (= d lambda / d G): 3 for orthogonal legs, growing without bound "
    "towards a parallel singularity; the constraint couples' is defined alike, gimbal "
    "lock's is 1 / sine of the angle between a leg and its base axis"
)


@dataclass(frozen=True)
class ConditionLimits:
    """How close to a singularity a pose may come.

    Three dimensionless condition numbers are watched at every sample, by
    :func:`inverse_kinematics` and so by every method: of each base universal
    joint, ``|A1A4| / (distance of A4 from the joint's first axis)`` (1 / sine
    of the angle between leg and axis; infinite in gimbal lock); of the
    actuation matrix whose rows are the legs' unit vectors (Frobenius, see
    :func:`actuation_condition`; infinite at a parallel singularity); and of
    the legs' unit constraint couples (Frobenius, see :func:`constraint_condition`;
    infinite at a constraint singularity, where the legs can no longer hold
    the platform's orientation and the couples they need grow without bound).

    Attributes
    ----------
    warning : float
        Above this a :class:`~upu3.errors.NearSingularWarning` names the first
        sample, the joint and the condition number (default 1e3: about three
        digits of the forces are lost; lowered to ``error`` when only a smaller
        ``error`` is given).
    error : float
        Above this the pose is refused with
        :class:`~upu3.errors.SingularPoseError` (default 1e10).
    """

    warning: float | None = None
    error: float = 1.0 / SINGULAR_TOLERANCE

    def __post_init__(self) -> None:
        if self.warning is None:  # the default warning, never above the error limit
            error = self.error
            number = isinstance(error, int | float) and not isinstance(error, bool)
            default = DEFAULT_WARNING if not number else min(DEFAULT_WARNING, error)
            object.__setattr__(self, "warning", default)
        for name in ("warning", "error"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int | float) or not (value >= 1.0):
                raise MotionError(f"condition limit {name} = {show(value)}: must be a number >= 1")
        if self.warning > self.error:
            raise MotionError(
                f"condition limit warning = {show(self.warning)}: must not exceed error = "
                f"{show(self.error)}"
            )


DEFAULT_LIMITS = ConditionLimits()


NO_LIMITS = ConditionLimits(warning=math.inf, error=math.inf)  # for reports on singular poses


def frobenius_invariants(rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The invariants of N 3x3 matrices that the condition numbers are made of.

    With singular values ``s1 >= s2 >= s3``: ``||M||_F^2 = s1^2 + s2^2 + s3^2``,
    ``||adj M||_F^2 = s1^2 s2^2 + s1^2 s3^2 + s2^2 s3^2`` and ``|det M| = s1 s2 s3``,
    all without an SVD (the compiled kernel computes the same numbers, in the same way).

    Parameters
    ----------
    rows : ndarray, shape (N, 3, 3)
        ``[sample, row, component]``.

    Returns
    -------
    norm2 : ndarray, shape (N,)
        ``||M||_F^2``.
    adjugate2 : ndarray, shape (N,)
        ``||adj M||_F^2``.
    determinant : ndarray, shape (N,)
        ``det M = r0 . (r1 x r2)``.
    adjugate_rows : ndarray, shape (N, 3, 3)
        ``r1 x r2, r2 x r0, r0 x r1``: the columns of ``adj M``, each normal to two rows.
    """
    r0, r1, r2 = rows[:, 0], rows[:, 1], rows[:, 2]
    adjugate_rows = np.stack([cross(r1, r2), cross(r2, r0), cross(r0, r1)], 1)
    norm2 = np.einsum("nij,nij->n", rows, rows)
    adjugate2 = np.einsum("nij,nij->n", adjugate_rows, adjugate_rows)
    determinant = np.einsum("nj,nj->n", r0, adjugate_rows[:, 0])
    return norm2, adjugate2, determinant, adjugate_rows


def _free_masks(couples: np.ndarray) -> tuple[np.ndarray, ...]:
    """``(free_one, free_two, norm2, adjugate2, determinant)``: whether the smallest
    (and the two smallest) singular values of the couples are zero to round-off."""
    norm2, adjugate2, determinant, _ = frobenius_invariants(couples)
    # s3 / sqrt(s1^2 + s2^2) ~ |det| / (||C||_F ||adj C||_F) when s3 is small, and
    # s2 / s1 ~ ||adj C||_F / ||C||_F^2 when s2 and s3 are.
    free_two = ~(np.sqrt(adjugate2) > FREE_TOLERANCE * norm2)
    free_one = free_two | ~(np.abs(determinant) > FREE_TOLERANCE * np.sqrt(norm2 * adjugate2))
    return free_one, free_two, norm2, adjugate2, determinant


def free_rotations(couples: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The platform's free rotations: unit axes normal to every constraint couple.

    The one definition of "free" of the library: the platform can turn about a
    direction when the couples' singular value along it is zero to round-off,
    measured as the compiled kernel measures it, from the invariants of
    :func:`frobenius_invariants`: the smallest is free when ``|det C| <=
    FREE_TOLERANCE ||C||_F ||adj C||_F`` (about ``s3 <= FREE_TOLERANCE
    sqrt(s1^2 + s2^2)``), the two smallest when ``||adj C||_F <= FREE_TOLERANCE
    ||C||_F^2``. With all base axes parallel (vertical, as in the paper, or
    tilted together) every couple is normal to that common axis at every pose;
    elsewhere a free rotation appears only at an isolated constraint singularity.

    Parameters
    ----------
    couples : ndarray, shape (N, 3, 3)
        Unit couple direction of each leg (:func:`constraint_couples`).

    Returns
    -------
    directions : ndarray, shape (N, 3, 3)
        Right singular vectors of the couples, ``[sample, k, component]``, by
        decreasing singular value (the free ones last).
    free : ndarray of bool, shape (N, 3)
        Whether direction k is free.
    """
    _, _, directions = np.linalg.svd(couples)
    free_one, free_two, norm2, _, _ = _free_masks(couples)
    free = np.stack([~(norm2 > 0.0), free_two, free_one], -1)
    return directions, free


def constraint_condition(couples: np.ndarray) -> np.ndarray:
    """Frobenius condition number of the constraint couples over the directions they hold,
    (N,); infinite when they hold fewer than two.

    ``||C||_F ||C^-1||_F = ||C||_F ||adj C||_F / |det C|`` (between the 2-norm
    condition number and three times it) when no rotation is free
    (:func:`free_rotations`); with one free rotation, that of the two held
    directions, ``||C||_F^2 / ||adj C||_F`` (as ``(s1^2 + s2^2) / (s1 s2)``). It
    bounds how much larger than the moment they resist the couples must be. For
    vertical base axes (one free rotation) it is that of the two horizontal
    couples, about 2; for base axes tilted by ``eps`` rad apart it is of order
    ``1 / eps``: a constraint singularity. The compiled kernel computes the same
    number from the same invariants (:func:`frobenius_invariants`).

    Parameters
    ----------
    couples : ndarray, shape (N, 3, 3)
        Unit couple direction of each leg.
    """
    free_one, free_two, norm2, adjugate2, determinant = _free_masks(couples)
    with np.errstate(divide="ignore", invalid="ignore"):
        held_three = np.sqrt(norm2) * np.sqrt(adjugate2) / np.abs(determinant)
        held_two = norm2 / np.sqrt(adjugate2)
    condition = np.where(free_one, np.where(free_two, np.inf, held_two), held_three)
    return np.where(np.isfinite(condition), condition, np.inf)


def actuation_condition(leg_unit_vectors: np.ndarray) -> np.ndarray:
    """Frobenius condition number ``||E||_F ||E^-1||_F`` of the actuation matrix E, whose
    rows are the legs' unit vectors; shape (N,), infinite at a parallel singularity.

    From the adjugate, ``||E||_F ||adj E||_F / |det E|`` (:func:`frobenius_invariants`),
    as the compiled kernel computes it: at least 3 (orthogonal legs), and between the
    2-norm condition number and three times it. The library's one test for parallel
    singularities: :func:`inverse_kinematics` checks it against the caller's
    :class:`ConditionLimits` for every method.

    Parameters
    ----------
    leg_unit_vectors : ndarray, shape (N, 3, 3)
        ``[sample, leg, component]``, frame 0.
    """
    norm2, adjugate2, determinant, _ = frobenius_invariants(leg_unit_vectors)
    with np.errstate(divide="ignore", invalid="ignore"):
        condition = np.sqrt(norm2) * np.sqrt(adjugate2) / np.abs(determinant)
    return np.where(np.isfinite(condition), condition, np.inf)


class WarningTally:
    """The :class:`~upu3.errors.NearSingularWarning` of a run computed in chunks, one per
    check: the first sample's text and the count of samples beyond the limit, summed.

    Inside :meth:`collecting`, :func:`check_condition` counts here instead of warning;
    :meth:`emit` then warns once per check, as a call on every sample at once would.
    """

    def __init__(self) -> None:
        # check (the code of its message) -> [first text, limit, samples beyond]
        self._seen: dict[object, list] = {}
        self._order: dict[object, int] = {}  # every check met, in the order first met

    def collecting(self) -> _Collecting:
        """Inside, the checks count here (a class-based context: entered on every call of
        inverse dynamics)."""
        return _Collecting(self)

    def met(self, check: object) -> None:
        """``check`` ran (warning or not): the warnings come in the order the checks run."""
        self._order.setdefault(check, len(self._order))

    def add(self, check: object, text: str, limit: float, count: int, build=None) -> None:
        """Count ``count`` samples of ``check``; ``build(text, limit, count)`` makes its
        warning (default :func:`condition_warning`)."""
        if check in self._seen:
            self._seen[check][2] += count
        else:
            self._seen[check] = [text, limit, count, build or condition_warning]

    def emit(self, stacklevel: int = 2) -> None:
        """Warn once per check that found samples beyond its limit, in the order the checks
        run (as one call on every sample warns), then forget them; ``stacklevel`` as for
        :func:`warnings.warn`, counted from the caller of this method (1: it; 2, the
        default: its caller)."""
        if not self._seen:
            return
        seen, self._seen = self._seen, {}
        for check in sorted(seen, key=lambda check: self._order.get(check, len(self._order))):
            text, limit, count, build = seen[check]
            warnings.warn(build(text, limit, count), stacklevel=stacklevel + 1)


_TALLY: ContextVar[WarningTally | None] = ContextVar("upu3_warning_tally", default=None)


class _Collecting:
    """The context of :meth:`WarningTally.collecting`."""

    __slots__ = ("tally", "token")

    def __init__(self, tally: WarningTally) -> None:
        self.tally = tally

    def __enter__(self) -> None:
        self.token = _TALLY.set(self.tally)

    def __exit__(self, *exception: object) -> None:
        _TALLY.reset(self.token)


def check_condition(
    condition: np.ndarray, limits: ConditionLimits, time, describe, *, legs: bool = False
) -> None:
    """Raise beyond ``limits.error``, warn beyond ``limits.warning``; ``condition`` (N, k).

    ``describe(i, k, value)`` words the first sample beyond; with ``legs`` column k is
    leg k (named in the error's :attr:`~upu3.errors.Upu3Error.leg`). Inside
    :meth:`WarningTally.collecting` the warning is counted there instead."""
    tally = _TALLY.get()
    check = getattr(describe, "__code__", describe)  # one check is one call site
    if tally is not None:
        tally.met(check)
    for limit, action in ((limits.error, "error"), (limits.warning, "warning")):
        beyond = ~(condition <= limit)  # nan counts as beyond
        if not np.any(beyond):
            continue
        i, leg = np.argwhere(beyond)[0]
        text = describe(int(i), int(leg), float(condition[i, leg]))
        if action == "error":
            raise SingularPoseError(
                f"{text}, limit {limit:.3g})", parameter="position",
                value=float(condition[i, leg]), limit=float(limit),
                **at_sample(int(i), time, int(leg) if legs else None),
            )  # fmt: skip
        count = int(np.count_nonzero(np.any(beyond, axis=1)))
        if tally is not None:
            tally.add(check, text, limit, count)
        else:
            warnings.warn(condition_warning(text, limit, count), stacklevel=3)
        return


def checks_ran(*checks: object) -> None:
    """``checks`` ran, in this order (warning or not): in a chunked run the warnings come
    in the order the checks run, as from a call on every sample at once."""
    tally = _TALLY.get()
    if tally is not None:
        for check in checks:
            tally.met(check)


def warn_near_singular(
    check: object, text: str, limit: float, count: int, stacklevel: int, build=None
) -> None:
    """Give the warning for ``count`` samples of ``check`` beyond ``limit`` (``text`` names
    the first), or count it in the :class:`WarningTally` of a chunked run: the compiled
    kernel's wrapper warns through here, as :func:`check_condition` does. ``build(text,
    limit, count)`` makes the warning (default :func:`condition_warning`; the joint limits
    give their own)."""
    build = build or condition_warning
    tally = _TALLY.get()
    if tally is None:
        warnings.warn(build(text, limit, count), stacklevel=stacklevel + 1)
        return
    tally.met(check)
    tally.add(check, text, limit, count, build)


# The kinds of near-singular pose, as a warning's message names them (the pose is not in
# the message: the default warnings filter shows a message once per call site).
SINGULARITY_KINDS = {
    "gimbal": "a leg close to the first axis of its base joint (universal joint near gimbal lock)",
    "actuation": "the legs' directions nearly coplanar (parallel singularity)",
    "constraint": "the legs' constraint couples nearly coplanar (constraint singularity)",
    "assembly": "the legs' directions nearly coplanar, the two assembly modes nearly meet "
    "(parallel singularity)",
}


class SampleText(str):
    """The words of an error or warning about one sample (a ``str``), with the kind of
    check (a key of :data:`SINGULARITY_KINDS`) and that sample's data: ``position``
    (3,) m or None, ``sample``, ``time`` s or None, ``condition``, ``leg`` or None."""

    kind: str
    data: dict

    def __new__(cls, text: str, kind: str, **data: object) -> SampleText:
        made = super().__new__(cls, text)
        made.kind, made.data = kind, data
        return made


def sample_data(
    position: np.ndarray | None, index: int, time, value: float, leg: str | None = None
) -> dict[str, object]:
    """The data of :class:`SampleText` for sample ``index`` (numbered in the whole run)."""
    from .errors import sample_number

    return {
        "position": None if position is None else np.array(position[index], dtype=float),
        "sample": sample_number(index),
        "time": None if time is None else float(np.asarray(time)[index]),
        "condition": float(value),
        "leg": leg,
    }


def condition_warning(text: str, limit: float, count: int) -> NearSingularWarning:
    """The warning for ``count`` samples beyond ``limit``; ``text`` names the first (the
    words of :func:`check_condition`, shared with the compiled kernel's wrapper).

    Its message names the kind of singularity and the limit, the same at every pose;
    the full sentence is its :attr:`~upu3.errors.NearSingularWarning.detail`, the first
    sample's pose, time and condition number its other attributes."""
    detail = f"{text} > {limit:.3g}; {count} sample(s) beyond the limit)"
    kind = SINGULARITY_KINDS.get(getattr(text, "kind", ""))
    data = dict(getattr(text, "data", {}))
    if kind is None:
        return NearSingularWarning(detail, detail=detail, limit=float(limit), count=count)
    message = (
        f"near a singularity: {kind}, condition number > {limit:.3g} (the first such "
        "sample's pose, time and condition number: the warning's detail, position, time, "
        "condition)"
    )
    return NearSingularWarning(message, detail=detail, limit=float(limit), count=count, **data)
