"""Analyses built on the dynamics: mobility, energy, verification, random test cases.
(The actuator sizing is the result's own: :meth:`InverseDynamicsResult.summary`.)"""

from .mobility import MobilityReport, mobility

__all__ = ["MobilityReport", "mobility"]
