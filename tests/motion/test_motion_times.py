"""The times of a motion: its breakpoints, its ends, and the sample times as printed."""

from __future__ import annotations

import csv
import io
import re

import numpy as np
import pytest
from conftest import run, write_file

import upu3
from upu3.app.cli import main
from upu3.motion.base import sample_times

PAPER = upu3.Manipulator.paper()
END_TOLERANCE = 1e-9  # s: a time this close to an end of a motion is that end
POINTS = [[0.0, 0.0, 0.8], [0.05, 0.0, 0.78], [0.05, 0.05, 0.8], [0.0, 0.0, 0.82]]
WAYPOINTS = f"""[trajectory]
kind = "waypoints"
points = {POINTS}
durations = [0.7, 0.6, 0.9]
"""


def _times(out: str) -> list[str]:
    """The t column of a solve CSV, as printed."""
    rows = list(csv.reader(io.StringIO(out)))
    return [row[rows[0].index("t")] for row in rows[1:]]


def test_waypoint_breakpoints_are_the_sums_as_written():
    """0.7 + 0.6 + 0.9 ended at 2.1999999999999997 s (a running float sum)."""
    motion = upu3.WaypointMotion(POINTS, [0.7, 0.6, 0.9])
    assert motion.knots.tolist() == [0.0, 0.7, 1.3, 2.2]
    assert motion.duration == 2.2
    assert upu3.WaypointMotion(POINTS, [0.1] * 3).knots.tolist() == [0.0, 0.1, 0.2, 0.3]
    third = 1.0 / 3.0  # no decimals to round to: the exact sum, correctly rounded
    assert upu3.WaypointMotion(POINTS, [third] * 3).knots[-1] == 1.0
    # At each breakpoint G is at its point, at rest.
    s = motion.evaluate([0.0, 0.7, 1.3, 2.2])
    np.testing.assert_allclose(s.position, POINTS, rtol=0, atol=1e-15)
    np.testing.assert_allclose(s.velocity, 0.0, atol=1e-12)


def test_waypoint_times_as_written_are_accepted_and_printed_so(capsys, tmp_path):
    path = write_file(tmp_path, "wp.toml", WAYPOINTS)
    status, out, err = run(capsys, "solve", "--trajectory", path, "--times", "0,0.7,1.3,2.2")
    assert status == 0, err
    assert _times(out) == ["0.0", "0.7", "1.3", "2.2"]
    status, out, err = run(capsys, "solve", "--trajectory", path, "--samples", "5")
    assert status == 0, err
    assert _times(out) == ["0.0", "0.55", "1.1", "1.65", "2.2"]


def test_uniform_sample_times_print_as_short_decimals_where_they_are():
    times = sample_times(3.0, samples=31)
    assert [repr(t) for t in times.tolist()] == [repr(k / 10) for k in range(31)]
    assert times[3] == 0.3  # not 3 * 0.1 = 0.30000000000000004
    odd = sample_times(1.0, samples=4)  # 1/3 is no short decimal: left as it is
    assert odd.tolist() == np.linspace(0.0, 1.0, 4).tolist()


MOTIONS = {
    "cosine": lambda: upu3.paper_motion("combined", PAPER, duration=2.5),
    "waypoints": lambda: upu3.WaypointMotion(POINTS, [0.7, 0.6, 0.9]),
    "helix": lambda: upu3.HelixMotion(
        center=(0.0, 0.0, 0.8), radius=0.03, turns=1.0, rise=0.0, duration=2.1
    ),  # fmt: skip
}


@pytest.mark.parametrize("kind", MOTIONS)
def test_a_time_within_a_nanosecond_of_an_end_is_that_end(kind):
    motion = MOTIONS[kind]()
    end = motion.duration
    times = [-0.5 * END_TOLERANCE, 0.5 * end, end + 0.5 * END_TOLERANCE]
    result = upu3.solve_motion(PAPER, motion, times, reactions=False)
    assert result.time.tolist() == [0.0, 0.5 * end, end]
    expected = upu3.solve_motion(PAPER, motion, [0.0, 0.5 * end, end], reactions=False)
    np.testing.assert_array_equal(result.force, expected.force)
    for beyond in (end + 3 * END_TOLERANCE, -3 * END_TOLERANCE):
        with pytest.raises(upu3.MotionError, match="is outside the motion"):
            upu3.solve_motion(PAPER, motion, [0.0, beyond] if beyond > 0 else [beyond, 0.1])


def test_a_short_motion_keeps_its_own_ends():
    """The tolerance is relative for a motion shorter than 1 s: of a 1 us motion,
    1 us + 0.5 ns is outside."""
    motion = upu3.paper_motion("vertical", PAPER, duration=1e-6)
    with pytest.raises(upu3.MotionError, match="is outside the motion"):
        sample_times(motion.duration, [0.0, 1e-6 + 5e-10])
    assert sample_times(motion.duration, [0.0, 1e-6 * (1 + 1e-10)]).tolist() == [0.0, 1e-6]


def test_times_of_the_command_line_within_a_nanosecond_of_the_end(capsys):
    status, out, err = run(capsys, "solve", "--case", "vertical", "--times", "0,1.5,3.0000000004")
    assert status == 0, err
    assert _times(out) == ["0.0", "1.5", "3.0"]


# --- sample times outside the motion ------------------------------------------------------


@pytest.mark.parametrize("bad", [5.0, -0.5, 3.0 + 1e-9])
def test_solve_motion_refuses_times_outside_the_motion(bad):
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("vertical", m)
    expected = f"t = {bad!r} s is outside the motion, 0 <= t <= duration = 3.0 s"
    with pytest.raises(upu3.MotionError, match=re.escape(expected)):
        upu3.solve_motion(m, motion, [0.0, bad])
    with pytest.raises(upu3.MotionError, match=re.escape(expected)):
        upu3.solve_motion(m, motion, np.array([bad]), method="lagrange", reactions=False)


def test_solve_motion_takes_both_ends_of_the_motion():
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("vertical", m), [0.0, 3.0])
    assert result.time.tolist() == [0.0, 3.0]


def test_the_command_line_refuses_the_same_times(capsys):
    assert main(["solve", "--times", "0,5"]) == 2
    err = capsys.readouterr().err
    assert "--times: t = 5.0 s is outside the motion, 0 <= t <= duration = 3.0 s" in err


def test_solve_motion_refuses_decreasing_times_as_the_command_line_does():
    m = upu3.Manipulator.paper()
    with pytest.raises(upu3.MotionError, match="times must increase, but 1.0 is followed by 0.0"):
        upu3.solve_motion(m, upu3.paper_motion("vertical", m), [1, 0])
