"""Defaults that fit the manipulator (issue 12, item 7): reproduce, verify and check run
the paper's examples scaled down to what another geometry reaches, and say so."""

from __future__ import annotations

import csv
import dataclasses
import math
import re
import warnings

import numpy as np
import pytest
from conftest import DESIGNER, LIMITED_DESIGNER_TOML, one_line_error, run, write_file

import upu3
from upu3.analysis.fit import (
    FIT_LIMITS,
    ExampleError,
    fit_example,
    motion_failure,
    stroke_needed,
)
from upu3.conditioning import NO_LIMITS
from upu3.motion.base import uniform_times
from upu3.motion.cosine import PAPER_CASES, CosineMotion, paper_motion


@pytest.fixture
def designer_toml(capsys, tmp_path):
    """The designer's file as the issue's designer wrote it: `upu3 config`, edited."""
    status, text, _ = run(capsys, "config")
    assert status == 0
    for key, value in DESIGNER.items():
        text, count = re.subn(rf"^{key} = \S+", f"{key} = {value}", text, flags=re.M)
        assert count == 1, key
    path = tmp_path / "designer.toml"
    path.write_text(text)
    return path


def _architectures(m: upu3.Manipulator) -> list[upu3.Manipulator]:
    """The manipulator and its two architectures, as reproduce runs them."""
    return [m] + [dataclasses.replace(m, base_axis=axis) for axis in ("vertical", "tangent")]


def _horizontal_reach(m: upu3.Manipulator) -> float:
    """rho = |A4 - A1| in plan on the vertical line x = y = 0 (the same for every leg)."""
    return float(np.linalg.norm((m.platform_joint_offsets - m.base_joints)[0, :2]))


def _next_step(amplitude) -> tuple[float, float, float]:
    """The amplitude one unit larger in the third significant digit of its largest entry
    (the resolution of the fit), scaled in the same direction."""
    largest = max(abs(v) for v in amplitude)
    step = 10.0 ** (math.floor(math.log10(largest)) - 2)
    return tuple(v * (largest + step) / largest for v in amplitude)


def test_designer_runs_reproduce_verify_and_check(capsys, tmp_path, designer_toml):
    config = str(designer_toml)
    out = tmp_path / "out"
    status, stdout, err = run(
        capsys, "-v", "reproduce", "--config", config, "--out", str(out), "--samples", "31"
    )
    assert status == 0, err
    assert "upu3: reproduce: vertical example scaled by 0.619 to z* = 0.0929 m" in err
    assert "the paper's z* = 0.15 m does not fit" in err and "leg A cannot reach it" in err
    assert "piston_length <= 0.41 m would reach it" in err
    assert "vertical x0.619 (z* = 0.0929 m), vertical axes (given)" in stdout  # the summary
    assert "does not fit" not in stdout  # said once, on stderr
    assert "horizontal example scaled" not in err  # the horizontal one fits as it is
    with open(out / "summary.csv", newline="") as stream:
        labels = [row["example"] for row in csv.DictReader(stream)]
    assert labels == (
        ["vertical x0.619 (z* = 0.0929 m), vertical axes (given)"] * 3
        + ["vertical x0.619 (z* = 0.0929 m), tangent axes"] * 3
        + ["horizontal, vertical axes (given)"] * 3
        + ["horizontal, tangent axes"] * 3
    )
    assert "scaled x0.619 to z* = 0.0929 m" in (out / "fig2_vertical_force.svg").read_text()

    status, stdout, err = run(capsys, "verify", "--config", config, "--random", "1")
    assert status == 0, err
    assert "all 4 cases agree" in stdout
    for case, factor in (("vertical", "0.619"), ("combined", "0.556")):
        assert f"upu3: verify: {case} example scaled by {factor}" in err
        assert f"{case} ran scaled to fit: {case} x{factor}" in stdout

    status, stdout, err = run(capsys, "check", "--config", config)
    assert status == 0, err
    assert "motion: vertical x0.619 (z* = 0.0929 m), 31 samples over [0, 3] s" in stdout
    assert "upu3: check: vertical example scaled by 0.619 to z* = 0.0929 m" in err
    # An explicit motion is the user's: run as given (and refused when out of reach).
    status, stdout, err = run(capsys, "check", "--config", config, "--case", "vertical")
    one_line_error(status, stdout, err)
    assert "leg A cannot reach it" in err


def test_the_factor_is_the_largest_that_fits(designer_toml):
    m = upu3.Manipulator.from_toml(designer_toml)
    manipulators = _architectures(m)
    for case in PAPER_CASES:
        fit = fit_example(case, manipulators)
        assert 0.0 < fit.factor <= 1.0
        np.testing.assert_allclose(
            fit.motion.amplitude, fit.factor * np.array(PAPER_CASES[case]), rtol=1e-12
        )
        times = uniform_times(fit.motion.duration, 2001)
        for each in manipulators:  # solve runs it without a warning, finer than the fit
            with warnings.catch_warnings():
                warnings.simplefilter("error")
                upu3.solve_motion(each, fit.motion, times, reactions=False)
        if not fit.scaled:
            assert fit.motion == paper_motion(case, m)
            continue
        larger = CosineMotion(fit.motion.start, _next_step(fit.motion.amplitude))
        assert motion_failure(manipulators, larger, FIT_LIMITS) is not None, case
    # By hand: rising along x = y = 0 each leg is sqrt(rho^2 + z^2) long and the slider
    # reaches 0 at depth z = sqrt(l3^2 - rho^2), so z* = (h - z) / 2 is the largest.
    largest = (m.height - math.sqrt(m.piston_length**2 - _horizontal_reach(m) ** 2)) / 2
    vertical = fit_example("vertical", manipulators).motion.amplitude[2]
    assert largest * (1 - 1e-3) <= vertical <= largest, (vertical, largest)


def test_the_hint_names_a_geometry_that_fits(designer_toml):
    m = upu3.Manipulator.from_toml(designer_toml)
    fit = fit_example("vertical", [m])
    assert fit.hint == "piston_length <= 0.41 m"
    # By hand: the legs are longest at the start, shortest at the top of the rise.
    rho, h = _horizontal_reach(m), m.height
    shortest, longest = stroke_needed(m, paper_motion("vertical", m))
    assert shortest == pytest.approx(math.hypot(rho, h - 0.3), rel=1e-12)
    assert longest == pytest.approx(math.hypot(rho, h), rel=1e-12)
    shorter = dataclasses.replace(m, piston_length=0.41)
    assert fit_example("vertical", [shorter]).factor == 1.0


def test_a_singularity_limits_the_factor_with_a_margin():
    """A platform that would rise into the base plane (legs coplanar): the example stops
    short of it, its condition numbers within FIT_LIMITS, and the reason says why."""
    m = upu3.Manipulator.from_mapping({"geometry": {"height": 0.3, "piston_length": 0.3}})
    fit = fit_example("vertical", [m])
    assert fit.scaled and "parallel singularity" in fit.reason and fit.hint == ""
    assert "would reach it" not in fit.text()
    assert "condition numbers <= 1000" in fit.text()
    position = fit.motion.evaluate(uniform_times(3.0, 1001)).position
    condition = upu3.kinematic_jacobian(m, position, limits=NO_LIMITS).condition
    assert condition.max() <= FIT_LIMITS.error
    larger = CosineMotion(fit.motion.start, _next_step(fit.motion.amplitude))
    assert "parallel singularity" in motion_failure([m], larger, FIT_LIMITS)
    # Reach only (as check fits it): the paper's own amplitude, which ends in the plane.
    assert fit_example("vertical", [m], limits=NO_LIMITS).factor == 1.0


def test_an_example_that_cannot_fit_at_all_says_what_would(capsys, tmp_path):
    """The slider at the central configuration a hair from the base joint: rising at all
    pulls the piston past it."""
    paper = upu3.Manipulator.paper()
    piston = paper.central_leg_length - 1e-6
    config = tmp_path / "tight.toml"
    config.write_text(f"[geometry]\npiston_length = {piston!r}\n")
    m = upu3.Manipulator.from_toml(config)
    with pytest.raises(ExampleError) as caught:
        fit_example("vertical", [m])
    message = str(caught.value)
    assert message.startswith(
        "vertical example (eq. 4, z* = 0.15 m) does not fit this manipulator, not even "
        "scaled by 0.01: "
    )
    assert "leg A cannot reach it" in message
    hint = re.search(r"with piston_length <= (\S+) m the sliders would reach it$", message)
    assert hint, message
    shorter = dataclasses.replace(m, piston_length=float(hint.group(1)))
    assert fit_example("vertical", [shorter]).factor == 1.0
    out = tmp_path / "out"
    for argv in (
        ["reproduce", "--out", str(out), "--samples", "11"],
        ["verify", "--random", "0"],
        ["check"],
    ):
        status, stdout, err = run(capsys, *argv, "--config", str(config))
        one_line_error(status, stdout, err)
        assert "vertical example (eq. 4, z* = 0.15 m) does not fit" in err
    assert not out.exists()


@pytest.mark.parametrize("base_axis", ["vertical", "tangent"])
def test_the_paper_geometry_keeps_the_paper_amplitudes(capsys, base_axis):
    m = dataclasses.replace(upu3.Manipulator.paper(), base_axis=base_axis)
    for case in PAPER_CASES:
        fit = fit_example(case, _architectures(m))
        assert fit.factor == 1.0 and not fit.scaled and fit.reason is None
        assert fit.motion == paper_motion(case, m) and fit.motion.amplitude == PAPER_CASES[case]
        assert fit.label == case and fit.text() == ""
    status, stdout, err = run(capsys, "verify", "--random", "0", "--base-axis", base_axis)
    assert status == 0 and err == "" and "scaled" not in stdout
    status, stdout, err = run(capsys, "check", "--base-axis", base_axis)
    assert status == 0 and err == "" and "motion: vertical, 31 samples" in stdout


# --- one fitted default for every command (#18) -------------------------------------------


@pytest.mark.parametrize("allow", [False, True])
def test_check_runs_the_default_every_command_runs_and_strict_passes_it(capsys, tmp_path, allow):
    """check used to fit the default to the reach alone, so that --strict failed on the
    motion it had chosen (9 of 31 samples beyond the joint limits): it now fits it as
    solve and size do, says so in the same words, and reports the poses beyond the limits
    only of a motion the user gives."""
    import json

    config = write_file(tmp_path, "mine.toml", LIMITED_DESIGNER_TOML)
    extra = ["--allow-limits"] if allow else []
    status, out, check_err = run(capsys, "check", "--config", config, "--strict", *extra)
    assert status == 0, check_err
    if allow:  # reported, not a failure
        assert "beyond them, first leg A" in out
        assert "(allowed) (the default motion, fitted to the reach)" in out
    else:
        assert (
            "joint limits: every sample within them (the default motion, fitted within them)" in out
        )
    label = re.search(r"(?m)^motion: (.*), 31 samples over \[0, 3\] s$", out).group(1)
    assert label.startswith("vertical x0.")
    status, out, solve_err = run(capsys, "solve", "--config", config, "--format", "json", *extra)
    assert status == 0
    assert json.loads(out)["meta"]["case"] == label
    status, _, size_err = run(capsys, "size", "--config", config, *extra)
    assert status == 0
    # The same line, but the command's own name (twice: `upu3: check: ...; upu3 -v check
    # says why`).
    said = [err.splitlines()[0] for err in (check_err, solve_err, size_err)]
    assert said[0].replace("check", "solve") == said[1] == said[2].replace("size", "solve"), said
    if not allow:  # the fitted motion, sampled finer than the fit, is within the limits
        # The notice's full text (-v) says what the fit held it to.
        status, _, verbose = run(capsys, "-v", "check", "--config", config, "--strict")
        assert status == 0 and "within its joint limits" in verbose, verbose
        status, _, err = run(capsys, "solve", "--config", config, "--samples", "3001")
        assert status == 0 and "warning" not in err, err
    # A motion given: what lies beyond is reported, and --strict fails on it (not allowed).
    status, out, err = run(capsys, "check", "--config", config, "--strict",
                           "--amplitude", "0,0,0.05", *extra)  # fmt: skip
    assert "joint limits: 4 of 31 samples beyond them, first leg A at t = 2.7 s" in out
    assert status == (0 if allow else 1)


# --- every suggested length or stroke passes the check it is suggested for (#18) --------


def _suggested_design(m, hint: str):
    """``m`` with the changes a hint names (``piston_length <= 0.292 m and
    limits.stroke = [0.02, 0.295] m``), read back from its words."""
    changes = {}
    for key, value in re.findall(r"(piston_length|cylinder_length) [<>]= (\S+) m", hint):
        changes[key] = float(value)
    stroke = re.search(r"limits\.stroke = \[(\S+), (\S+)\] m", hint)
    if stroke:
        pair = (float(stroke.group(1)), float(stroke.group(2)))
        changes["limits"] = dataclasses.replace(m.limits, stroke=pair)
    assert changes, hint
    return dataclasses.replace(m, **changes)


def _limited_designers(tmp_path):
    config = write_file(tmp_path, "mine.toml", LIMITED_DESIGNER_TOML)
    m = upu3.Manipulator.from_toml(config)
    short = dataclasses.replace(m.limits, stroke=(0.02, 0.28))
    return {
        "designer": m,
        "short cylinder": dataclasses.replace(m, cylinder_length=0.3, limits=short),
        "long piston, default stroke": dataclasses.replace(
            upu3.Manipulator.paper(), piston_length=0.9, cylinder_length=0.3
        ),
        "narrow stroke": dataclasses.replace(
            upu3.Manipulator.paper(), limits={"stroke": [0.35, 0.9]}
        ),
    }


def test_the_suggested_design_solves_the_paper_example(capsys, tmp_path):
    """`size` on the issue's designer suggested piston_length <= 0.312 m, which only keeps
    the sliders above 0 (0.0142 m < stroke min 0.02 m): the hint now counts the stroke's
    min (and raises its max where the longest leg needs it), and each one given is solved."""
    config = write_file(tmp_path, "mine.toml", LIMITED_DESIGNER_TOML)
    # The notice's full text (with the hint) is -v's; the short line says where to look.
    status, _, err = run(capsys, "-v", "size", "--config", config)
    assert status == 0
    hint = re.search(r"; (\S.*) would reach it$", err.strip()).group(1)
    assert hint != "piston_length <= 0.312 m", hint
    checked = 0
    for name, m in _limited_designers(tmp_path).items():
        for case in PAPER_CASES:
            try:
                fit = fit_example(case, [m])
                hint = fit.hint
                assert hint == "" or f"; {hint} would reach it" in fit.text()
            except ExampleError as error:  # not even 1% fits: the error says what would
                hint = re.search(r"with (.*) the sliders would reach it$", str(error)).group(1)
            if not hint:
                continue
            design = _suggested_design(m, hint)
            motion = paper_motion(case, m)
            assert motion.amplitude == PAPER_CASES[case]
            times = uniform_times(motion.duration, 3001)
            with warnings.catch_warnings():
                warnings.simplefilter("error")  # no pose beyond a limit, none near-singular
                result = upu3.solve_motion(design, motion, times, reactions=False)
            low, high = design.limits.stroke
            sliders = result.joint_position[..., 2]
            assert low <= sliders.min() and sliders.max() <= high, (name, case)
            checked += 1
    assert checked >= 6


def test_a_hint_that_does_not_suffice_says_what_then_stops_it(tmp_path):
    """Angles of +-10 deg: a shorter piston gives the sliders their stroke, but a joint
    angle is then beyond its limit; the hint says both, and the changed design is refused
    for that very angle."""
    m = _limited_designers(tmp_path)["designer"]
    tight = dataclasses.replace(m, limits=dataclasses.replace(m.limits, phi10_deg=(-10, 10)))
    fit = fit_example("vertical", [tight])
    assert fit.hint == "piston_length <= 0.292 m"
    assert "would reach it" not in fit.text()
    assert (
        "piston_length <= 0.292 m would give the sliders their stroke, but then leg" in fit.text()
    )
    assert "universal-joint angle phi10" in fit.hint_falls_short
    design = _suggested_design(tight, fit.hint)
    motion = paper_motion("vertical", tight)
    with pytest.raises(upu3.LimitError, match="universal-joint angle phi10"):
        upu3.solve_motion(design, motion, uniform_times(motion.duration, 301), reactions=False)
