"""The computation of ``upu3 reproduce``: the paper's two examples solved for the
manipulator given and for both base-axis architectures, their sizing summaries, and the
motion the computed forces give when applied to the mechanism (forward dynamics).

Nothing is drawn or written here: :mod:`upu3.app.reproduce` renders the figures and
files of a :class:`Reproduction`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..dynamics import solve_motion
from ..dynamics.result import InverseDynamicsResult
from ..dynamics.sizing import Sizing
from ..errors import SingularPoseError, UnreachablePoseError
from ..model.manipulator import Manipulator
from ..motion.base import uniform_times
from ..simulation.forces import ForceTable
from ..simulation.forward import SimulationError, SimulationResult, simulate
from .fit import ExampleFit, fit_example
from .verify import example_error

EXAMPLE_CASES = ("vertical", "horizontal")  # the paper's examples 1 and 2
AXES = ("vertical", "tangent")  # the base-axis architectures compared


@dataclass(frozen=True)
class Reproduction:
    """What ``reproduce`` computed (and, from :func:`upu3.app.reproduce.reproduce`, wrote).

    ``results`` are keyed by example (``"vertical"``, ``"horizontal"``) for the
    manipulator as given, and by ``"<example>, vertical axes"`` / ``"<example>,
    tangent axes"`` for both architectures; ``summaries`` by example for the
    manipulator given and by ``"<example>, <axes> axes"`` for the architectures
    it is compared with (those that are not its own). ``simulations[example] =
    (prescribed, tangent, vertical)``: the prescribed motion (tangent axes) and the
    motions simulated under each architecture's forces; ``departures[(example, axes)]``
    is the error of a simulation that left the workspace, whose motion in
    ``simulations`` ends there. ``fits[example]`` says the amplitudes each example ran
    with: the paper's, or scaled down to what the manipulator (with both base axes)
    follows (:func:`~upu3.analysis.fit.fit_example`). ``compared``: the architectures
    (of :data:`AXES`) the manipulator given is compared with. ``files``: those written.
    """

    results: dict[str, InverseDynamicsResult]
    summaries: dict[str, Sizing]
    simulations: dict[str, tuple]
    departures: dict[tuple[str, str], SimulationError] = dataclasses.field(default_factory=dict)
    fits: dict[str, ExampleFit] = dataclasses.field(default_factory=dict)
    compared: tuple[str, ...] = ()
    files: list[Path] = dataclasses.field(default_factory=list)


def simulate_to_the_edge(
    manipulator: Manipulator, prescribed: InverseDynamicsResult, force: np.ndarray
) -> tuple[SimulationResult, SimulationError | None]:
    """The motion under ``force`` (N, a row per sample of ``prescribed.time``, s); when it
    leaves the workspace (physics: nothing holds the platform), the part up to there and
    why."""
    try:
        return simulate(
            manipulator, ForceTable(prescribed.time, force), times=prescribed.time
        ), None
    except SimulationError as error:
        if error.partial is None or len(error.partial.time) < 2:
            raise
        return error.partial, error


def reproduce_examples(
    manipulator: Manipulator,
    *,
    samples: int = 301,
    allow_limits: bool = False,
    cases: Sequence[str] = EXAMPLE_CASES,
) -> Reproduction:
    """Solve the paper's examples ``cases`` on ``samples`` uniform times for
    ``manipulator`` and for it with each base-axis architecture, summarize them, and
    simulate each architecture under its computed forces.

    Each example runs as the paper gives it, or scaled down to what ``manipulator``
    follows with both base axes (within its joint limits unless ``allow_limits``: then
    warned about); :class:`~upu3.analysis.fit.ExampleError` when not even a part of it
    fits, an unreachable or singular pose answered by
    :func:`~upu3.analysis.verify.example_error`.
    """
    results, summaries = {}, {}
    architectures = {axis: dataclasses.replace(manipulator, base_axis=axis) for axis in AXES}
    # The architectures the manipulator given is compared with: the other one, or both
    # for base axes given as vectors.
    compared = tuple(axis for axis, variant in architectures.items() if variant != manipulator)
    within = not allow_limits
    tried = [manipulator, *architectures.values()]
    fits = {case: fit_example(case, tried, within_joint_limits=within) for case in cases}
    for case in cases:
        motion = fits[case].motion
        times = uniform_times(motion.duration, samples)
        try:
            results[case] = solve_motion(manipulator, motion, times, allow_limits=allow_limits)
            for axis, variant in architectures.items():
                results[f"{case}, {axis} axes"] = solve_motion(
                    variant, motion, times, allow_limits=allow_limits
                )
        except (UnreachablePoseError, SingularPoseError) as error:
            raise example_error(case, tried, error, motion.duration) from None
        summaries[case] = results[case].summary(manipulator)
        for axis in compared:
            key = f"{case}, {axis} axes"
            summaries[key] = results[key].summary(architectures[axis])
    simulations, departures = {}, {}
    for case in cases:
        prescribed = results[f"{case}, tangent axes"]
        runs = {}
        for axis in ("tangent", "vertical"):
            force = results[f"{case}, {axis} axes"].force
            runs[axis], departure = simulate_to_the_edge(architectures[axis], prescribed, force)
            if departure is not None:
                departures[(case, axis)] = departure
        simulations[case] = (prescribed, runs["tangent"], runs["vertical"])
    return Reproduction(results, summaries, simulations, departures, fits, compared)
