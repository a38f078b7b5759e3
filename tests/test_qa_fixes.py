"""The QA findings 4 to 9 of tests/test_qa_designer.py and their siblings: the entry at
fault named, in one line, without a raw NumPy warning."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from conftest import DESIGNER_TOML as DESIGNER
from conftest import one_line_error, run, write_file

import upu3
from upu3.analysis.verify import amplitude_error
from upu3.errors import MotionError, UnreachablePoseError
from upu3.kinematics.inverse import inverse_kinematics
from upu3.motion.cosine import CosineMotion
from upu3.motion.helix import HelixMotion
from upu3.motion.table import TableMotion
from upu3.motion.waypoints import WaypointMotion


def _reaches(manipulator, motion) -> bool:
    """Every leg reaches the motion at 2001 times (the inverse kinematics' reach rule)."""
    times = np.linspace(0.0, motion.duration, 2001)
    try:
        inverse_kinematics(manipulator, motion.evaluate(times).position, times)
    except UnreachablePoseError:
        return False
    return True


# ----------------------------------------------------------------- amplitude suggestion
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


# ----------------------------------------------------------------- waypoints out of reach
@pytest.mark.parametrize(
    "far", [[0.05, 0.0, 1e300], [1e300, 1e300, 1e300], [1.7e308, 1.7e308, 0.0], [0.05, 0.0, 5.0]]
)
def test_far_waypoint_is_out_of_reach_without_numpy_warning(far):
    manipulator = upu3.Manipulator(
        base_radius=0.4, platform_radius=0.15, height=0.6, cylinder_length=0.7, piston_length=0.5
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(MotionError) as caught:
            WaypointMotion([[0.0, 0.0, 0.6], far], [1.0], manipulator)
    text = str(caught.value)
    assert text.startswith("points[1] = ") and "out of reach: leg" in text
    assert "above cylinder_length = 0.7 m" in text and "gimbal" not in text


def test_short_waypoint_segment_is_named(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER)
    traj = write_file(
        tmp_path,
        "short.toml",
        '[trajectory]\nkind = "waypoints"\n'
        "points = [[0.0, 0.0, 0.6], [0.05, 0.0, 0.55], [0.0, 0.0, 0.6]]\n"
        "durations = [1.0, 1e-12]\n",
    )
    times = "0,0.5,1,1.0000000000005,1.000000000001"  # samples in the short segment
    status, out, err = run(
        capsys, "size", "--config", config, "--trajectory", traj, "--times", times
    )
    one_line_error(status, out, err)
    assert "trajectory.durations[1] = 1e-12 s is too short" in err
    assert "motion duration" not in err


# ----------------------------------------------------------------- helix
@pytest.mark.parametrize(
    "key, value, named",
    [
        ("turns", 1e300, "turns = 1e+300: too large"),
        ("rise", 1e308, "rise = 1e+308: too large"),
        ("duration", 1e-200, "duration = 1e-200 s: too short"),
    ],
)
def test_helix_overflow_names_its_entry(key, value, named):
    entries = {"center": (0.0, 0.0, 0.6), "radius": 0.05, "turns": 1, "rise": 0.0}
    entries["duration"] = 2.0
    entries[key] = value
    with pytest.raises(MotionError, match=named.replace("+", r"\+")):
        HelixMotion(**entries)


def test_helix_of_a_huge_duration_evaluates():
    helix = HelixMotion((0.0, 0.0, 0.6), 0.05, 1.0, 0.01, 1e300)
    samples = helix.evaluate(np.linspace(0.0, 1e300, 5))
    assert np.all(np.isfinite(samples.acceleration))
    # at rest at the ends, on the circle in between
    np.testing.assert_allclose(samples.position[-1], [0.05, 0.0, 0.61], atol=1e-12)
    radius = np.hypot(samples.position[:, 0], samples.position[:, 1])
    np.testing.assert_allclose(radius, 0.05, rtol=1e-12)


def test_helix_too_fast_names_duration_and_turns(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER)
    traj = write_file(
        tmp_path,
        "fast.toml",
        '[trajectory]\nkind = "helix"\ncenter = [0.0, 0.0, 0.6]\nradius = 0.05\n'
        "turns = 1e10\nduration = 2.0\n",
    )
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", traj)
    one_line_error(status, out, err)
    assert "trajectory.duration = 2.0 s is too short for trajectory.turns = 10000000000.0" in err


# ----------------------------------------------------------------- tables
@pytest.mark.parametrize("derivatives", [False, True])
def test_table_too_close_in_time_names_the_rows(capsys, tmp_path, derivatives):
    config = write_file(tmp_path, "designer.toml", DESIGNER)
    if derivatives:
        text = "t,x,y,z,vx,vy,vz,ax,ay,az\n0,0,0,0.6,0,0,0,0,0,0\n1e-300,0,0,0.61,0,0,0,0,0,0\n"
    else:
        rows = "".join(f"{k}e-300,0,0,{0.61 if k == 1 else 0.6}\n" for k in range(1, 6))
        text = "t,x,y,z\n0,0,0,0.6\n" + rows
    table = write_file(tmp_path, "tiny.csv", text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        status, out, err = run(capsys, "solve", "--config", config, "--trajectory", table)
    one_line_error(status, out, err)
    assert "tiny.csv: trajectory table" in err and "too close in time" in err
    assert "row 1 (line 2) to row 2 (line 3), 1e-300 s apart" in err


def test_table_too_fast_names_the_rows(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER)
    rows = "".join(f"{k},0,0,0.6\n" for k in range(1, 5))
    table = write_file(tmp_path, "fast.csv", "t,x,y,z\n0,0,0,0.6\n1e-9,0,0,0.61\n" + rows)
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", table)
    one_line_error(status, out, err)
    assert "the motion is too fast" in err
    assert "fast.csv: trajectory table row 1 (line 2) and row 2 (line 3), 1e-09 s apart" in err


def test_pace_text_of_each_kind():
    wp = WaypointMotion([[0, 0, 0.8], [0.01, 0, 0.8], [0, 0, 0.8]], [2.0, 0.5])
    assert wp.pace_text(0.1).startswith("trajectory.durations[0] = 2.0 s")
    assert wp.pace_text(2.2).startswith("trajectory.durations[1] = 0.5 s")
    assert wp.pace_text(2.5).startswith("trajectory.durations[1] = 0.5 s")
    table = TableMotion([0.0, 1.0, 1.5], [[0, 0, 0.8]] * 3, [[0, 0, 0]] * 3, [[0, 0, 0]] * 3)
    assert "row 2 and row 3, 0.5 s apart" in table.pace_text(1.2)
    assert "row 2 and row 3" in table.pace_text(1.5)


# ----------------------------------------------------------------- commands
def test_plot_empty_quantity_in_a_list(capsys, tmp_path):
    status, out, err = run(
        capsys, "plot", "--samples", "3", "--out", str(tmp_path / "p"), "--quantities", "force,"
    )
    one_line_error(status, out, err)
    assert "of force, power, slider, angles" in err
    assert not (tmp_path / "p").exists()


def test_solve_empty_column_still_points_to_the_header(capsys):
    status, out, err = run(capsys, "solve", "--samples", "3", "--columns", "t,")
    one_line_error(status, out, err)
    assert "as in the CSV header" in err


def test_report_motion_text_has_no_class_name():
    from upu3.app.commands.report import _motion_text

    texts = [
        _motion_text("waypoints", WaypointMotion([[0, 0, 0.8], [0.01, 0, 0.8]], [2.0])),
        _motion_text("helix", HelixMotion((0, 0, 0.8), 0.02, 1, 0.0, 2.0)),
        _motion_text(
            "table", TableMotion([0.0, 1.0], [[0, 0, 0.8]] * 2, [[0, 0, 0]] * 2, [[0, 0, 0]] * 2)
        ),
        _motion_text("vertical", CosineMotion((0, 0, 0.8), (0, 0, 0.15), 3.0)),
    ]
    for text in texts:
        assert "Motion" not in text and "(" in text
    assert texts[0] == (
        "waypoints: 1 straight segment through 2 waypoints, at rest at each (quintic law), "
        "duration 2 s"
    )
    assert "radius 0.02 m, 1 turn(s), rise 0 m" in texts[1]
    assert "2 rows (velocities and accelerations given)" in texts[2]


def test_report_page_names_the_waypoints(capsys, tmp_path):
    pytest.importorskip("plotly")
    traj = write_file(
        tmp_path,
        "wp.toml",
        '[trajectory]\nkind = "waypoints"\n'
        "points = [[0.0, 0.0, 0.8], [0.05, 0.0, 0.75]]\ndurations = [1.0]\n",
    )
    page = tmp_path / "r.html"
    status, out, err = run(
        capsys, "report", "--trajectory", traj, "--samples", "5", "-o", str(page)
    )
    assert status == 0, err
    html = page.read_text()
    assert "WaypointMotion" not in html
    assert "1 straight segment through 2 waypoints" in html
