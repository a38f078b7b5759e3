"""What ``upu3 size --envelope`` and ``--actuator FILE.toml`` add to the sizing: each
actuator's operating envelope and, against a rating, where the motion leaves it. Not a
command (no ``register``): :mod:`upu3.app.commands.size` calls it."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ...dynamics.envelope import ActuatorRating, operating_envelope
from ...dynamics.sizing import Sizing

SPEED_STEPS = 11  # the envelope is said at 0, 0.1, ..., 1 times the peak speed


def envelope_output(
    args: argparse.Namespace,
    result,
    manipulator,
    sizing: Sizing,
    table: str,
    *,
    extra: dict | None = None,
) -> str:
    """The sizing (``table``, its text) with the envelope (and the rating's check), as
    text or JSON; ``extra``: more keys of the JSON (the structural extremes)."""
    rating = None if args.actuator is None else ActuatorRating.from_toml(args.actuator)
    envelope = operating_envelope(result, manipulator)
    checks = () if rating is None else rating.check(envelope)
    if args.format == "json":
        whole = sizing.to_dict()
        for name, item in envelope.to_dict().items():
            whole[name]["envelope"] = item
        for check in checks:
            whole[check.name]["rating"] = check.to_dict()
        whole.update(extra or {})
        return json.dumps(whole, indent=2) + "\n"
    lines = [table.rstrip("\n"), ""]
    if args.envelope:
        lines.append(
            "operating envelope: the largest |f| [N] at |v32| or faster, at tenths of the "
            "peak speed"
        )
        lines.append(f"{'actuator':<8}  {'|v32| [m/s]':>11}  {'|f| [N]':>9}")
        for item in envelope.actuators:
            speeds = np.linspace(0.0, item.sizing.peak_speed, SPEED_STEPS)
            for v, f in zip(speeds, item.at(speeds), strict=True):
                lines.append(f"{item.name:<8}  {v:11.6g}  {f:9.6g}")
    for check in checks:
        lines.append(f"rating {check.name}: {check.verdict(len(result.time))}")
    return "\n".join(lines) + "\n"
