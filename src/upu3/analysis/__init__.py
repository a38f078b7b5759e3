"""Analyses built on the dynamics: mobility, energy, actuator summaries, verification,
random test cases."""

from .mobility import MobilityReport, mobility
from .summary import ActuatorSummary, summarize

__all__ = ["ActuatorSummary", "MobilityReport", "mobility", "summarize"]
