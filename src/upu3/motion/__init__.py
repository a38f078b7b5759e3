"""Motions of the platform centre G: the contract every motion meets, and the paper's
eq. (4)."""

from .base import Motion, MotionSamples, sample_times, times_within, uniform_times
from .cosine import PAPER_CASES, CosineMotion, cosine_motion, paper_motion

__all__ = [
    "PAPER_CASES",
    "CosineMotion",
    "Motion",
    "MotionSamples",
    "cosine_motion",
    "paper_motion",
    "sample_times",
    "times_within",
    "uniform_times",
]
