"""The interactive report (upu3 report), the animation (upu3 animate) and the bodies'
points they draw (upu3.mechanism_points)."""

from __future__ import annotations

import html
import importlib.util
import re
import sys
from html.parser import HTMLParser

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.kinematics.inverse import leg_end_points


# ------------------------------------------------------------ the bodies' points, by hand
@pytest.fixture(scope="module")
def combined():
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("combined", m), np.linspace(0, 3, 31))
    return m, result


def test_piston_ends_at_the_platform_joint(combined):
    """Loop closure: the piston's end reached through the joints is G + (A4 - G)."""
    m, result = combined
    points = upu3.mechanism_points(m, result.joint_position)
    offsets = m.model.platform_joint_offsets
    np.testing.assert_allclose(
        points.platform_joint, result.position[:, None, :] + offsets, rtol=0, atol=1e-12
    )
    np.testing.assert_allclose(points.platform_centre, result.position, rtol=0, atol=1e-12)
    configuration = upu3.inverse_kinematics(m, result.position)
    np.testing.assert_allclose(
        points.platform_joint, leg_end_points(m, configuration), rtol=0, atol=1e-12
    )


def test_leg_lengths_by_hand(combined):
    """|A1 A3| = lambda32, |A3 A4| = l3, |A1 cylinder end| = l2, all along one line; the
    base joints at l0 (cos alpha, sin alpha, 0)."""
    m, result = combined
    p = upu3.mechanism_points(m, result.joint_position)
    alpha = np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])
    a1 = 0.6 * np.stack([np.cos(alpha), np.sin(alpha), np.zeros(3)], -1)
    np.testing.assert_allclose(p.base_joint, np.broadcast_to(a1, p.base_joint.shape), atol=1e-15)
    lam = result.slider_position
    np.testing.assert_allclose(np.linalg.norm(p.slider_joint - p.base_joint, axis=-1), lam)
    np.testing.assert_allclose(np.linalg.norm(p.platform_joint - p.slider_joint, axis=-1), 0.6)
    np.testing.assert_allclose(np.linalg.norm(p.cylinder_end - p.base_joint, axis=-1), 1.0)
    leg = p.platform_joint - p.base_joint
    length = np.linalg.norm(leg, axis=-1)
    np.testing.assert_allclose(length, lam + 0.6)
    np.testing.assert_allclose(leg / length[..., None], p.leg_axis, atol=1e-14)
    # The slider stays inside its cylinder: A3 between A1 and the cylinder's end.
    assert np.all((lam >= 0) & (lam <= 1.0))


def test_joint_axes_by_hand(combined):
    """Vertical base axes (z1 = -z0); z2 unit, normal to z1 and to the leg."""
    m, result = combined
    p = upu3.mechanism_points(m, result.joint_position)
    np.testing.assert_allclose(
        p.first_axis, np.broadcast_to([0, 0, -1.0], p.first_axis.shape), atol=1e-15
    )
    np.testing.assert_allclose(np.linalg.norm(p.second_axis, axis=-1), 1.0)
    np.testing.assert_allclose(np.sum(p.second_axis * p.first_axis, -1), 0.0, atol=1e-14)
    np.testing.assert_allclose(np.sum(p.second_axis * p.leg_axis, -1), 0.0, atol=1e-14)


def test_one_sample_is_a_batch_of_one(combined):
    m, result = combined
    one = upu3.mechanism_points(m, result.joint_position[5])
    many = upu3.mechanism_points(m, result.joint_position)
    assert one.platform_joint.shape == (1, 3, 3)
    np.testing.assert_array_equal(one.platform_joint[0], many.platform_joint[5])
    with pytest.raises(upu3.Upu3Error, match=r"joint_position: expected shape \(N, 3, 3\)"):
        upu3.mechanism_points(m, np.zeros((4, 3)))


def test_tangent_axes_close_the_loops():
    """Tangent base axes (Tsai): the points close every loop too, and z1 is the tangent."""
    m = upu3.Manipulator(base_axis="tangent")
    result = upu3.solve_motion(m, upu3.paper_motion("combined", m), np.linspace(0, 3, 7))
    p = upu3.mechanism_points(m, result.joint_position)
    offsets = m.model.platform_joint_offsets
    np.testing.assert_allclose(p.platform_joint, result.position[:, None] + offsets, atol=1e-12)
    alpha = np.array([0.0, 2 * np.pi / 3, -2 * np.pi / 3])
    tangent = np.stack([-np.sin(alpha), np.cos(alpha), np.zeros(3)], -1)
    np.testing.assert_allclose(np.abs(np.sum(p.first_axis * tangent, -1)), 1.0, atol=1e-12)


# ------------------------------------------------------------------- the report's page
needs_plotly = pytest.mark.skipif(
    importlib.util.find_spec("plotly") is None,
    reason="NOT TESTED: plotly is not installed (the extra upu3[report]; make test installs it)",
)
REPORT_TIMES = np.linspace(0.0, 3.0, 41)


@pytest.fixture(scope="module")
def report_file(tmp_path_factory):
    """``upu3 report --case combined --samples 41`` written to a file, and the result
    ``solve_motion`` gives for the same motion and times."""
    if importlib.util.find_spec("plotly") is None:
        pytest.skip(needs_plotly.kwargs["reason"])
    from upu3.app.cli import main

    path = tmp_path_factory.mktemp("report") / "report.html"
    assert main(["report", "--case", "combined", "--samples", "41", "-o", str(path)]) == 0
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("combined", m), REPORT_TIMES)
    return path, result


class _Tags(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict]] = []
        self.open: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, dict(attrs)))
        if tag not in ("meta", "br", "img", "link", "input", "hr"):
            self.open.append(tag)

    def handle_endtag(self, tag):
        assert self.open and self.open[-1] == tag, (tag, self.open[-5:])
        self.open.pop()


def test_the_page_parses_and_fetches_nothing(report_file):
    path, _ = report_file
    text = path.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    parser = _Tags()
    parser.feed(text)
    parser.close()
    assert parser.open == []  # every element closed, in order
    names = [tag for tag, _ in parser.tags]
    assert names.count("script") >= 2 and "table" in names
    for tag, attrs in parser.tags:
        for key in ("src", "href", "data", "srcset", "poster", "action"):
            assert key not in attrs, f"<{tag} {key}={attrs[key]!r}> would fetch"
    assert not re.search(r"<script[^>]*\bsrc\s*=", text, re.I)
    assert not re.search(r"<link[^>]*\bhref\s*=\s*['\"]?https?:", text, re.I)
    assert "MathJax.js" not in text and "cdn.plot.ly/plotly" not in text.split("<script")[0]
    ids = {attrs.get("id") for _, attrs in parser.tags}
    assert {"upu3-report", "sizing", "parameters", "warnings"} <= ids


def test_the_page_shows_the_warnings_sizing_and_parameters(report_file):
    path, result = report_file
    text = path.read_text(encoding="utf-8")
    # Vertical base axes: the platform is free about z0, so the holding moment is said.
    peak = np.max(np.linalg.norm(result.holding_moment, axis=-1))
    assert f"up to {peak:.4g} N m" in text and "leave the platform free to rotate" in text
    summary = upu3.analysis.summary.summarize(result)
    for value in (*summary.peak_force, *summary.peak_power, *summary.work):
        assert f"<td>{value:.6g}</td>" in text
    assert "<td>base_radius</td><td>0.6</td><td>m</td>" in text


@needs_plotly
def test_near_singular_warnings_are_in_the_page(tmp_path, capsys):
    """A warning of the solve (here a low --condition-limit) is on stderr and on the page."""
    path = tmp_path / "r.html"
    status, out, err = run(
        capsys, "report", "--samples", "5", "--condition-limit", "1.5", "-o", str(path)
    )
    assert status == 0, err
    assert "upu3: warning:" in err and "condition number" in err
    text = path.read_text(encoding="utf-8")
    line = err.split("upu3: warning: ", 1)[1].splitlines()[0]
    assert html.escape(line.split(" (")[0]) in text


def test_a_refused_run_leaves_no_file(tmp_path, capsys):
    path = tmp_path / "r.html"
    status, out, err = run(capsys, "report", "--amplitude", "0,0,-2", "-o", str(path))
    one_line_error(status, out, err)
    assert "leg" in err and "t =" in err
    assert list(tmp_path.iterdir()) == []


def test_too_many_samples_are_refused(tmp_path, capsys):
    status, out, err = run(capsys, "report", "--samples", "5002", "-o", str(tmp_path / "r.html"))
    one_line_error(status, out, err)
    assert "--samples: 5002 samples; a report holds at most 5001" in err


def test_missing_plotly_names_the_extra(tmp_path, capsys, monkeypatch):
    for name in [n for n in sys.modules if n == "plotly" or n.startswith("plotly.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "plotly", None)  # import plotly raises ImportError
    status, out, err = run(capsys, "report", "--samples", "3", "-o", str(tmp_path / "r.html"))
    one_line_error(status, out, err)
    assert "upu3[report]" in err and "plotly" in err
    assert list(tmp_path.iterdir()) == []


@needs_plotly
def test_the_figure_holds_the_results_arrays():
    """Every curve of the figure is an array of the solve's result, bit for bit, and the
    frames move the bodies to mechanism_points of the result."""
    from upu3.app.report import report_figure
    from upu3.app.report_content import solve_for_report

    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("horizontal", m)
    times = np.linspace(0, 3, 9)
    report, _ = solve_for_report(m, motion, times, "horizontal")
    figure = report_figure(report)
    result = upu3.solve_motion(m, motion, times)
    curves = {trace.name: np.asarray(trace.y) for trace in figure.data if trace.type == "scatter"}
    for leg, name in enumerate("ABC"):
        assert curves[f"f_{name}"].tobytes() == result.force[:, leg].tobytes()
        assert curves[f"P_{name}"].tobytes() == result.power[:, leg].tobytes()
        assert curves[f"lambda32_{name}"].tobytes() == result.slider_position[:, leg].tobytes()
        assert curves[f"v32_{name}"].tobytes() == result.slider_velocity[:, leg].tobytes()
        assert curves[f"gamma32_{name}"].tobytes() == result.slider_acceleration[:, leg].tobytes()
        assert curves[f"phi10_{name}"].tobytes() == result.joint_position[:, leg, 0].tobytes()
        assert curves[f"phi21_{name}"].tobytes() == result.joint_position[:, leg, 1].tobytes()
    for k, axis in enumerate("xyz"):
        assert curves[f"M_hold_{axis}"].tobytes() == result.holding_moment[:, k].tobytes()
    assert len(figure.frames) == len(times)
    points = upu3.mechanism_points(m, result.joint_position)
    g_index = [trace.name for trace in figure.data].index("G")
    for k, frame in enumerate(figure.frames):
        g = frame.data[frame.traces.index(g_index)]
        assert (g.x[0], g.y[0], g.z[0]) == tuple(points.platform_centre[k])
        np.testing.assert_allclose(points.platform_centre[k], result.position[k], atol=1e-12)
