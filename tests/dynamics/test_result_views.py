"""Results as a researcher uses them: a short repr, DataFrames with the CLI's columns,
slices, a summary that knows its manipulator (issue 25, items 1-3)."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
from conftest import run

import upu3
from upu3.views import MAX_REPR

pd = pytest.importorskip("pandas")


@pytest.fixture(scope="module")
def manipulator():
    return upu3.Manipulator.paper()


@pytest.fixture(scope="module")
def solved(manipulator):
    motion = upu3.paper_motion("combined", manipulator)
    times = np.linspace(0.0, 3.0, 301)
    return upu3.solve_motion(manipulator, motion, times, engine="reference")


def _simulation(n: int) -> upu3.SimulationResult:
    """A SimulationResult of n samples (its fields filled with distinct numbers)."""
    time = np.linspace(0.0, 1.0, n)
    column = np.arange(3 * n, dtype=float).reshape(n, 3)
    return upu3.SimulationResult(
        time=time, position=column, velocity=column + 1, rotation=time * 2,
        rotation_rate=time * 3, slider_position=column + 2, slider_velocity=column + 3,
        force=column + 4, free_axis=np.array([0.0, 0.0, 1.0]), applied_moment=time,
    )  # fmt: skip


def _results(manipulator, solved):
    motion = upu3.paper_motion("combined", manipulator)
    samples = motion.evaluate(np.linspace(0.0, 3.0, 1000))
    return {
        "InverseDynamicsResult": solved,
        "JointReactions": solved.reactions,
        "SimulationResult": _simulation(5000),
        "MotionSamples": samples,
        "Configuration": upu3.inverse_kinematics(manipulator, samples.position),
        "KinematicJacobian": upu3.kinematic_jacobian(manipulator, samples.position),
        "Sizing": solved.summary(),
        "ActuatorSizing": solved.summary().A,
        "Workspace": upu3.workspace(manipulator, resolution=6),
    }


def test_every_result_prints_in_a_few_lines_whatever_its_size(manipulator, solved):
    for name, item in _results(manipulator, solved).items():
        text = repr(item)
        assert len(text) <= MAX_REPR, name
        assert text.startswith(name), text
        assert "array(" not in text, name  # no values of an array
        assert item._repr_html_().startswith("<div><strong>" + name), name


def test_the_solve_repr_says_what_it_is(solved):
    text = repr(solved)
    assert "301 samples" in text and "'recursive'" in text and "t 0 .. 3 s" in text
    peak_line = next(line for line in text.splitlines() if "peak |f| N" in line)
    peaks = [float(word) for word in peak_line.split()[-3:]]
    np.testing.assert_allclose(peaks, np.max(np.abs(solved.force), axis=0), rtol=1e-5)
    assert "<table>" in solved._repr_html_()


def test_the_frame_has_the_columns_upu3_solve_writes(capsys, manipulator):
    status, out, _ = run(capsys, "solve", "--case", "combined", "--engine", "reference")
    assert status == 0
    rows = list(csv.reader(io.StringIO(out)))
    table = np.array(rows[1:], dtype=float)
    motion = upu3.paper_motion("combined", manipulator)
    result = upu3.solve_motion(manipulator, motion, table[:, 0], engine="reference")
    frame = result.to_frame()
    assert list(frame.columns) == rows[0]
    np.testing.assert_array_equal(frame.to_numpy(), table)
    assert frame.attrs["units"]["f_A"] == "N" and frame.attrs["units"]["t"] == "s"
    assert list(result.to_dict()) == rows[0]


def test_a_result_without_reactions_has_no_reaction_columns(manipulator):
    motion = upu3.paper_motion("vertical", manipulator)
    result = upu3.solve_motion(manipulator, motion, [0.0, 1.0], reactions=False,
                               engine="reference")  # fmt: skip
    assert "M_yaw" not in result.to_dict() and "f_C" in result.to_dict()


def test_a_slice_is_the_solve_of_those_samples(manipulator, solved):
    motion = upu3.paper_motion("combined", manipulator)
    part = solved[10:20]
    alone = upu3.solve_motion(manipulator, motion, solved.time[10:20], engine="reference")
    assert len(part) == 10 and part.method == solved.method
    np.testing.assert_array_equal(part.force, alone.force)
    np.testing.assert_array_equal(part.reactions.couple, alone.reactions.couple)
    masked = solved[solved.time > 2.5]
    np.testing.assert_array_equal(masked.time, solved.time[solved.time > 2.5])
    np.testing.assert_array_equal(masked.joint_position, solved.joint_position[251:])
    assert len(solved[-1]) == 1 and solved[-1].time[0] == 3.0
    assert len(solved[[0, 5]]) == 2
    with pytest.raises(IndexError, match="301 samples"):
        solved[301]
    with pytest.raises(IndexError, match="mask"):
        solved[np.ones(3, bool)]


def test_the_summary_uses_the_result_s_own_manipulator(manipulator, solved):
    assert solved.model == manipulator.model
    alone, given = solved.summary(), solved.summary(manipulator)
    assert alone.A.stroke_margin_low is not None
    assert alone.to_dict() == given.to_dict()
    # the margins are to the stroke limits: [0, l2] for the paper's manipulator
    low, high = manipulator.limits.stroke
    assert alone.B.stroke_margin_high == high - np.max(solved.slider_position[:, 1])


def test_the_sizing_is_a_table_of_three_actuators(solved):
    sizing = solved.summary()
    assert [item.name for item in sizing] == ["A", "B", "C"] and len(sizing) == 3
    frame = sizing.to_frame()
    assert list(frame.index) == ["A", "B", "C"]
    assert frame.loc["B", "net_work"] == sizing.B.net_work
    assert frame.attrs["units"]["net_work"] == "J"
    assert sizing.to_dict()["C"]["net_work"] == sizing.C.net_work
    assert list(frame.columns) == list(sizing.to_dict()["A"])


def test_a_simulation_is_a_frame_and_slices(capsys):
    result = _simulation(7)
    frame = result.to_frame()
    assert list(frame.columns)[:4] == ["t", "x", "y", "z"]
    np.testing.assert_array_equal(frame["f_B"], result.force[:, 1])
    np.testing.assert_array_equal(frame["yaw_rate"], result.rotation_rate)
    assert frame.attrs["units"]["v32_C"] == "m/s"
    part = result[2:4]
    np.testing.assert_array_equal(part.slider_velocity, result.slider_velocity[2:4])
    np.testing.assert_array_equal(part.free_axis, result.free_axis)  # not a sample array


def test_the_workspace_is_a_frame_of_its_reachable_cells(manipulator):
    space = upu3.workspace(manipulator, resolution=6)
    frame = space.to_frame()
    assert len(frame) == space.reachable_count
    np.testing.assert_array_equal(frame[["x", "y", "z"]].to_numpy(), space.points())
    assert np.all(frame["condition"] >= 3.0)


def _same_frame(item):
    """``pd.DataFrame(item)`` is ``item.to_frame()``: the same columns, order, dtypes and
    values (the units are to_frame's own), and a row of the iteration is a row of it."""
    frame, expected = pd.DataFrame(item), item.to_frame()
    pd.testing.assert_frame_equal(frame, expected, check_exact=True)
    assert next(iter(item)) == expected.iloc[0].to_dict()
    return frame


def test_pandas_builds_the_frame_of_a_solve(solved):
    frame = _same_frame(solved)
    assert len(frame) == 301 and "M_yaw" in frame.columns
    _same_frame(solved[3:5])


def test_pandas_builds_the_frame_of_a_simulation():
    frame = _same_frame(_simulation(7))
    assert list(frame.columns)[:4] == ["t", "x", "y", "z"]


def test_pandas_builds_the_frame_of_a_workspace(manipulator):
    space = upu3.workspace(manipulator, resolution=6)
    frame = _same_frame(space)
    assert len(frame) == space.reachable_count > 0
