"""Defaults that fit the manipulator (issue 12, item 7): reproduce, verify and check run
the paper's examples scaled down to what another geometry reaches, and say so."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re
import warnings

import numpy as np
import pytest
from conftest import (
    DESIGNER,
    DESIGNER_TOML,
    LIMITED_DESIGNER_TOML,
    config_file,
    one_line_error,
    run,
    write_file,
)

import upu3
from upu3.analysis.fit import (
    FIT_LIMITS,
    ExampleError,
    fit_example,
    motion_failure,
    stroke_needed,
)
from upu3.analysis.verify import amplitude_error
from upu3.conditioning import NO_LIMITS
from upu3.errors import UnreachablePoseError
from upu3.kinematics.inverse import inverse_kinematics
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


@pytest.mark.slow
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
    condition = upu3.kinematic_jacobian(m, position, condition_limits=NO_LIMITS).condition
    assert condition.max() <= FIT_LIMITS.error
    larger = CosineMotion(fit.motion.start, _next_step(fit.motion.amplitude))
    assert "parallel singularity" in motion_failure([m], larger, FIT_LIMITS)
    # Reach only (as check fits it): the paper's own amplitude, which ends in the plane.
    assert fit_example("vertical", [m], condition_limits=NO_LIMITS).factor == 1.0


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


# --- an example that does not fit runs scaled to the amplitude that does ------------------


def _lowest_vertical_reach(m: upu3.Manipulator) -> float:
    """Hand calculation: on the vertical line x = y = 0 each leg's horizontal reach
    rho = |A4 - A1| in plan is fixed, and the slider hits 0 when |A1A4| = l3, at depth
    z = sqrt(l3^2 - rho^2); so eq. (4) with z* = (h - z) / 2 is the largest that fits."""
    rho = np.linalg.norm((m.platform_joint_offsets - m.base_joints)[:, :2], axis=1)
    return float(np.max(np.sqrt(m.piston_length**2 - rho**2)))


@pytest.mark.slow
@pytest.mark.parametrize("command", ["reproduce", "verify"])
def test_an_example_that_does_not_fit_runs_scaled_to_the_amplitude_that_fits(
    capsys, tmp_path, monkeypatch, command
):
    """Issue 12, item 7: the example runs scaled down (it failed with the amplitude named
    before), and says so with the largest amplitude that fits, by hand calculation."""
    import upu3.app.reproduce

    # reproduce: the vertical example only (the one scaled; the other's run is the same
    # writing, and its simulations half the test's time).
    if command == "reproduce":
        monkeypatch.setattr(upu3.app.reproduce, "EXAMPLES", upu3.app.reproduce.EXAMPLES[:1])
    config = tmp_path / "long_piston.toml"
    config.write_text("[geometry]\npiston_length = 0.7\n")
    m = upu3.Manipulator.from_toml(config)
    extra = ["--out", str(tmp_path / "out")] if command == "reproduce" else ["--random", "0"]
    argv = ("-v", command, "--config", str(config), "--samples", "11", *extra)
    status, out, err = run(capsys, *argv)  # -v: the reason in full
    assert status == 0, err
    note = next(line for line in err.splitlines() if "vertical example scaled by" in line)
    assert "the paper's z* = 0.15 m does not fit" in note and "leg A cannot reach it" in note
    # The summary (reproduce) or the table (verify) names the scaled run, once.
    assert note.startswith(f"upu3: {command}: ") and "vertical x0." in out
    assert "does not fit" not in out
    used = float(note.split("to z* = ")[1].split(" m")[0])
    largest = (m.height - _lowest_vertical_reach(m)) / 2
    assert largest * (1 - 1e-2) <= used <= largest, (used, largest)
    amplitude = f"0,0,{used:g}"
    status, _, err = run(capsys, "solve", "--config", str(config), "--amplitude", amplitude)
    assert status == 0, err
    too_far = f"0,0,{largest * 1.001!r}"
    status, _, err = run(capsys, "solve", "--config", str(config), "--amplitude", too_far)
    assert status == 2 and "leg A cannot reach it" in err
    assert (tmp_path / "out").exists() == (command == "reproduce")


def test_the_horizontal_example_is_scaled_too(capsys, tmp_path):
    config = tmp_path / "short_cylinder.toml"
    config.write_text("[geometry]\ncylinder_length = 0.33\n")
    status, out, err = run(capsys, "-v", "verify", "--config", str(config), "--random", "0")
    assert status == 0, err
    note = next(line for line in err.splitlines() if "horizontal example scaled by" in line)
    assert "the paper's x* = y* = 0.05 m does not fit" in note and "above cylinder_length" in note
    used = float(note.split("to x* = y* = ")[1].split(" m")[0])
    assert 0 < used < 0.05
    status, _, err = run(
        capsys, "solve", "--config", str(config), "--amplitude", f"{used},{used},0"
    )
    assert status == 0, err


# --- the fitted examples keep within the joint limits -------------------------------------


@pytest.mark.parametrize("case", ["vertical", "combined"])
def test_fit_keeps_a_narrow_stroke(case):
    from upu3.analysis.fit import fit_example, stroke_needed

    m = dataclasses.replace(upu3.Manipulator.paper(), limits={"stroke": [0.1, 0.9]})
    fit = fit_example(case, [m])
    assert 0.5 < fit.factor < 1.0
    assert "beyond the stroke limit min = 0.1 m (limits.stroke = [0.1, 0.9])" in fit.reason
    # The shortest leg along the segment of eq. (4), in closed form: lambda32 = |A1A4| - l3.
    shortest, _ = stroke_needed(m, fit.motion)
    assert shortest - m.piston_length >= 0.1
    larger = dataclasses.replace(fit.motion, amplitude=_next_step(fit.motion.amplitude))
    assert stroke_needed(m, larger)[0] - m.piston_length < 0.1  # the largest that keeps it
    # The paper's own stroke, 0.0649 m (vertical) or 0.0299 m (combined), would reach it.
    paper_low = stroke_needed(m, upu3.paper_motion(case, m))[0] - m.piston_length
    assert fit.hint == f"limits.stroke = [{np.floor(paper_low * 1e4) / 1e4:g}, 0.9] m"
    result = upu3.solve_motion(m, fit.motion, uniform_times(3.0, 301))  # no LimitError
    assert np.min(result.slider_position) >= 0.1


def test_fit_keeps_the_joint_angle_limits():
    from upu3.analysis.fit import fit_example

    m = dataclasses.replace(upu3.Manipulator.paper(), limits={"phi10_deg": [-2.0, 2.0]})
    fit = fit_example("horizontal", [m])
    assert fit.factor < 1.0 and "limits.phi10_deg = [-2.0, 2.0]" in fit.reason
    result = upu3.solve_motion(m, fit.motion, uniform_times(3.0, 301), reactions=False)
    assert np.max(np.abs(np.degrees(result.joint_position[..., 0]))) <= 2.0
    larger = dataclasses.replace(fit.motion, amplitude=_next_step(fit.motion.amplitude))
    with pytest.raises(upu3.LimitError, match="limits.phi10_deg"):
        upu3.solve_motion(m, larger, uniform_times(3.0, 1001), reactions=False)


@pytest.mark.slow
def test_verify_and_reproduce_run_with_a_narrow_stroke(capsys, tmp_path):
    config = config_file(capsys, tmp_path / "narrow.toml", stroke=(0.1, 0.9))
    status, out, err = run(capsys, "-v", "verify", "--config", config, "--random", "0")
    assert status == 0, err
    assert "all 3 cases agree" in out
    assert "upu3: verify: vertical example scaled by 0.847 to z* = 0.127 m" in err
    assert "within its joint limits" in err and "limits.stroke = [0.0649, 0.9] m would" in err
    folder = tmp_path / "out"
    status, out, err = run(
        capsys, "reproduce", "--config", config, "--out", str(folder), "--samples", "31"
    )
    assert status == 0, err
    assert "upu3: reproduce: vertical example scaled by 0.847" in err
    rows = list(csv.DictReader(io.StringIO((folder / "summary.csv").read_text())))
    assert min(float(row["stroke_margin_low_m"]) for row in rows) >= 0.0


# --- every command run without a motion: the paper's example, scaled to fit ---------------


SCALED = "vertical example scaled by 0.619 to z* = 0.0929 m"


@pytest.fixture
def designer(designer_toml):
    """The designer's file, as a command-line argument."""
    return str(designer_toml)


def _fitted(config):
    from upu3.analysis.fit import fit_example

    m = upu3.Manipulator.from_toml(config)
    return m, fit_example("vertical", [m]).motion


def test_solve_without_a_motion_runs_the_scaled_example(capsys, designer):
    status, out, err = run(capsys, "solve", "--config", designer, "--format", "json")
    assert status == 0, err
    # One short line (issue 20: it was ~400 characters on every command) ...
    assert err == (
        f"upu3: solve: {SCALED} (the largest this manipulator follows; upu3 -v solve says why)\n"
    )
    # ... and the reason in full with -v.
    status, verbose_out, verbose_err = run(
        capsys, "-v", "solve", "--config", designer, "--format", "json"
    )
    assert status == 0 and verbose_out == out
    assert verbose_err.startswith(f"upu3: solve: {SCALED} (the largest this manipulator follows")
    assert "piston_length <= 0.41 m would reach it" in verbose_err
    assert len(verbose_err.splitlines()) == 1
    data = json.loads(out)
    assert data["meta"]["case"] == "vertical x0.619 (z* = 0.0929 m)"
    assert data["meta"]["motion"]["amplitude"] == [0.0, 0.0, 0.0929]
    m, motion = _fitted(designer)
    expected = upu3.solve_motion(m, motion, uniform_times(3.0, 31), reactions=False)
    np.testing.assert_array_equal(data["columns"]["f_A"], expected.force[:, 0])
    # The largest amplitude the sliders follow: leg A comes within 0.2 mm of lambda32 = 0.
    assert 0.0 <= np.min(expected.slider_position) < 2e-4


@pytest.mark.slow
def test_size_plot_report_animate_without_a_motion_run_the_scaled_example(
    capsys, tmp_path, designer
):
    m, motion = _fitted(designer)
    status, out, err = run(capsys, "size", "--config", designer, "--format", "json")
    assert status == 0 and err.startswith(f"upu3: size: {SCALED}"), err
    times = uniform_times(3.0, 31)
    expected = upu3.solve_motion(m, motion, times, reactions=False).summary(m).to_dict()
    assert json.loads(out) == expected
    out_dir = tmp_path / "plots"
    args = ("--config", designer, "--samples", "5")
    status, out, err = run(capsys, "plot", *args, "--quantities", "force", "--out", str(out_dir))
    assert status == 0 and err.startswith(f"upu3: plot: {SCALED}"), err
    assert "vertical x0.619 (z* = 0.0929 m) motion" in (out_dir / "force.svg").read_text()
    page = tmp_path / "report.html"
    status, out, err = run(capsys, "report", *args, "-o", str(page))
    assert status == 0 and err.startswith(f"upu3: report: {SCALED}"), err
    assert "vertical x0.619 (z* = 0.0929 m): eq. (4)" in page.read_text()
    status, out, err = run(capsys, "animate", *args, "-o", str(tmp_path / "a.gif"))
    assert status == 0 and err.startswith(f"upu3: animate: {SCALED}"), err
    assert (tmp_path / "a.gif").read_bytes()[:6] == b"GIF89a"


def test_the_paper_geometry_keeps_the_paper_default(capsys):
    status, default, err = run(capsys, "solve")
    assert status == 0 and err == ""
    status, vertical, err = run(capsys, "solve", "--case", "vertical")
    assert status == 0 and err == "" and default == vertical
    status, out, err = run(capsys, "size", "--format", "json")
    assert status == 0 and err == ""
    assert json.loads(out) == json.loads(
        run(capsys, "size", "--case", "vertical", "--format", "json")[1]
    )


def test_a_default_that_cannot_fit_at_all_is_one_error(capsys, tmp_path):
    config = config_file(capsys, tmp_path / "off.toml", stroke=(0.35, 0.9))  # l1 = 0.312 m
    status, out, err = run(capsys, "solve", "--config", config)
    assert status != 0 and out == "" and len(err.splitlines()) == 1
    assert err.startswith("upu3: error: vertical example (eq. 4, z* = 0.15 m) does not fit")
    assert "limits.stroke = [0.0649, 0.9] m" in err


def test_an_amplitude_that_does_not_fit_suggests_one_that_does(capsys):
    from upu3.app.cli import main

    assert main(["solve", "--amplitude", "10,0,0"]) == 2
    err = capsys.readouterr().err
    match = re.search(
        r"--amplitude 10,0,0 \(x\* = 10 m\) does not fit .* leg [ABC] cannot reach "
        r"it.*; the manipulator follows --amplitude ([0-9.]+),0,0\n$",
        err,
    )
    assert match, err
    # ... and the suggestion is one the manipulator follows (solve succeeds with it).
    assert main(["solve", "--amplitude", f"{match.group(1)},0,0"]) == 0
    capsys.readouterr()
    # An amplitude beyond any reach is answered with one that fits as well.
    assert run(capsys, "solve", "--amplitude", "0.5,0,0", "--samples", "3")[0] == 0
    status, out, err = run(capsys, "solve", "--amplitude", "1e20,0,0", "--samples", "3")
    one_line_error(status, out, err)
    assert "no smaller amplitude" not in err
    assert "follows --amplitude" in err


# --- the default case and amplitudes that do not fit --------------------------------------


def test_default_case_that_does_not_fit_names_the_case(capsys, tmp_path):
    """QA finding 3. With no motion option the paper's vertical example runs scaled to
    what the designer's geometry reaches, and says so; an explicit ``--case vertical``
    that does not fit names the case and the amplitude that fits, as ``--amplitude``
    does; neither names the fit's own check samples (``position[578]``)."""
    config = write_file(tmp_path, "designer.toml", DESIGNER_TOML)
    status, out, err = run(capsys, "solve", "--config", config, "--samples", "3")
    assert status == 0, err
    assert "vertical example scaled by" in err and "position[" not in err
    assert "(sample " not in err
    status, out, err = run(capsys, "solve", "--config", config, "--case", "vertical")
    one_line_error(status, out, err)
    assert "--case vertical (" in err and "does not fit this manipulator" in err
    assert "follows --amplitude 0,0," in err and "leave --case vertical out" in err
    suggested = err.split("follows --amplitude ", 1)[1].split(" ", 1)[0]
    status, _, err = run(
        capsys, "solve", "--config", config, "--amplitude", suggested, "--samples", "31"
    )
    assert status == 0, err  # the amplitude it suggests does fit


# --- the amplitude suggested is the largest that fits -------------------------------------


def _reaches(manipulator, motion) -> bool:
    """Every leg reaches the motion at 2001 times (the inverse kinematics' reach rule)."""
    times = np.linspace(0.0, motion.duration, 2001)
    try:
        inverse_kinematics(manipulator, motion.evaluate(times).position, times)
    except UnreachablePoseError:
        return False
    return True


@pytest.mark.parametrize(
    "amplitude", [(1e20, 0.0, 0.0), (1e300, 0.0, 0.0), (-1e300, 0.0, 0.0), (1e20, 1e20, 0.0)]
)
def test_huge_amplitude_is_answered_with_the_largest_that_fits(paper_manipulator, amplitude):
    start = tuple(paper_manipulator.central_position)
    motion = CosineMotion(start, amplitude, 3.0)
    error = amplitude_error(paper_manipulator, motion, UnreachablePoseError("far"))
    text = str(error)
    assert "no smaller amplitude" not in text
    fit = [float(v) for v in text.rsplit("--amplitude ", 1)[1].split(",")]
    # the same direction as the amplitude given
    assert np.allclose(np.sign(fit), np.sign(amplitude))
    suggested = CosineMotion(start, tuple(fit), 3.0)
    assert _reaches(paper_manipulator, suggested)
    # three significant digits: one more unit in the third digit leaves the reach
    largest = max(abs(v) for v in fit)
    step = 10.0 ** (np.floor(np.log10(largest)) - 2)
    beyond = CosineMotion(start, tuple(v * (largest + 2 * step) / largest for v in fit), 3.0)
    assert not _reaches(paper_manipulator, beyond)


def test_within_reach_keeps_every_amplitude_that_fits(paper_manipulator):
    from upu3.analysis.verify import within_reach

    start = tuple(paper_manipulator.central_position)
    motion = CosineMotion(start, (1e6, 0.0, 0.0), 3.0)
    bounded = within_reach(paper_manipulator, motion)
    assert bounded.amplitude[0] < motion.amplitude[0]
    # the bound itself is out of reach (the legs are at most l2 + l3 long), and the
    # largest amplitude that fits (0.524 m, --amplitude 10,0,0) lies below it
    assert not _reaches(paper_manipulator, bounded)
    assert bounded.amplitude[0] > 0.524
    small = CosineMotion(start, (0.05, 0.0, 0.0), 3.0)
    assert within_reach(paper_manipulator, small) == small
