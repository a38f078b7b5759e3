"""Motions of the platform centre G: the contract every motion meets, and the paper's
eq. (4)."""

from .base import Motion, MotionSamples, times_within, uniform_times
from .cosine import PAPER_CASES, CosineMotion, paper_motion

__all__ = [
    "PAPER_CASES",
    "CosineMotion",
    "Motion",
    "MotionSamples",
    "paper_motion",
    "times_within",
    "uniform_times",
]
