"""The operating envelope's figure (``upu3 plot --quantities envelope``): the force-speed
points of the three actuators, their envelopes and, when given, a rating and the points
outside it (matplotlib, through :mod:`upu3.app.plotting`)."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from . import plotting

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..dynamics.envelope import ActuatorRating, OperatingEnvelope

COLOURS = ("#1f4e9c", "#d1495b", "#2a9d55")  # legs A, B, C, as the other figures


def envelope_figure(
    envelope: OperatingEnvelope, title: str, rating: ActuatorRating | None = None
) -> Figure:
    """One panel per actuator: its points ``(|v32|, |f|)``, the envelope's staircase, the
    rated curve and, circled, the points above it."""
    figure, axes = plotting.plt.subplots(1, 3, figsize=(11.0, 3.8), sharey=True)
    checks = (None,) * 3 if rating is None else rating.check(envelope)
    for panel, item, colour, check in zip(axes, envelope.actuators, COLOURS, checks, strict=True):
        speed, force = np.abs(item.speed), np.abs(item.force)
        panel.plot(speed, force, ".", color=colour, markersize=3, label="operating points")
        steps_v = np.concatenate([[0.0], np.repeat(item.envelope_speed, 2)])
        steps_f = np.concatenate([np.repeat(item.envelope_force, 2), [0.0]])
        panel.plot(steps_v, steps_f, "-", color="black", linewidth=1.2, label="envelope")
        if rating is not None:
            panel.plot(rating.speed, rating.force, "--", color="#7d3c98", label="rating")
            outside = force > rating.available(speed)
            if np.any(outside):
                panel.plot(
                    speed[outside], force[outside], "o", mfc="none", color="#e67e22",
                    markersize=6, label="outside the rating",
                )  # fmt: skip
        if check is not None:  # by how much: the worst point, and the RMS force's margin
            words = (
                f"{check.outside} points outside, worst +{check.worst_excess:.3g} N\n"
                f"at {check.worst_speed:.3g} m/s"
                if check.outside
                else "within the rating"
            )
            words += f"; RMS {check.rms_excess:+.3g} N against the rated"
            panel.text(0.98, 0.97, words, transform=panel.transAxes, ha="right", va="top",
                       fontsize=7, color="#e67e22" if check.outside else "black")  # fmt: skip
        panel.set_title(f"actuator {item.name}", fontsize=10)
        panel.set_xlabel("slider speed $|v_{32}|$ [m/s]")
        panel.set_xlim(left=0.0)
        panel.set_ylim(bottom=0.0)
        panel.grid(True, alpha=0.3)
    axes[0].set_ylabel("force $|f|$ [N]")
    axes[0].legend(fontsize=8, loc="lower left")
    figure.suptitle(title, fontsize=11)
    figure.tight_layout()
    return figure
