"""``upu3 reproduce``'s figures, files and text: the paper's two examples, Figs. 2-5,
their tables and a summary; Fig. 6, the moment about z0 the paper forgets; Fig. 7, the
forces with tangent base axes; Fig. 8, the motion under the computed forces. The
computation is the library's (:func:`upu3.analysis.reproduce.reproduce_examples`)."""

from __future__ import annotations

import dataclasses
import io
import os
import re
from pathlib import Path

import numpy as np

from ..analysis.fit import ExampleFit
from ..analysis.reproduce import AXES, Reproduction, reproduce_examples
from ..dynamics.result import InverseDynamicsResult
from ..dynamics.sizing import Sizing
from ..io.output import open_output
from ..io.tables import csv_writer, result_table
from ..io.transaction import output_folder, write_folder
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES
from ..simulation.forward import SimulationError, SimulationResult

# (case, figure of forces, figure of powers, title words), as in the paper.
EXAMPLES = (
    ("vertical", 2, 3, "vertical motion (example 1)"),
    ("horizontal", 4, 5, "horizontal motion (example 2)"),
)


def _axes_words(base_axis: object) -> str:
    """``vertical axes``, ``tangent axes`` or ``given axes``: a manipulator's base axes."""
    return f"{base_axis} axes" if isinstance(base_axis, str) else "given axes"


def _row_labels(
    summaries: dict[str, Sizing],
    base_axis: object,
    fits: dict[str, ExampleFit] | None = None,
) -> dict[str, str]:
    """The label of each summary row: ``"vertical, tangent axes (given)"`` for the
    manipulator given, ``"vertical, vertical axes"`` for a comparison; an example scaled
    to fit (``fits``) is named with its factor and amplitudes, ``"vertical x0.619 (z* =
    0.0929 m), vertical axes (given)"``."""
    fits = fits or {}
    labels = {}
    for key in summaries:
        case, _, axes = key.partition(", ")
        name = fits[case].label if case in fits else case
        labels[key] = f"{name}, {axes}" if axes else f"{name}, {_axes_words(base_axis)} (given)"
    return labels


def simulation_text(
    simulations: dict[str, tuple],
    base_axis: object = "vertical",
    departures: dict[tuple[str, str], SimulationError] | None = None,
) -> str:
    """How far the computed forces, applied to the mechanism with the paper's vertical
    base axes and with tangent base axes, let the platform stray from the motion.

    ``base_axis`` is the given manipulator's (marks which simulation is of it). With
    tangent axes the only error left is that of the cubic spline through the sampled
    forces (the integrator's tolerance is ~1e-11 m), which the sentence says.
    ``departures[(case, axes)]`` is the error of a simulation that left the workspace
    (its motion in ``simulations`` ends there): the sentence gives the time and why.
    """
    departures = departures or {}
    lines = []
    for case, (prescribed, tangent, vertical) in simulations.items():
        count = len(prescribed.time)
        span = float(prescribed.time[-1] - prescribed.time[0])
        spacing = span / (count - 1)
        coarse = (
            f"; {count} samples are too coarse for this comparison, use --samples "
            f"{COARSE_SAMPLES} or more"
            if count < COARSE_SAMPLES
            else ""
        )
        given = {name: " (the manipulator given)" if base_axis == name else "" for name in AXES}
        turn = np.degrees(np.max(np.abs(vertical.yaw)))
        stray = _stray(prescribed, vertical)
        if (case, "vertical") in departures:
            vertical_words = (
                f"with vertical base axes{given['vertical']}, as in the paper, the computed "
                f"forces alone turn the platform by up to {turn:.1f} deg (G strays up to "
                f"{stray * 1e3:.1f} mm) and it {_departure(departures[(case, 'vertical')])}"
            )
        else:
            vertical_words = (
                f"with vertical base axes{given['vertical']}, as in the paper, the computed "
                f"forces alone turn the platform by up to {turn:.1f} deg within {span:g} s "
                f"(G strays up to {stray * 1e3:.1f} mm)"
            )
        if (case, "tangent") in departures:
            tangent_words = (
                f"with tangent base axes{given['tangent']} the simulation "
                f"{_departure(departures[(case, 'tangent')])}"
            )
        else:
            tangent_words = (
                f"with tangent base axes{given['tangent']} the platform cannot turn and the "
                f"simulation follows the motion to {_stray(prescribed, tangent):.2g} m, the "
                f"error of the cubic spline through forces sampled every {spacing:.3g} s"
            )
        lines.append(f"{case}: {vertical_words}; {tangent_words}{coarse}")
    return "\n".join(lines) + "\n"


def _stray(prescribed: InverseDynamicsResult, simulated: SimulationResult) -> float:
    """Largest distance of G from the prescribed motion over the simulated samples, m."""
    count = len(simulated.time)
    return float(np.max(np.linalg.norm(simulated.position - prescribed.position[:count], axis=1)))


def _departure(error: SimulationError) -> str:
    """``leaves the workspace at t = 1.13 s: leg A ...``: when and why a simulated motion
    ended early (the leg's part of the message, when it names one)."""
    reason = error.reason
    leg = re.search(r"\bleg [A-Z]\b.*", reason)
    return f"leaves the workspace at t = {error.time:.3g} s: {leg.group(0) if leg else reason}"


COARSE_SAMPLES = 31  # fewer samples over 3 s: the spline's error dominates the comparison


def summary_text(
    summaries: dict[str, Sizing],
    base_axis: object = "vertical",
    samples: int | None = None,
    fits: dict[str, ExampleFit] | None = None,
) -> str:
    """The short table printed by ``upu3 reproduce``: a row per example and actuator for
    the manipulator given (its base axes ``base_axis`` named), then for the other
    architecture (``"<example>, <axes> axes"`` keys), for comparison. With fewer than
    ``COARSE_SAMPLES`` ``samples`` a line says the peaks and work are too coarse; an
    example scaled to fit (``fits``) is labelled with its factor and amplitudes (why is
    the command's stderr line, said once). When the
    summaries know the stroke limits (``result.summary(manipulator)``), each actuator's
    margins to them follow, m."""
    rows = _row_labels(summaries, base_axis, fits)
    width = max(24, *(len(label) for label in rows.values()))
    margins = _with_margins(summaries)
    lines = [
        f"{'example':<{width}} {'actuator':<8} {'peak |f| [N]':>13} {'peak |P| [W]':>13} "
        f"{'work [J]':>11} {'peak |M_yaw| [N m]':>19}"
        + (f" {'margin to min [m]':>18} {'margin to max [m]':>18}" if margins else "")
    ]
    for case, summary in summaries.items():
        for name in LEG_NAMES:
            item = summary[name]
            lines.append(
                f"{rows[case]:<{width}} {name:<8} {item.peak_force:>13.4f} "
                f"{item.peak_power:>13.4f} {item.net_work:>11.4f} "
                f"{summary.peak_yaw_moment:>19.4f}"
                + (
                    f" {item.stroke_margin_low:>18.4f} {item.stroke_margin_high:>18.4f}"
                    if margins
                    else ""
                )
            )
    if samples is not None and samples < COARSE_SAMPLES:
        lines.append(
            f"(peaks and work over only {samples} samples: too coarse to trust, use "
            f"--samples {COARSE_SAMPLES} or more)"
        )
    return "\n".join(lines) + "\n"


def summary_csv(
    summaries: dict[str, Sizing],
    base_axis: object = "vertical",
    fits: dict[str, ExampleFit] | None = None,
) -> str:
    """``summary.csv``: a row per example and actuator, floats at full precision, labelled
    as by :func:`summary_text` with the axes used (``"vertical, vertical axes (given)"``,
    ``"vertical, tangent axes"``; the commas quoted) and, for an example scaled to fit,
    its factor and amplitudes; then each actuator's margins to the stroke limits, m, when
    the summaries know them."""
    rows = _row_labels(summaries, base_axis, fits)
    margins = _with_margins(summaries)
    out = io.StringIO()
    writer = csv_writer(out)
    writer.writerow(
        ("example", "actuator", "peak_force_N", "peak_power_W", "work_J", "peak_yaw_moment_Nm")
        + (("stroke_margin_low_m", "stroke_margin_high_m") if margins else ())
    )
    for case, summary in summaries.items():
        for name in LEG_NAMES:
            item = summary[name]
            writer.writerow(
                (
                    rows[case],
                    name,
                    repr(item.peak_force),
                    repr(item.peak_power),
                    repr(item.net_work),
                    repr(float(summary.peak_yaw_moment)),
                )
                + ((repr(item.stroke_margin_low), repr(item.stroke_margin_high)) if margins else ())
            )
    return out.getvalue()


def _with_margins(summaries: dict[str, Sizing]) -> bool:
    """Whether every summary has the margins to the stroke limits (its manipulator given)."""
    return all(summary.stroke_limit is not None for summary in summaries.values())


def reproduce(
    manipulator: Manipulator,
    out: str | os.PathLike[str],
    samples: int = 301,
    allow_limits: bool = False,
) -> Reproduction:
    """Run the paper's examples (:func:`~upu3.analysis.reproduce.reproduce_examples`) and
    write Figs. 2-8 (PNG, SVG), a CSV per example and a summary CSV into ``out``.

    ``<example>.csv`` is of the manipulator given; ``<axes>_<example>.csv`` of the
    same manipulator with the other base axes (``tangent_`` for the paper's vertical
    ones, ``vertical_`` for tangent ones, both for axes given as vectors). When the
    platform, simulated under the computed forces, leaves the workspace (Fig. 8),
    its motion is drawn up to there and :attr:`Reproduction.departures` says why.

    Everything is computed, then rendered in a staging folder; only a
    complete set of files is moved into ``out``: by one rename when ``out`` is
    new, else file by file with a backup of each replaced file, put back should
    a later one fail (:func:`upu3.io.transaction.install_all`). A failure
    leaves ``out`` as it was (and creates no folder). The folder and the files get the modes the
    umask gives (0755 and 0644 under umask 022); a file already in ``out`` is
    replaced as :func:`upu3.io.output.open_output` would (a link followed, a
    replaced file's mode kept). The figures are byte-for-byte the same from run
    to run.

    Raises
    ------
    Upu3Error
        ``out`` is empty, ``-``, not a folder, or cannot be written (the message names
        ``out``, and the file in it that failed).
    """
    folder = output_folder(out)
    computed = reproduce_examples(
        manipulator,
        samples=samples,
        allow_limits=allow_limits,
        cases=tuple(case for case, *_ in EXAMPLES),
    )
    return write_reproduction(computed, manipulator, folder)


def write_reproduction(
    computed: Reproduction, manipulator: Manipulator, folder: tuple[Path, str]
) -> Reproduction:
    """Render the figures and files of ``computed`` (of ``manipulator``) into the folder
    of :func:`~upu3.io.transaction.output_folder` (all or nothing, as :func:`reproduce`
    says); ``computed`` with the files written."""
    from . import plotting

    out, shown = folder
    results, summaries, fits = computed.results, computed.summaries, computed.fits
    simulations, compared = computed.simulations, computed.compared

    def render(staging: Path) -> list[Path]:
        written: list[Path] = []
        examples = [
            (case, fig_force, fig_power, fits[case].title(words))
            for case, fig_force, fig_power, words in EXAMPLES
        ]
        for case, fig_force, fig_power, words in examples:
            result = results[case]
            equal = np.allclose(result.force, result.force[:, :1], rtol=1e-12, atol=0)
            note = "the three curves coincide" if equal else None
            for number, quantity in ((fig_force, "force"), (fig_power, "power")):
                title = f"Fig. {number}. {plotting.QUANTITIES[quantity][1]}, {words}"
                figure = plotting.actuator_figure(result, quantity, title, note)
                stem = staging / f"fig{number}_{case}_{quantity}"
                written += plotting.save_figure(figure, stem)
            with open_output(staging / f"{case}.csv") as stream:
                stream.write(result_table(result).to_csv())
            written.append(staging / f"{case}.csv")
        yaw = {f"{words}": results[f"{case}, vertical axes"] for case, _, _, words in examples}
        figure = plotting.yaw_moment_figure(
            yaw, "Fig. 6. Moment about z0 that must hold the platform (vertical base axes)"
        )
        written += plotting.save_figure(figure, staging / "fig6_yaw_moment")
        pairs = {
            words: (results[f"{case}, vertical axes"], results[f"{case}, tangent axes"])
            for case, _, _, words in examples
        }
        figure = plotting.axes_comparison_figure(
            pairs, "Fig. 7. Input forces with the paper's vertical and with tangent base axes"
        )
        written += plotting.save_figure(figure, staging / "fig7_tangent_axes_force")
        runs = {words: simulations[case] for case, _, _, words in examples}
        figure = plotting.simulation_figure(
            runs, "Fig. 8. Prescribed and simulated motion under the computed forces"
        )
        written += plotting.save_figure(figure, staging / "fig8_simulated_motion")
        for axis in compared:
            for case, *_ in EXAMPLES:
                name = f"{axis}_{case}.csv"
                with open_output(staging / name) as stream:
                    stream.write(result_table(results[f"{case}, {axis} axes"]).to_csv())
                written.append(staging / name)
        with open_output(staging / "summary.csv") as stream:
            stream.write(summary_csv(summaries, manipulator.base_axis, fits))
        written.append(staging / "summary.csv")
        return written

    files = write_folder(out, shown, render)
    return dataclasses.replace(computed, files=files)
