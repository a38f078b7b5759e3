"""What the commands read: the manipulator options (``--config``, ``--base-axis``), the
motion options (``--case``, ``--amplitude``, ``--duration``, ``--times``, ``--samples``)
and ``--condition-limit`` with ``--allow-limits``, added to a command's parser here and
turned into library objects here, in one place for every command.
"""

from __future__ import annotations

import argparse
import dataclasses

import numpy as np

from ..conditioning import ConditionLimits
from ..errors import Upu3Error
from ..model.manipulator import Manipulator
from ..motion.base import sample_times
from ..motion.cosine import PAPER_CASES, CosineMotion, cosine_motion
from .arguments import (
    DEFAULT_SAMPLES,
    UsageError,
    condition_limit_type,
    parse_numbers,
    positive_float,
    sample_count,
)

config_help = "manipulator description (TOML); default: the paper's"
axis_help = "first axis of the base joints, overriding the file (default: the file's, or vertical)"


def add_model_options(command: argparse.ArgumentParser) -> None:
    command.add_argument("--config", metavar="FILE", help=config_help)
    command.add_argument("--base-axis", choices=("vertical", "tangent"), help=axis_help)


def add_motion_options(command: argparse.ArgumentParser) -> None:
    motion = command.add_mutually_exclusive_group()
    motion.add_argument(
        "--case", choices=list(PAPER_CASES), help="a paper motion (default vertical)"
    )
    motion.add_argument(
        "--amplitude",
        metavar="X,Y,Z",
        help="eq. (4) amplitudes x*, y*, z* in m, from the central configuration: G "
        "moves by 2 x*, 2 y*, 2 z* (the amplitude is half the travel; z* > 0 is up); "
        "negative values need no '='",
    )
    command.add_argument(
        "--duration", type=positive_float, default=3.0, metavar="S", help="s (default 3)"
    )
    grid = command.add_mutually_exclusive_group()
    grid.add_argument("--times", metavar="T1,T2,...", help="times in s, increasing")
    grid.add_argument(
        "--samples",
        type=sample_count,
        metavar="N",
        help=f"uniform samples, both ends included (default {DEFAULT_SAMPLES})",
    )


def add_condition_limit(command: argparse.ArgumentParser) -> None:
    command.add_argument(
        "--condition-limit",
        type=condition_limit_type,
        default=ConditionLimits().warning,
        metavar="C",
        help="warn when a pose's condition number (gimbal lock of a universal joint, or "
        "the actuation matrix) exceeds C (default %(default)g; `solve` refuses poses "
        "beyond 1e10)",
    )
    add_allow_limits(command)


def add_allow_limits(command: argparse.ArgumentParser) -> None:
    """``--allow-limits`` (added with ``--condition-limit``, so every command that solves
    has it): a pose beyond the manipulator's joint limits warns instead of failing."""
    command.add_argument(
        "--allow-limits",
        action="store_true",
        help="a pose beyond the joint limits of the file's [limits] (slider stroke, "
        "universal-joint angles) gives a warning instead of an error",
    )


def load_manipulator(args: argparse.Namespace) -> Manipulator:
    """The manipulator of ``--config`` (default the paper's), with ``--base-axis`` applied."""
    if args.config is None:
        manipulator = Manipulator.paper()
    else:  # an empty name was refused with the other paths (check_path_options)
        manipulator = Manipulator.from_toml(args.config)
    axis = getattr(args, "base_axis", None)
    if axis is not None:
        try:
            manipulator = dataclasses.replace(manipulator, base_axis=axis)
        except Upu3Error as error:
            raise UsageError(f"--base-axis {axis}: {error}") from None
    return manipulator


def motion_times(args: argparse.Namespace, duration: float) -> np.ndarray:
    """The sample times of ``--times`` or ``--samples`` (:func:`~upu3.motion.sample_times`)."""
    times = None if args.times is None else parse_numbers("--times", args.times)
    return sample_times(duration, times, args.samples, DEFAULT_SAMPLES, "--times")


def command_motion(args: argparse.Namespace, manipulator: Manipulator) -> tuple[str, CosineMotion]:
    """The motion of ``--case`` or ``--amplitude`` with ``--duration``."""
    amplitude = None
    if args.amplitude is not None:
        amplitude = tuple(parse_numbers("--amplitude", args.amplitude, 3))
    return cosine_motion(manipulator, args.case, amplitude, args.duration)
