"""What the report of one run (``upu3 report``) shows besides its figure: the sizing
table, the model's parameters, the joint limits, and the HTML page around the figure,
from the run the library solved (:func:`upu3.analysis.report_run.solve_for_report`). No
plotting library here.
"""

from __future__ import annotations

import dataclasses
import html
from collections.abc import Sequence

import numpy as np

from .._version import __version__
from ..analysis.report_run import ReportRun
from ..analysis.structure_motion import (
    given_sections,
    structural_columns,
    structure_summary,
    summary_lines,
)
from ..dynamics.envelope import operating_envelope
from ..dynamics.result import InverseDynamicsResult
from ..dynamics.sizing import SIZING_TITLES, SIZING_UNITS
from ..errors import plain
from ..kinematics.limits import first_violation, limit_message
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES

# Samples of a report when neither --times nor --samples is given: a smooth animation of
# the paper's 3 s (6.6 MB of HTML, docs/how-to/plots-and-report.md).
REPORT_SAMPLES = 301


def limits_text(manipulator: Manipulator, result: InverseDynamicsResult) -> str:
    """The joint limits of ``[limits]`` and how the run keeps them: ``"limits.stroke = [0.1,
    0.9] m: every sample within them"``, or the number of samples beyond them (a run
    with ``--allow-limits``) and the first, as the solve's warning names it."""
    limits = manipulator.limits
    low, high = limits.stroke
    ranges = [f"limits.stroke = [{low:.6g}, {high:.6g}] m"]
    for name in ("phi10_deg", "phi21_deg"):
        pair = getattr(limits, name)
        if pair is not None:
            ranges.append(f"limits.{name} = [{pair[0]:.6g}, {pair[1]:.6g}] deg")
    found = first_violation(limits, result.joint_position)
    if found is None:
        return f"{', '.join(ranges)}: every sample within them."
    index, leg, joint, count = found
    value = float(result.joint_position[index, leg, joint])
    first = limit_message(limits, index, leg, joint, value, result.time)
    return (
        f"{', '.join(ranges)}: {count} of {len(result)} samples beyond them (allowed by "
        f"--allow-limits); the first: {first}."
    )


def one_line_text(message: object) -> str:
    return " ".join(str(message).split())


def sizing_rows(
    result: InverseDynamicsResult, manipulator: Manipulator | None = None
) -> list[tuple[str, str, np.ndarray]]:
    """The sizing table: ``(quantity, unit, values of actuators A, B, C)`` rows, from
    ``result.summary(manipulator)`` (:func:`~upu3.dynamics.sizing.size_actuators`, as
    ``upu3 size``; with the manipulator, the margins to its stroke limits too)."""
    sizing = result.summary(manipulator)
    return [
        (
            SIZING_TITLES[key],
            SIZING_UNITS[key],
            np.array([getattr(sizing[name], key) for name in LEG_NAMES]),
        )
        for key in sizing.keys
    ]


ENVELOPE_STEPS = 11  # the envelope is shown at 0, 0.1, ..., 1 times each peak speed


def envelope_rows(
    result: InverseDynamicsResult, manipulator: Manipulator | None = None
) -> list[tuple[str, ...]]:
    """The operating envelope's table (as ``upu3 size --envelope``): at each tenth of
    its peak slider speed, each actuator's ``|v32|`` (m/s) and the largest ``|f|`` (N)
    the motion asks for at that speed or faster
    (:func:`~upu3.dynamics.envelope.operating_envelope`)."""
    envelope = operating_envelope(result, manipulator)
    fractions = np.linspace(0.0, 1.0, ENVELOPE_STEPS)
    columns = []
    for item in envelope.actuators:
        speeds = fractions * item.sizing.peak_speed
        columns.append((speeds, item.at(speeds)))
    return [
        (f"{fraction:.1f}", *(f"{float(x[k]):.6g}" for pair in columns for x in pair))
        for k, fraction in enumerate(fractions)
    ]


def rating_html(run: ReportRun) -> str:
    """The run's rating, when given: its rated curve and, per actuator, what ``upu3 size
    --actuator`` says of it (:meth:`~upu3.dynamics.envelope.RatingCheck.verdict`)."""
    rating = run.rating
    if rating is None:
        return ""
    checks = rating.check(operating_envelope(run.result, run.manipulator))
    forces = ", ".join(f"{f:.6g}" for f in rating.force)
    speeds = ", ".join(f"{v:.6g}" for v in rating.speed)
    items = "".join(
        f"<li>actuator {check.name}: {html.escape(check.verdict(len(run.result)))}</li>"
        for check in checks
    )
    return (
        f'<p id="rating-curve">Against the rating (--actuator, dashed in the figure): '
        f"|f| = {forces} N at |v32| = {speeds} m/s, linear between, nothing faster; RMS "
        f'force {rating.rms_force:.6g} N.</p>\n<ul id="rating">{items}</ul>\n'
    )


_UNITS = {
    "base_radius": "m",
    "platform_radius": "m",
    "height": "m",
    "twist_deg": "deg",
    "cylinder_length": "m",
    "piston_length": "m",
    "cylinder_mass": "kg",
    "piston_mass": "kg",
    "platform_mass": "kg",
    "cylinder_com": "m",
    "piston_com": "m",
    "cylinder_inertia": "kg m^2",
    "piston_inertia": "kg m^2",
    "platform_inertia": "kg m^2",
    "gravity": "m/s^2",
    "viscous_friction": "N s/m",
    "coulomb_friction": "N",
}


_STRUCTURE_UNITS = {
    "actuator_stiffness": "N/m",
    "cylinder_radius": "m",
    "piston_radius": "m",
    "collision_margin": "m",
    "rod_diameter": "m",
    "youngs_modulus": "Pa",
}


def parameter_rows(manipulator: Manipulator) -> list[tuple[str, str, str]]:
    """``(name, value, unit)`` of every parameter of the manipulator, then the constants
    of eq. (1) derived from them."""
    rows = []
    for name, value in plain(dataclasses.asdict(manipulator)).items():
        if name == "limits":  # one row per joint limit, as the TOML file names them
            for key, item in value.items():
                if key == "force":  # the actuators' largest force: a number each, not a range
                    text = "unlimited" if item is None else _value_text(item)
                    rows.append(("limits.force", text, "" if item is None else "N"))
                else:
                    rows.append((f"limits.{key}", *_range_text(key, item)))
        elif name == "structure":  # the structural sections' keys, those given
            rows += [
                (f"structure.{key}", _value_text(item), _STRUCTURE_UNITS[key])
                for key, item in (value or {}).items()
                if item is not None
            ]
        else:
            rows.append((name, _value_text(value), _UNITS.get(name, "")))
    rows += [
        ("delta (eq. 1)", _value_text(manipulator.delta), "rad"),
        ("beta (eq. 1)", _value_text(manipulator.beta), "rad"),
        ("l1 = initial slider position (eq. 1)", _value_text(manipulator.initial_slider), "m"),
    ]
    return rows


def _range_text(key: str, limit: tuple[float, float] | None) -> tuple[str, str]:
    """A joint limit's value and unit for the page: ``"0.05 to 0.6", "m"``, or
    ``"unlimited"`` for an angle range that is not given."""
    unit = "deg" if key.endswith("_deg") else "m"
    if limit is None:
        return "unlimited", ""
    return f"{_value_text(limit[0])} to {_value_text(limit[1])}", unit


def _value_text(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.10g}"
    if isinstance(value, (tuple, list)):
        return "(" + ", ".join(_value_text(item) for item in value) + ")"
    return str(value)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], table_id: str) -> str:
    head = "".join(f"<th>{html.escape(cell)}</th>" for cell in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(cell)}</td>" for cell in row) + "</tr>" for row in rows
    )
    return f'<table id="{table_id}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


_STYLE = """
body { font-family: system-ui, sans-serif; margin: 1em 2em; color: #222; }
h1 { font-size: 1.4em; } h2 { font-size: 1.1em; margin-top: 1.5em; }
table { border-collapse: collapse; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.6em; text-align: right; }
th:first-child, td:first-child { text-align: left; }
.warnings { background: #fff4e0; border-left: 4px solid #e69500; padding: 0.5em 1em; }
.nowarnings { color: #2a7d45; }
pre { background: #f6f6f6; padding: 0.5em; white-space: pre-wrap; }
"""


def report_page(run: ReportRun, figure_html: str, title: str) -> str:
    """The whole HTML page: heading, warnings, the figure (``figure_html``, with its
    scripts inlined), the sizing table, the mobility verdict and the parameters."""
    result = run.result
    n = len(result)
    if run.warnings:
        items = "".join(f"<li>{html.escape(text)}</li>" for text in run.warnings)
        warning_block = f'<div class="warnings" id="warnings"><ul>{items}</ul></div>'
    else:
        warning_block = '<p class="nowarnings" id="warnings">The solve gave no warning.</p>'
    sizing = _table(
        ("quantity", "unit", *(f"actuator {name}" for name in LEG_NAMES)),
        [
            (label, unit, *(f"{float(v):.6g}" for v in values))
            for label, unit, values in sizing_rows(result, run.manipulator)
        ],
        "sizing",
    )
    envelope = _table(
        (
            "share of the peak speed",
            *(f"{name} {what}" for name in LEG_NAMES for what in ("|v32| [m/s]", "|f| [N]")),
        ),
        envelope_rows(result, run.manipulator),
        "envelope",
    )
    low, high = run.manipulator.limits.stroke
    peak_hold = float(np.max(np.linalg.norm(result.holding_moment, axis=-1)))
    parameters = _table(
        ("parameter", "value", "unit"), parameter_rows(run.manipulator), "parameters"
    )
    structure = ""
    if given_sections(run.manipulator):  # [stiffness], [collision], [structure]
        columns = structural_columns(run.manipulator, result)
        lines = summary_lines(structure_summary(run.manipulator, columns, result.time))
        structure = f'<h2>Structure</h2>\n<pre id="structure">{html.escape(lines)}</pre>\n'
    when = f"{n} samples, t = {float(result.time[0]):.6g} to {float(result.time[-1]):.6g} s"
    return (
        '<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n'
        f"<title>{html.escape(title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
        f"<h1>{html.escape(title)}</h1>\n"
        f"<p>Motion: {html.escape(run.motion_text)}; {html.escape(when)}; method "
        f"{html.escape(result.method)}. Frame 0 at the centre of the base, z0 down "
        "(drawn downwards). Drag to turn the camera; play, pause or drag the time slider: "
        "the markers in the plots follow the mechanism. Legs A, B, C: blue, red, green "
        "(components x, y, z of the holding moment likewise).</p>\n"
        f"<h2>Warnings</h2>\n{warning_block}\n"
        f'<p id="limits">Joint limits: {html.escape(limits_text(run.manipulator, result))}</p>\n'
        f'<div id="figure">{figure_html}</div>\n'
        f"<h2>Sizing</h2>\n{sizing}\n"
        f"<p>Margins to the stroke limits [limits] stroke = [{low:.6g}, {high:.6g}] m "
        "(negative: beyond them).</p>\n"
        f"<p>Peak |holding moment| on the platform: {peak_hold:.6g} N m.</p>\n"
        "<h2>Operating envelope</h2>\n<p>The largest |f| each actuator needs at a slider "
        "speed or faster: the curve its drive must cover.</p>\n"
        f"{envelope}\n"
        f"{rating_html(run)}"
        f"{structure}"
        f"<h2>Mobility</h2>\n<pre>{html.escape(run.mobility.verdict())}</pre>\n"
        f"<h2>Manipulator</h2>\n{parameters}\n"
        f"<footer><p>upu3 {html.escape(__version__)}</p></footer>\n</body>\n</html>\n"
    )
