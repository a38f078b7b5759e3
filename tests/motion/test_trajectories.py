"""Trajectories (issue 12, item 1): waypoints, helix and tables beside eq. (4).

Every kind's velocity and acceleration are checked against central differences of its
own positions and velocities; the waypoint law against the static forces of the
Newton-Euler free bodies of tests/physics.py; the helix against its geometry worked by
hand; tables against the cosine motion they sample.
"""

from __future__ import annotations

import json
import math
import re
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from physics import across_ends, free_body_forces, static_forces

import upu3
from upu3.errors import MotionError
from upu3.motion.helix import HelixMotion
from upu3.motion.quintic import quintic
from upu3.motion.table import TableMotion, parse_table, read_table
from upu3.motion.trajectory import read_trajectory_file
from upu3.motion.waypoints import WaypointMotion

PAPER = upu3.Manipulator.paper()
# The how-to page of the trajectories: its examples load, its measured errors are measured.
PAGE = (Path(__file__).resolve().parents[2] / "docs" / "how-to" / "trajectories.md").read_text()

WAYPOINTS = {
    "kind": "waypoints",
    "points": [[0.0, 0.0, 0.8], [0.05, 0.0, 0.75], [0.05, 0.06, 0.85], [0.0, 0.0, 0.8]],
    "durations": [1.0, 0.8, 1.2],
}
HELIX = {
    "kind": "helix",
    "center": [0.01, -0.02, 0.78],
    "radius": 0.05,
    "turns": 1.25,
    "rise": 0.06,
    "duration": 2.5,
}


def _forces(motion, times, manipulator=PAPER):
    s = motion.evaluate(times)
    return upu3.inverse_dynamics(
        manipulator, s.position, s.velocity, s.acceleration, reactions=False
    ).force


def _cosine_table(case="combined", rows=301, derivatives=True):
    motion = upu3.paper_motion(case, PAPER)
    s = motion.evaluate(np.linspace(0.0, motion.duration, rows))
    if derivatives:
        return motion, upu3.TableMotion(s.time, s.position, s.velocity, s.acceleration)
    return motion, upu3.TableMotion(s.time, s.position)


def _motions():
    cosine, exact = _cosine_table()
    _, positions = _cosine_table(derivatives=False)
    return {
        "cosine": upu3.trajectory_from_mapping(
            {"kind": "cosine", "amplitude": [0.05, -0.04, 0.1], "duration": 2.0}, PAPER
        ),
        "waypoints": upu3.trajectory_from_mapping(WAYPOINTS, PAPER),
        "helix": upu3.trajectory_from_mapping(HELIX, PAPER),
        "table, derivatives given": exact,
        "table, positions only": positions,
    }


# Step of the central differences, s. Their truncation error is h^2/6 times the next
# derivative (at most ~1e2 m/s^4 here: the quintic's 360 Delta / d^4 on the shortest
# waypoint segment, so ~2e-9), their round-off about 1e-16 m / h = 1e-11 m/s: 1e-7 of
# the largest derivative (0.03 to 0.5) bounds both with a margin.
STEP = 1e-5


@pytest.mark.parametrize("name", list(_motions()))
def test_derivatives_agree_with_central_differences(name):
    motion = _motions()[name]
    rng = np.random.default_rng(12)
    times = np.sort(rng.uniform(2 * STEP, motion.duration - 2 * STEP, 40))
    if hasattr(motion, "knots") or hasattr(motion, "default_times"):
        # Away from the rows and waypoints, where the third derivative jumps (the
        # pieces are joined with continuous acceleration only).
        joints = getattr(motion, "knots", None)
        joints = motion.time if joints is None else joints
        times = times[np.min(np.abs(times[:, None] - joints[None, :]), axis=1) > 2 * STEP]
    now = motion.evaluate(times)
    ahead, behind = across_ends(motion, times + STEP), across_ends(motion, times - STEP)
    velocity = (ahead.position - behind.position) / (2 * STEP)
    acceleration = (ahead.velocity - behind.velocity) / (2 * STEP)
    scale_v = max(np.abs(now.velocity).max(), 1e-3)
    scale_a = max(np.abs(now.acceleration).max(), 1e-3)
    np.testing.assert_allclose(now.velocity, velocity, rtol=0, atol=1e-7 * scale_v)
    np.testing.assert_allclose(now.acceleration, acceleration, rtol=0, atol=1e-7 * scale_a)


def test_quintic_law_by_hand():
    s, ds, dds = quintic(np.array([0.0, 0.25, 0.5, 1.0]))
    np.testing.assert_allclose(s, [0.0, 10 / 64 - 15 / 256 + 6 / 1024, 0.5, 1.0], atol=1e-15)
    np.testing.assert_allclose(ds, [0.0, 30 * 0.0625 * 0.5625, 1.875, 0.0], atol=1e-15)
    np.testing.assert_allclose(dds, [0.0, 60 * 0.25 * 0.75 * 0.5, 0.0, 0.0], atol=1e-14)


def test_waypoints_are_at_rest_with_the_static_forces():
    motion = upu3.trajectory_from_mapping(WAYPOINTS, PAPER)
    np.testing.assert_allclose(motion.knots, [0.0, 1.0, 1.8, 3.0])
    s = motion.evaluate(motion.knots)
    np.testing.assert_array_equal(s.position, np.array(WAYPOINTS["points"]))
    assert np.all(s.velocity == 0.0) and np.all(s.acceleration == 0.0)
    forces = _forces(motion, motion.knots)
    for k, pose in enumerate(WAYPOINTS["points"]):
        expected, _ = static_forces(PAPER, np.array([pose]))
        np.testing.assert_allclose(forces[k], expected, rtol=0, atol=1e-9)
    # Half-way along a segment, G is half-way between its ends (s(1/2) = 1/2).
    middle = motion.evaluate([0.5, 1.4]).position
    np.testing.assert_allclose(middle[0], [0.025, 0.0, 0.775], atol=1e-15)
    np.testing.assert_allclose(middle[1], [0.05, 0.03, 0.8], atol=1e-15)


@pytest.mark.parametrize("table", [WAYPOINTS, HELIX])
def test_forces_agree_with_the_newton_euler_free_bodies(table):
    """An independent method (tests/physics.py: free bodies, momentum rates by finite
    differences of step 1e-3 s, fourth order) along the new motions."""
    motion = upu3.trajectory_from_mapping(table, PAPER)
    times = np.linspace(0.05, motion.duration - 0.05, 9)
    expected, _ = free_body_forces(PAPER, motion, times)
    np.testing.assert_allclose(_forces(motion, times), expected, rtol=0, atol=1e-6)


def test_helix_geometry_by_hand():
    motion = upu3.trajectory_from_mapping(HELIX, PAPER)
    T, R = 2.5, 0.05
    t = np.linspace(0.0, T, 51)
    s = motion.evaluate(t)
    centre = np.array(HELIX["center"])
    radial = s.position[:, :2] - centre[:2]
    np.testing.assert_allclose(np.hypot(radial[:, 0], radial[:, 1]), R, rtol=1e-14)
    law = 10 * (t / T) ** 3 - 15 * (t / T) ** 4 + 6 * (t / T) ** 5
    np.testing.assert_allclose(s.position[:, 2] - centre[2], 0.06 * law, atol=1e-15)
    np.testing.assert_allclose(s.position[0], centre + [R, 0, 0], atol=1e-15)
    # 1.25 turns end a quarter turn on: at +y0 from the centre, risen by 0.06 m.
    np.testing.assert_allclose(s.position[-1], centre + [0.0, R, 0.06], atol=1e-15)
    assert np.all(s.velocity[[0, -1]] == 0) and np.all(s.acceleration[[0, -1]] == 0)
    # The velocity is tangent to the circle; at mid-time the speed about the axis is
    # R dtheta/dt = R 2 pi turns (15/8) / T and the law's acceleration vanishes.
    np.testing.assert_allclose(np.sum(radial * s.velocity[:, :2], 1), 0.0, atol=1e-15)
    mid = motion.evaluate([T / 2])
    speed = R * 2 * math.pi * 1.25 * 1.875 / T
    np.testing.assert_allclose(np.hypot(*mid.velocity[0, :2]), speed, rtol=1e-14)
    np.testing.assert_allclose(mid.velocity[0, 2], 0.06 * 1.875 / T, rtol=1e-14)
    # There the acceleration is centripetal: speed^2 / R towards the axis.
    inward = -(mid.position[0, :2] - centre[:2]) / R
    np.testing.assert_allclose(mid.acceleration[0, :2], speed**2 / R * inward, rtol=1e-12)


def test_a_circle_stays_level():
    circle = upu3.HelixMotion(center=(0.0, 0.0, 0.8), radius=0.04, turns=1, rise=0, duration=2)
    s = circle.evaluate(np.linspace(0, 2, 21))
    assert np.all(s.position[:, 2] == 0.8) and np.all(s.velocity[:, 2] == 0)
    np.testing.assert_allclose(s.position[-1], [0.04, 0.0, 0.8], atol=1e-15)


def test_table_with_exact_derivatives_reproduces_the_cosine_forces():
    cosine, table = _cosine_table()
    rows = table.default_times()
    np.testing.assert_allclose(_forces(table, rows), _forces(cosine, rows), rtol=0, atol=1e-9)
    # Between the rows, the quintic Hermite interpolant of position, velocity and
    # acceleration: its acceleration error is O(h^4) with h = 0.01 s.
    middles = (rows[1:] + rows[:-1]) / 2
    np.testing.assert_allclose(_forces(table, middles), _forces(cosine, middles), rtol=0, atol=1e-7)


def _csv(times, *arrays, header="t,x,y,z", digits=None):
    columns = np.column_stack([times, *arrays])
    form = (lambda v: repr(float(v))) if digits is None else (lambda v: f"{v:.{digits}g}")
    return header + "\n" + "".join(",".join(form(v) for v in row) + "\n" for row in columns)


def test_positions_only_table_error_is_the_documented_one():
    """The errors stated in docs/how-to/trajectories.md and in upu3.motion.table, measured here: the
    paper's combined motion at 301 rows, positions only."""
    cosine = upu3.paper_motion("combined", PAPER)
    rows = np.linspace(0.0, 3.0, 301)
    exact = cosine.evaluate(rows)
    reference = _forces(cosine, rows)
    peak = np.abs(reference).max()

    def errors(table):
        s = table.evaluate(rows)
        return (
            np.abs(s.velocity - exact.velocity).max(),
            np.abs(s.acceleration - exact.acceleration).max(),
            np.abs(_forces(table, rows) - reference).max(),
        )

    velocity, acceleration, force = errors(parse_table(_csv(rows, exact.position)))
    assert velocity < 4e-12 and acceleration < 2e-9 and force < 1.4e-8  # 2.1e-12, 9.9e-10, 6.8e-9
    assert force / peak < 3.2e-10  # 1.6e-10
    ten = errors(parse_table(_csv(rows, exact.position, digits=10)))[2]
    six = errors(parse_table(_csv(rows, exact.position, digits=6)))[2]
    assert 3e-5 < ten < 2e-4  # 9.0e-5 N
    assert 0.2 < six < 1.0  # 0.56 N
    # The natural smoothing spline, rejected in the docs for its zero end accelerations.
    from scipy.interpolate import make_smoothing_spline

    splines = [make_smoothing_spline(rows, exact.position[:, j]) for j in range(3)]
    smooth = np.stack([q.derivative(2)(rows) for q in splines], 1)
    assert np.abs(smooth[0]).max() < 1e-6 < np.abs(exact.acceleration[0]).max()
    docs = upu3.motion.table.__doc__ + PAGE
    for number in ("2.1e-12", "9.9e-10", "6.8e-9", "9.0e-5", "0.56 N", "1.1 N"):
        assert docs.count(number) >= 2, number


def test_table_from_csv_with_derivatives_uses_them_as_they_are(tmp_path):
    cosine = upu3.paper_motion("horizontal", PAPER)
    rows = np.linspace(0.0, 3.0, 31)
    s = cosine.evaluate(rows)
    path = tmp_path / "motion.csv"
    header = "t,x,y,z,vx,vy,vz,ax,ay,az"
    path.write_text(_csv(rows, s.position, s.velocity, s.acceleration, header=header))
    table = upu3.load_trajectory(path)
    assert isinstance(table, upu3.TableMotion) and table.derivatives_given
    back = table.evaluate(rows)
    for name in ("position", "velocity", "acceleration"):
        np.testing.assert_array_equal(getattr(back, name), getattr(s, name))
    assert table.to_dict() == {"kind": "table", "file": str(path)}
    # Columns in another order are read by name.
    path.write_text(_csv(rows, s.position[:, ::-1], header="t,z,y,x"))
    np.testing.assert_array_equal(upu3.load_trajectory(path).position, s.position)


@pytest.mark.parametrize("name", list(_motions()))
def test_to_dict_gives_back_the_trajectory(name):
    motion = _motions()[name]
    table = json.loads(json.dumps(motion.to_dict()))
    again = upu3.trajectory_from_mapping(table, PAPER)
    times = np.linspace(0.0, motion.duration, 17)
    a, b = motion.evaluate(times), again.evaluate(times)
    for field in ("position", "velocity", "acceleration"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field))


def test_motions_compare_and_show_by_value():
    a, b = (upu3.trajectory_from_mapping(WAYPOINTS, PAPER) for _ in range(2))
    assert a == b and a != upu3.trajectory_from_mapping(dict(WAYPOINTS, durations=[1, 1, 1]))
    assert repr(a).startswith("WaypointMotion(points=[[0.0, 0.0, 0.8], [0.05")
    _, table = _cosine_table(rows=11)
    assert repr(table) == "TableMotion(11 rows over 3.0 s, derivatives given)"


def test_cosine_kind_is_eq_4():
    motion = upu3.trajectory_from_mapping({"kind": "cosine", "case": "horizontal"}, PAPER)
    assert motion == upu3.paper_motion("horizontal", PAPER)


def test_a_model_file_may_hold_a_trajectory(tmp_path):
    path = tmp_path / "both.toml"
    path.write_text(
        "[geometry]\nheight = 0.75\n\n[trajectory]\n"
        'kind = "helix"\ncenter = [0, 0, 0.75]\nradius = 0.03\nturns = 1\nduration = 2\n'
    )
    m = upu3.Manipulator.from_toml(path)
    assert m.height == 0.75
    motion, sections = read_trajectory_file(path, m)
    assert sections == ["geometry"] and motion.rise == 0.0
    assert upu3.load_trajectory(path, m) == motion
    path.write_text("[geometry]\nheight = 0.75\n[trajectroy]\nkind = 'helix'\n")
    with pytest.raises(upu3.ConfigError, match=r"\[trajectroy\]; did you mean 'trajectory'"):
        upu3.Manipulator.from_toml(path)


def test_the_pages_trajectory_examples_load(tmp_path):
    blocks = re.findall(r"```toml title=\"[^\"]+\"\n(\[trajectory\].*?)```", PAGE, flags=re.S)
    kinds = set()
    (tmp_path / "motion.csv").write_text(_csv(*_table_columns()))
    for text in blocks:
        table = tomllib.loads(text)["trajectory"]
        motion = upu3.trajectory_from_mapping(table, PAPER, "trajectories.md", tmp_path)
        _forces(motion, np.linspace(0.0, motion.duration, 11))  # reachable, solvable
        kinds.add(table["kind"])
    assert kinds == {"cosine", "waypoints", "helix", "table"}


def _table_columns():
    s = upu3.paper_motion("vertical", PAPER).evaluate(np.linspace(0, 3, 31))
    return s.time, s.position


# --- bad input: one line naming the entry ---------------------------------------------


def _error(table, manipulator=PAPER):
    with pytest.raises(upu3.MotionError) as caught:
        upu3.trajectory_from_mapping(table, manipulator, "f.toml")
    message = str(caught.value)
    assert "\n" not in message and "np." not in message
    return message


@pytest.mark.parametrize(
    ("value", "shown"), [(0, "0"), (-1.5, "-1.5"), (math.nan, "nan"), (math.inf, "inf")]
)
def test_bad_duration_is_named(value, shown):
    table = dict(WAYPOINTS, durations=[1.0, value, 1.0])
    assert _error(table) == (
        f"f.toml: trajectory.durations[1] = {shown}: must be a finite number > 0 s"
    )
    assert _error(dict(HELIX, duration=value)).startswith(f"f.toml: trajectory.duration = {shown}")


def test_waypoint_out_of_reach_names_point_and_leg():
    points = [[0.0, 0.0, 0.8], [0.05, 0.0, 0.75], [0.5, -0.8, 1.0]]
    message = _error({"kind": "waypoints", "points": points, "durations": [1, 1]})
    assert message.startswith(
        "f.toml: trajectory.points[2] = [0.5, -0.8, 1.0]: out of reach: leg B cannot reach it"
    ), message
    assert "above cylinder_length = 1.0 m" in message


@pytest.mark.parametrize(
    ("table", "expected"),
    [
        ({"kind": "helx"}, "trajectory.kind = 'helx': unknown; did you mean 'helix'?"),
        ({"kind": [1]}, "trajectory.kind = [1]: unknown; known: cosine, waypoints"),
        ({"kind": "cosine", "case": [3]}, "trajectory.case = [3]: unknown; known: vertical"),
        ({"kind": "table", "t": 5, "x": [], "y": [], "z": []}, "trajectory.t = 5: expected a"),
        (dict(HELIX, **{"bad key": 1}), "unknown key 'trajectory.bad key' for kind = 'helix'"),
        ({"kind": "table", "t": [0, 1], "x": [0, 1], "y": [0], "z": [0, 1]}, "y = [0]: expec"),
        ({}, "trajectory.kind: missing; one of cosine, waypoints, helix, table"),
        (dict(HELIX, centre=[0, 0, 0]), "'trajectory.centre' for kind = 'helix'; did you mean"),
        (dict(WAYPOINTS, radius=1), "radius is a key of kind = 'helix'"),
        ({"kind": "helix", "radius": 1}, "trajectory.center: missing (kind = 'helix' needs"),
        (dict(WAYPOINTS, points=[[0, 0, 0.8]]), "expected a list of at least 2 points"),
        (dict(WAYPOINTS, points=[[0, 0, 0.8], [0, 0]]), "trajectory.points[1] = [0, 0]: expe"),
        (dict(WAYPOINTS, points=[[0, 0, 0.8], [0, "a", 0.7]]), "points[1][1] = 'a': expected"),
        (dict(WAYPOINTS, points=[[0, 0, 0.8], [0, True, 0.7]]), "points[1][1] = True: expect"),
        (dict(WAYPOINTS, durations=[1, 1]), "expected 3 duration(s) in s, one per segment"),
        (dict(HELIX, center=[0, 0]), "trajectory.center = [0, 0]: expected 3 numbers"),
        (dict(HELIX, radius=0), "trajectory.radius = 0: must be > 0 m"),
        (dict(HELIX, turns="two"), "trajectory.turns = 'two': expected a number"),
        ({"kind": "cosine"}, "trajectory.case, amplitude: give one of them"),
        ({"kind": "cosine", "case": "vertcal"}, "case = 'vertcal': unknown; did you mean 'vert"),
        ({"kind": "cosine", "amplitude": [1, 2]}, "trajectory.amplitude = [1, 2]: expected 3"),
        ({"kind": "table"}, "trajectory.file: give a CSV file"),
        ({"kind": "table", "t": [0, 1], "x": [0, 1]}, "trajectory.y: missing"),
        ({"kind": "table", "file": 3}, "trajectory.file = 3: expected the name of a CSV file"),
        ({"kind": "table", "file": "a\0.csv"}, "trajectory.file = 'a\\x00.csv': expected the"),
        ({"kind": "table", "file": "nowhere.csv"}, "trajectory.file 'nowhere.csv': no such file"),
    ],
)
def test_bad_trajectory_tables_are_named(table, expected):
    message = _error(table)
    assert message.startswith("f.toml: ") and expected in message, message


def _rows_text(times):
    return "t,x,y,z\n" + "".join(f"{t!r},0.0,0.0,0.8\n" for t in times)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (
            _rows_text([0, 0.01, 0.02, 0.03, 0.04, 0.06, 0.05, 0.07]),
            "m.csv: trajectory table row 7 (line 8): t = 0.05 s after 0.06 s: times must increase",
        ),
        (_rows_text([0, 0.1, 0.1, 0.2, 0.3, 0.4]), "row 3 (line 4): t = 0.1 s after 0.1 s"),
        (_rows_text([0.5, 1, 2, 3, 4, 5]), "row 1 (line 2): t = 0.5 s: the first row must be"),
        (_rows_text([0, 1, 2]), "3 row(s), expected at least 6 to differentiate"),
        ("t,x,y\n0,0,0\n", "line 1: missing column(s) z"),
        ("t,x,y,z,vx,vy,vz\n0,0,0,0.8,0,0,0\n", "missing column(s) ax, ay, az"),
        ("t,x,y,z,vx_\n0,0,0,0.8,1\n", "line 1: unknown column 'vx_'; did you mean 'vx'?"),
        ("T,x,y,z\n0,0,0,0.8\n", "line 1: unknown column 'T'; did you mean 't'?"),
        ("t,x,y,Zpos\n0,0,0,0.8\n", "missing column(s) z (header 't,x,y,Zpos'"),
        ("t,x,y,z,x\n0,0,0,0.8,0\n", "line 1: column x appears twice"),
        ("t,x,y,z\n0,0,0,nan\n", "line 2, column z: 'nan' is not finite"),
        ("t,x,y,z\n0,0,zero,0.8\n", "line 2, column y: 'zero' is not a number"),
        ("t,x,y,z\n0,0,0\n", "line 2: 3 values for 4 columns"),
        ("t,x,y,z\n", "no data rows after the header"),
        ("", "empty, expected a header t,x,y,z"),
    ],
)
def test_bad_csv_tables_are_named(text, expected):
    with pytest.raises(upu3.MotionError) as caught:
        parse_table(text, "m.csv")
    message = str(caught.value)
    assert message.startswith("m.csv: ") and expected in message, message
    assert "\n" not in message


def test_two_rows_with_derivatives_are_a_quintic_between_them():
    """From rest at 0 to rest 0.1 m lower at t = 1 s: the quintic Hermite piece is the
    rest-to-rest law itself, s(t) = 10 t^3 - 15 t^4 + 6 t^5."""
    rest = [[0.0, 0.0, 0.0]] * 2
    table = upu3.TableMotion([0.0, 1.0], [[0.0, 0.0, 0.8], [0.0, 0.0, 0.9]], rest, rest)
    t = np.linspace(0.0, 1.0, 9)
    s, ds, dds = quintic(t)
    got = table.evaluate(t)
    np.testing.assert_allclose(got.position[:, 2], 0.8 + 0.1 * s, rtol=0, atol=1e-15)
    np.testing.assert_allclose(got.velocity[:, 2], 0.1 * ds, rtol=0, atol=1e-14)
    np.testing.assert_allclose(got.acceleration[:, 2], 0.1 * dds, rtol=0, atol=1e-13)


def test_bad_table_arrays_are_named():
    with pytest.raises(upu3.MotionError, match=r"^trajectory table row 2: position\[1\] = inf"):
        upu3.TableMotion(
            [0.0, 1.0], [[0, 0, 0.8], [0, math.inf, 0.8]], [[0] * 3] * 2, [[0] * 3] * 2
        )
    with pytest.raises(upu3.MotionError, match="both velocity and acceleration"):
        upu3.TableMotion([0.0, 1.0], [[0, 0, 0.8]] * 2, velocity=[[0] * 3] * 2)
    with pytest.raises(upu3.MotionError, match=r"position: expected shape \(2, 3\)"):
        upu3.TableMotion([0.0, 1.0], [[0, 0, 0.8]] * 3)


def test_trajectory_file_errors(tmp_path):
    alone = tmp_path / "model.toml"
    alone.write_text("[geometry]\nheight = 0.8\n")
    with pytest.raises(upu3.MotionError, match=r"model.toml: no \[trajectory\] table"):
        upu3.load_trajectory(alone)
    broken = tmp_path / "broken.toml"
    broken.write_text("[trajectory\n")
    with pytest.raises(upu3.MotionError, match="broken.toml: invalid TOML"):
        upu3.load_trajectory(broken)
    typo = tmp_path / "typo.toml"
    typo.write_text('[geometri]\n[trajectory]\nkind = "cosine"\ncase = "vertical"\n')
    with pytest.raises(upu3.ConfigError, match=r"unknown section \[geometri\]; did you mean"):
        upu3.load_trajectory(typo)
    with pytest.raises(upu3.MotionError, match="no such file"):
        upu3.load_trajectory(tmp_path / "missing.csv")
    relative = tmp_path / "rel.toml"
    relative.write_text('[trajectory]\nkind = "table"\nfile = "motion.csv"\n')
    (tmp_path / "motion.csv").write_text(_csv(*_table_columns()))
    assert upu3.load_trajectory(relative).duration == 3.0
    assert read_table(tmp_path / "motion.csv").lines[:2] == (2, 3)


_values = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-(10**400), max_value=10**400),
        st.floats(allow_nan=True, allow_infinity=True),
        st.floats(min_value=-1.0, max_value=2.0),
        st.text(max_size=8),
        st.sampled_from(["cosine", "waypoints", "helix", "table", "vertical"]),
    ),
    lambda children: (
        st.lists(children, max_size=5) | st.dictionaries(st.text(max_size=4), children, max_size=2)
    ),
    max_leaves=16,
)
_keys = st.sampled_from(
    [
        "kind",
        "case",
        "amplitude",
        "start",
        "duration",
        "points",
        "durations",
        "center",
        "radius",
        "turns",
        "rise",
        "t",
        "x",
        "y",
        "z",
        "vx",
        "ax",
        "file",
        "other",
    ]
)


@pytest.mark.slow  # fuzzing: 300 examples
@settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    st.sampled_from(["cosine", "waypoints", "helix", "table", "other"]),
    st.dictionaries(_keys, _values, max_size=5),
)
def test_any_trajectory_table_gives_a_motion_or_one_clean_line(kind, table):
    table = {"kind": kind, **table}
    try:
        motion = upu3.trajectory_from_mapping(table, PAPER, "f.toml")
    except upu3.Upu3Error as error:
        message = str(error)
        assert message.startswith("f.toml") and "\n" not in message and "np." not in message
    else:
        assert motion.duration > 0 and json.dumps(motion.to_dict())


def test_extra_columns_of_a_trajectory_table_are_ignored_with_one_warning_naming_them():
    """#18 item 12: a comment column (or any column a trajectory does not use) is ignored,
    named once; the motion is that of the table without it."""
    times = [0.0, 0.2, 0.4, 0.6, 0.8, 1.0]
    plain = "t,x,y,z\n" + "".join(f"{t!r},0.0,0.01,{0.8 + t / 10}\n" for t in times)
    wide = "t,x,comment,y,z,speed\n" + "".join(
        f'{t!r},0.0,"row {k}, by hand",0.01,{0.8 + t / 10},9\n' for k, t in enumerate(times)
    )
    with pytest.warns(upu3.errors.IgnoredColumnsWarning) as record:
        table = parse_table(wide, "m.csv")
    assert len(record) == 1
    message = str(record[0].message)
    assert message.startswith("m.csv: 2 columns ignored ('comment', 'speed')"), message
    reference = parse_table(plain, "m.csv")
    samples = np.linspace(0.0, 1.0, 11)
    mine, theirs = table.evaluate(samples), reference.evaluate(samples)
    for name in ("position", "velocity", "acceleration"):
        np.testing.assert_array_equal(getattr(mine, name), getattr(theirs, name))


# --- entries out of reach or too large, named; the pace of each kind ----------------------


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


def test_pace_text_of_each_kind():
    wp = WaypointMotion([[0, 0, 0.8], [0.01, 0, 0.8], [0, 0, 0.8]], [2.0, 0.5])
    assert wp.pace_text(0.1).startswith("trajectory.durations[0] = 2.0 s")
    assert wp.pace_text(2.2).startswith("trajectory.durations[1] = 0.5 s")
    assert wp.pace_text(2.5).startswith("trajectory.durations[1] = 0.5 s")
    table = TableMotion([0.0, 1.0, 1.5], [[0, 0, 0.8]] * 3, [[0, 0, 0]] * 3, [[0, 0, 0]] * 3)
    assert "row 2 and row 3, 0.5 s apart" in table.pace_text(1.2)
    assert "row 2 and row 3" in table.pace_text(1.5)
