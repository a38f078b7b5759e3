"""Motions of the platform centre G: the contract every motion meets, the paper's
eq. (4), waypoints, helices and tables, and the ``[trajectory]`` files that describe them."""

from .base import Motion, MotionSamples, sample_times, times_within, uniform_times
from .cosine import PAPER_CASES, CosineMotion, cosine_motion, paper_motion
from .helix import HelixMotion
from .quintic import quintic
from .table import TableMotion
from .trajectory import load_trajectory, trajectory_from_mapping
from .waypoints import WaypointMotion

__all__ = [
    "PAPER_CASES",
    "CosineMotion",
    "HelixMotion",
    "Motion",
    "MotionSamples",
    "TableMotion",
    "WaypointMotion",
    "cosine_motion",
    "load_trajectory",
    "paper_motion",
    "quintic",
    "sample_times",
    "times_within",
    "trajectory_from_mapping",
    "uniform_times",
]
