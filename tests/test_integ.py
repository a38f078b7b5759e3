"""The pieces of issues 12 and 13 working together: the sizing's margins to the stroke
limits, the fitted examples within the joint limits, the scaled default motion of every
command that solves, forward kinematics under ``[limits]``, and the limit warnings on the
report's page."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import re

import numpy as np
import pytest
from conftest import DESIGNER, run

import upu3
from upu3.dynamics.sizing import MARGIN_KEYS, SIZING_KEYS, size_actuators
from upu3.motion.base import uniform_times


def config_file(capsys, path, geometry=None, stroke=None):
    """``upu3 config`` edited: ``geometry``'s keys set, and ``[limits] stroke`` fixed."""
    status, text, _ = run(capsys, "config")
    assert status == 0
    for key, value in (geometry or {}).items():
        text, count = re.subn(rf"^{key} = \S+", f"{key} = {value}", text, flags=re.M)
        assert count == 1, key
    if stroke is not None:
        text, count = re.subn(r"^# stroke = .*$", f"stroke = {list(stroke)}", text, flags=re.M)
        assert count == 1
    path.write_text(text)
    return str(path)


# --- 1. sizing: the margins to the stroke limits ------------------------------------------

STROKE = (0.2, 0.5)  # m: the horizontal example uses lambda32 in [0.287, 0.388]


@pytest.fixture(scope="module")
def horizontal():
    m = dataclasses.replace(upu3.Manipulator.paper(), limits={"stroke": list(STROKE)})
    motion = upu3.paper_motion("horizontal", m)
    return m, upu3.solve_motion(m, motion, uniform_times(motion.duration, 61))


def test_margins_are_the_stroke_used_against_the_limits(horizontal):
    m, result = horizontal
    sizing = result.summary(m)
    assert sizing.stroke_limit == STROKE
    for leg, name in enumerate("ABC"):
        sliders = result.slider_position[:, leg]
        item = sizing[name]
        assert item.stroke_margin_low == np.min(sliders) - STROKE[0]
        assert item.stroke_margin_high == STROKE[1] - np.max(sliders)
        assert list(item.to_dict()) == [*SIZING_KEYS, *MARGIN_KEYS]
    assert sizing.A.stroke_margin_low > 0.08 and sizing.C.stroke_margin_high < 0.12
    # The Model of the manipulator gives the same; without one there are no margins.
    assert result.summary(m.model) == sizing
    alone = result.summary()
    assert alone.stroke_limit is None and alone.A.stroke_margin_low is None
    assert list(alone.to_dict()["A"]) == list(SIZING_KEYS)


def test_margins_default_to_the_cylinder_and_go_negative_beyond_the_limits():
    m = upu3.Manipulator.paper()  # stroke [0, l2] = [0, 1] m, derived
    motion = upu3.paper_motion("combined", m)
    result = upu3.solve_motion(m, motion, uniform_times(3.0, 31), reactions=False)
    item = result.summary(m).A
    assert item.stroke_margin_low == item.stroke_min
    assert item.stroke_margin_high == 1.0 - item.stroke_max
    narrow = dataclasses.replace(m, limits={"stroke": [0.1, 0.9]})
    with pytest.warns(upu3.LimitWarning):
        beyond = upu3.solve_motion(narrow, motion, result.time, reactions=False, allow_limits=True)
    assert beyond.summary(narrow).A.stroke_margin_low == pytest.approx(item.stroke_min - 0.1)
    assert beyond.summary(narrow).A.stroke_margin_low < 0


def test_summary_refuses_what_is_not_a_manipulator(horizontal):
    with pytest.raises(upu3.MotionError, match=r"^summary: manipulator = 5: expected"):
        size_actuators(horizontal[1], 5)


def test_size_shows_the_margins_to_the_file_limits(capsys, tmp_path, horizontal):
    m, result = horizontal
    config = config_file(capsys, tmp_path / "m.toml", stroke=STROKE)
    args = ("size", "--case", "horizontal", "--samples", "61", "--config", config)
    status, out, err = run(capsys, *args, "--format", "json")
    assert status == 0 and err == ""
    data = json.loads(out)
    assert data == result.summary(m).to_dict()
    assert all(list(v) == [*SIZING_KEYS, *MARGIN_KEYS] for v in data.values())
    status, out, err = run(capsys, *args)
    assert status == 0 and err == ""
    header, *rows = out.splitlines()
    assert header.endswith("margin to min [m]  margin to max [m]")
    for line, name in zip(rows, "ABC", strict=True):
        words = line.split()
        assert float(words[-2]) == pytest.approx(data[name]["stroke_margin_low"], rel=5e-6)
        assert float(words[-1]) == pytest.approx(data[name]["stroke_margin_high"], rel=5e-6)


def test_report_sizing_table_has_the_margins(horizontal):
    from upu3.analysis.report_run import solve_for_report
    from upu3.app.report_content import report_page

    m, result = horizontal
    run_, _ = solve_for_report(m, upu3.paper_motion("horizontal", m), result.time, "horizontal")
    page = report_page(run_, "", "t")
    table = page[page.index('<table id="sizing">') : page.index("</table>")]
    titles = {"margin to min": "stroke_margin_low", "margin to max": "stroke_margin_high"}
    for title, key in titles.items():
        cells = re.search(rf"<tr><td>{title}</td><td>m</td>(.*?)</tr>", table).group(1)
        values = [float(v) for v in re.findall(r"<td>([^<]*)</td>", cells)]
        expected = [getattr(result.summary(m)[name], key) for name in "ABC"]
        np.testing.assert_allclose(values, expected, rtol=5e-6)
    assert "[limits] stroke = [0.2, 0.5] m" in page


def test_reproduce_summary_has_the_margins(horizontal):
    from upu3.app.reproduce import summary_csv, summary_text

    m, result = horizontal
    summaries = {"horizontal": result.summary(m)}
    text = summary_text(summaries, m.base_axis)
    header, *lines = text.splitlines()
    assert re.search(r"\[N m\]\s+margin to min \[m\]\s+margin to max \[m\]$", header)
    for line, name in zip(lines, "ABC", strict=True):
        item = summaries["horizontal"][name]
        words = line.split()
        assert float(words[-2]) == pytest.approx(item.stroke_margin_low, abs=5e-5)
        assert float(words[-1]) == pytest.approx(item.stroke_margin_high, abs=5e-5)
    rows = list(csv.DictReader(io.StringIO(summary_csv(summaries, m.base_axis))))
    for row, name in zip(rows, "ABC", strict=True):
        item = summaries["horizontal"][name]
        assert float(row["stroke_margin_low_m"]) == item.stroke_margin_low
        assert float(row["stroke_margin_high_m"]) == item.stroke_margin_high
    # Summaries without the manipulator have no such columns.
    assert "margin" not in summary_text({"horizontal": result.summary()}, m.base_axis)


# --- 2. the fitted examples keep within the joint limits ----------------------------------


def _one_step_larger(amplitude) -> tuple[float, float, float]:
    """The amplitude one unit larger in the third significant digit of its largest entry
    (the fit's resolution), in the same direction."""
    largest = max(abs(v) for v in amplitude)
    step = 10.0 ** (np.floor(np.log10(largest)) - 2)
    return tuple(v * (largest + step) / largest for v in amplitude)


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
    larger = dataclasses.replace(fit.motion, amplitude=_one_step_larger(fit.motion.amplitude))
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
    larger = dataclasses.replace(fit.motion, amplitude=_one_step_larger(fit.motion.amplitude))
    with pytest.raises(upu3.LimitError, match="limits.phi10_deg"):
        upu3.solve_motion(m, larger, uniform_times(3.0, 1001), reactions=False)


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


# --- 3. every command run without a motion: the paper's example, scaled to fit -------------

SCALED = "vertical example scaled by 0.619 to z* = 0.0929 m"


@pytest.fixture
def designer(capsys, tmp_path):
    return config_file(capsys, tmp_path / "designer.toml", DESIGNER)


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


# --- 4. forward kinematics honours [limits] stroke ----------------------------------------


def test_forward_kinematics_refuses_sliders_beyond_the_stroke_limits():
    import warnings

    m = dataclasses.replace(upu3.Manipulator.paper(), limits={"stroke": [0.1, 0.9]})
    # Sliders of known poses (inverse kinematics): two within [0.1, 0.9] m, then one with
    # leg C at 0.917 m and one with every leg at 0.0955 m.
    poses = [[0.0, 0.0, 0.8], [0.05, 0.02, 0.8], [0.25, 0.1, 1.35], [0.0, 0.0, 0.54]]
    sliders = upu3.inverse_kinematics(m.model, poses).slider_position
    inside = sliders[:2]
    with pytest.raises(upu3.LimitError) as caught:
        upu3.forward_kinematics(m, sliders)
    assert str(caught.value) == (
        f"sliders[2] = {sliders[2].tolist()}: leg C slider position lambda32 = "
        f"{float(sliders[2, 2])!r} m is beyond the stroke limit max = 0.9 m "
        "(limits.stroke = [0.1, 0.9])"
    )
    with pytest.warns(upu3.LimitWarning) as said:
        position = upu3.forward_kinematics(m, sliders, allow_limits=True)
    assert len(said) == 1
    assert str(said[0].message).endswith("; 2 sample(s) beyond the joint limits (allowed)")
    # Allowed, the poses are the geometry's: inverse kinematics gives the sliders back.
    np.testing.assert_allclose(position, poses, rtol=0, atol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # within the limits: no warning
        upu3.forward_kinematics(m, inside)
    # The cylinder is still the physical reach, whatever is allowed.
    with pytest.raises(upu3.UnreachablePoseError, match="leg C .* above cylinder_length"):
        upu3.forward_kinematics(m, [0.3, 0.3, 1.05], allow_limits=True)


def test_fk_command_honours_the_file_stroke(capsys, tmp_path):
    config = config_file(capsys, tmp_path / "narrow.toml", stroke=(0.1, 0.9))
    args = ("fk", "--config", config, "--sliders", "0.3,0.3,0.05")
    status, out, err = run(capsys, *args)
    assert status != 0 and out == "" and len(err.splitlines()) == 1
    assert err.startswith("upu3: error: sliders[0] = [0.3, 0.3, 0.05]: leg C slider position")
    assert "beyond the stroke limit min = 0.1 m (limits.stroke = [0.1, 0.9])" in err
    status, out, err = run(capsys, *args, "--allow-limits")
    assert status == 0 and err.startswith("upu3: warning: sliders[0] = [0.3, 0.3, 0.05]")
    m = upu3.Manipulator.from_toml(config)
    expected = upu3.forward_kinematics(m, [0.3, 0.3, 0.05], allow_limits=True)
    assert out == "x,y,z\n" + ",".join(repr(float(v)) for v in expected[0]) + "\n"


def test_allow_limits_runs_the_paper_default_and_warns(capsys, tmp_path):
    from upu3.analysis.fit import fit_example

    config = config_file(capsys, tmp_path / "narrow.toml", stroke=(0.1, 0.9))
    m = upu3.Manipulator.from_toml(config)
    assert fit_example("vertical", [m], joint_limits=False).factor == 1.0
    status, out, err = run(capsys, "solve", "--config", config, "--allow-limits")
    assert status == 0 and "scaled" not in err
    assert err.startswith("upu3: warning: leg A at t = 2.3 s (sample 23): slider position")
    status, paper, _ = run(
        capsys, "solve", "--config", config, "--case", "vertical", "--allow-limits"
    )
    assert out == paper
    # check reports the poses beyond the limits of a motion given.
    status, out, err = run(capsys, "check", "--config", config, "--case", "vertical")
    assert status == 0 and err == ""
    # By hand: lambda32 = hypot(0.4268, 0.1) - 0.6 < 0.1 m where G is above z = 0.5458 m,
    # 0.15 (1 - cos(pi t / 3)) > 0.2542 m: t > 2.233 s, the 8 samples t = 2.3 ... 3.0 s.
    assert "motion: vertical, 31 samples" in out
    assert "joint limits: 8 of 31 samples beyond them, first leg A at t = 2.3 s" in out


# --- 5. the report lists the limit warnings -----------------------------------------------


def test_report_lists_the_limit_warnings(capsys, tmp_path):
    import html
    import math

    pytest.importorskip("plotly", reason="upu3 report needs the extra upu3[report] (plotly)")
    config = config_file(capsys, tmp_path / "narrow.toml", stroke=(0.1, 0.9))
    page = tmp_path / "report.html"
    args = ("report", "--config", config, "--case", "vertical", "--samples", "31")
    status, out, err = run(capsys, *args, "--allow-limits", "-o", str(page))
    assert status == 0, err
    warning = err.split("upu3: warning: ", 1)[1].splitlines()[0]
    assert warning.startswith("leg A at t = 2.3 s (sample 23): slider position lambda32 = ")
    assert warning.endswith("; 8 sample(s) beyond the joint limits (allowed)")
    text = page.read_text(encoding="utf-8")
    block = text[text.index('id="warnings"') : text.index("</div>", text.index('id="warnings"'))]
    assert f"<li>{html.escape(warning)}</li>" in block
    # By hand (tests/test_integ.py, check): 8 of the 31 samples, t = 2.3 ... 3.0 s.
    assert (
        '<p id="limits">Joint limits: limits.stroke = [0.1, 0.9] m: 8 of 31 samples beyond '
        "them (allowed by --allow-limits); the first: leg A at t = 2.3 s (sample 23)"
    ) in text
    # The margin to min is negative: at t = 3 s G is 0.5 m below the base, lambda32 =
    # hypot(0.6 - 0.2 cos 30deg, 0.2 sin 30deg, 0.5) - 0.6 m.
    lowest = math.hypot(0.6 - 0.2 * math.cos(math.radians(30)), 0.1, 0.5) - 0.6
    row = re.search(r"<tr><td>margin to min</td><td>m</td>(.*?)</tr>", text).group(1)
    margins = [float(v) for v in re.findall(r"<td>([^<]*)</td>", row)]
    np.testing.assert_allclose(margins, [lowest - 0.1] * 3, rtol=1e-5)
    # Within the limits the page says so.
    status, out, err = run(capsys, "report", "--config", config, "--samples", "5", "-o", str(page))
    assert status == 0 and "warning" not in err, err
    assert "limits.stroke = [0.1, 0.9] m: every sample within them." in page.read_text()
