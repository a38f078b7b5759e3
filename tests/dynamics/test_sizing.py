"""Actuator sizing (result.summary(), upu3 size): every number against a direct
computation from the result's arrays, the RMS and the work of known signals, and the
energy balance of a motion from rest to rest."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import math
import re

import numpy as np
import pytest
import scipy
from conftest import DESIGNER_TOML, config_file, one_line_error, run, write_file

import upu3
from upu3.dynamics.result import InverseDynamicsResult
from upu3.dynamics.sizing import MARGIN_KEYS, SIZING_KEYS, size_actuators
from upu3.motion.base import uniform_times
from upu3.motion.cosine import cosine_motion

# SciPy >= 1.11 ends an even number of samples with Cartwright's correction (the last
# parabola's integral over the last interval); SciPy 1.10 averages two rules instead.
SCIPY_END_CORRECTION = tuple(int(v) for v in scipy.__version__.split(".")[:2]) >= (1, 11)
trapezoid = getattr(np, "trapezoid", None) or np.trapz  # noqa: NPY201 - NumPy 1.24: trapz

KEYS = [
    "peak_force",
    "rms_force",
    "peak_power",
    "positive_work",
    "negative_work",
    "net_work",
    "peak_speed",
    "peak_acceleration",
    "stroke_min",
    "stroke_max",
]


def synthetic(time, force, slider_velocity=None, slider_position=None, acceleration=None):
    """A result with the given actuator force and slider motion (N, 3), all else zero:
    the sizing reads only these arrays and the times."""
    time = np.asarray(time, dtype=float)
    n = len(time)
    force = np.broadcast_to(np.asarray(force, dtype=float).reshape(n, -1), (n, 3)).copy()
    joints = np.zeros((n, 3, 3))
    velocity = np.zeros((n, 3, 3))
    joint_acceleration = np.zeros((n, 3, 3))
    for array, values in (
        (joints, slider_position),
        (velocity, slider_velocity if slider_velocity is not None else np.ones(n)),
        (joint_acceleration, acceleration),
    ):
        if values is not None:
            array[..., 2] = np.broadcast_to(np.asarray(values, float).reshape(n, -1), (n, 3))
    zeros = np.zeros((n, 3))
    return InverseDynamicsResult(
        "synthetic", time, zeros, zeros, zeros, joints, velocity, joint_acceleration, force, None
    )


@pytest.fixture(scope="module")
def combined():
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    return m, upu3.solve_motion(m, motion, upu3.uniform_times(motion.duration, 301))


def test_every_number_against_the_result_arrays(combined):
    _, result = combined
    summary = result.summary()
    time, force, power = result.time, result.force, result.force * result.joint_velocity[..., 2]
    span = time[-1] - time[0]
    for leg, name in enumerate("ABC"):
        item = summary[name]
        assert item is getattr(summary, name) and item.name == name
        assert item.peak_force == np.max(np.abs(force[:, leg]))
        assert item.peak_power == np.max(np.abs(power[:, leg]))
        assert item.peak_speed == np.max(np.abs(result.joint_velocity[:, leg, 2]))
        assert item.peak_acceleration == np.max(np.abs(result.joint_acceleration[:, leg, 2]))
        assert item.stroke_min == np.min(result.joint_position[:, leg, 2])
        assert item.stroke_max == np.max(result.joint_position[:, leg, 2])
        # The integrals against the trapezoid rule on the same samples: they agree to
        # the trapezoid's own error, h^2/12 times the span times the second derivative.
        rms = math.sqrt(trapezoid(force[:, leg] ** 2, time) / span)
        assert item.rms_force == pytest.approx(rms, rel=1e-6)
        positive = trapezoid(np.maximum(power[:, leg], 0.0), time)
        negative = trapezoid(np.minimum(power[:, leg], 0.0), time)
        assert item.positive_work == pytest.approx(positive, rel=1e-4, abs=1e-7)
        assert item.negative_work == pytest.approx(negative, rel=1e-4, abs=1e-7)
        assert item.net_work == pytest.approx(trapezoid(power[:, leg], time), rel=1e-4)
        assert item.positive_work + item.negative_work == pytest.approx(
            item.net_work, rel=1e-12, abs=1e-12
        )
    assert summary.duration == 3.0 and summary.samples == 301
    assert summary.peak_yaw_moment == np.max(np.abs(result.yaw_moment))


# The paper's numbers (docs/theory.md#the-papers-examples), written out for the hand calculations
# below.
L0, R, L2, L3, H, M2, M3, MP, G = 0.6, 0.2, 1.0, 0.6, 0.8, 1.0, 0.75, 5.0, 9.81
NU = math.pi / 6


def _potential(g_position: np.ndarray) -> float:
    """Potential energy of the mechanism with G at ``g_position`` (z0 down: -m g z), by
    hand from the masses and heights: each cylinder's centre at l2/2 from A1 along its
    leg, each piston's at l3/2 from A4 back along it."""
    energy = -MP * G * g_position[2]
    for alpha in (0.0, 2 * math.pi / 3, -2 * math.pi / 3):
        a1 = L0 * np.array([math.cos(alpha), math.sin(alpha), 0.0])
        a4 = g_position + R * np.array([math.cos(alpha + NU), math.sin(alpha + NU), 0.0])
        axis = (a4 - a1) / np.linalg.norm(a4 - a1)
        energy -= G * (M2 * (a1 + L2 / 2 * axis)[2] + M3 * (a4 - L3 / 2 * axis)[2])
    return energy


def test_net_work_is_the_change_of_potential_energy_rest_to_rest():
    """The vertical example starts and ends at rest: the actuators' net work is the
    change of potential energy, computed here by hand (G rises by 2 z* = 0.3 m)."""
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("vertical", m), upu3.uniform_times(3.0, 301))
    np.testing.assert_allclose(result.velocity[[0, -1]], 0, atol=1e-15)  # sin(pi) != 0
    summary = result.summary()
    change = _potential(np.array([0, 0, H - 0.3])) - _potential(np.array([0, 0, H]))
    net = sum(item.positive_work + item.negative_work for item in summary.actuators)
    assert change > 0
    assert net == pytest.approx(change, rel=1e-8)
    assert sum(item.net_work for item in summary.actuators) == pytest.approx(change, rel=1e-8)


def test_combined_case_net_work_is_the_potential_change(combined):
    """The combined case (x* = y* = 0.05 m, z* = 0.15 m) starts and ends at rest: the net
    work of the three actuators is the change of potential energy."""
    _, result = combined
    np.testing.assert_allclose(result.velocity[[0, -1]], 0, atol=1e-15)  # sin(pi) != 0
    end = np.array([0.1, 0.1, H - 0.3])
    np.testing.assert_allclose(result.position[-1], end, atol=1e-15)
    summary = result.summary()
    net = sum(item.positive_work + item.negative_work for item in summary.actuators)
    change = _potential(end) - _potential(np.array([0, 0, H]))
    assert net == pytest.approx(change, rel=1e-8)


@pytest.mark.parametrize("samples", [51, 101, 201, 200])
def test_rms_of_a_known_signal_matches_the_continuous_rms(samples):
    """f = 3 + 2 sin(2 pi t / 1.7) over [0, 2.3] s (not whole periods): RMS^2 is
    9 + 2 + (the cross and the cos terms integrated by hand)."""
    t = np.linspace(0.0, 2.3, samples)
    w, span = 2 * math.pi / 1.7, 2.3
    force = 3 + 2 * np.sin(w * t)
    # int (3 + 2 sin wt)^2 = 9T + 12 (1 - cos wT)/w + 4 (T/2 - sin(2wT)/(4w))
    mean_square = (9 * span + 12 * (1 - math.cos(w * span)) / w) / span + 4 * (
        0.5 - math.sin(2 * w * span) / (4 * w * span)
    )
    summary = size_actuators(synthetic(t, force))
    h = t[1] - t[0]
    # Simpson's interpolant: an error of order h^4 (1.5e-6 with 51 samples, 6e-9 with
    # 201), where the trapezoid's is of order h^2 (2.4e-4 and 1.5e-5).
    assert summary.A.rms_force == pytest.approx(math.sqrt(mean_square), rel=h**4)


def test_positive_and_negative_work_of_a_parabola_are_exact():
    """P = t^2 - 1 on [0, 2] (three samples: the interpolant is P itself): the negative
    work is int_0^1 = -2/3 J and the positive int_1^2 = 4/3 J, split at the zero t = 1."""
    t = np.array([0.0, 1.3, 2.0])  # not at the zero, and not uniform
    summary = size_actuators(synthetic(t, t**2 - 1))
    assert summary.A.negative_work == pytest.approx(-2 / 3, rel=1e-14)
    assert summary.A.positive_work == pytest.approx(4 / 3, rel=1e-14)
    assert summary.A.net_work == pytest.approx(2 / 3, rel=1e-14)


def test_work_of_a_sine_over_one_and_a_half_periods():
    t = np.linspace(0.0, 3 * math.pi, 301)
    summary = size_actuators(synthetic(t, np.sin(t)))
    assert summary.A.positive_work == pytest.approx(4.0, rel=1e-8)
    assert summary.A.negative_work == pytest.approx(-2.0, rel=1e-8)


def test_work_parts_keep_their_signs_on_any_grid(rng):
    """On a grid whose steps jump by 10x, Simpson's weights go negative; the parts of
    the interpolant cannot: positive >= 0 >= negative, summing to the net work."""
    for _ in range(50):
        n = int(rng.integers(2, 12))
        t = np.cumsum(rng.choice([0.01, 0.1, 1.0], size=n))
        power = rng.normal(size=(n, 3)) * rng.choice([0.0, 1.0], size=(n, 1))
        summary = size_actuators(synthetic(t, power))
        for item in summary.actuators:
            assert item.positive_work >= 0 >= item.negative_work
            assert item.rms_force >= 0
            if n % 2 == 1 or SCIPY_END_CORRECTION:  # then SciPy's rule is the interpolant's
                assert item.positive_work + item.negative_work == pytest.approx(
                    item.net_work, rel=1e-9, abs=1e-12
                )


def test_two_samples_are_the_trapezoid():
    summary = size_actuators(synthetic([0.0, 2.0], [[-1.0], [3.0]]))
    # The line from -1 to 3 crosses zero at t = 0.5: -1/4 J before, 9/4 J after.
    assert summary.A.negative_work == pytest.approx(-0.25, rel=1e-14)
    assert summary.A.positive_work == pytest.approx(2.25, rel=1e-14)
    # int (2t - 1)^2 dt over [0, 2] = 14/3: mean square 7/3.
    assert summary.A.rms_force == pytest.approx(math.sqrt(7 / 3), rel=1e-14)


def test_json_keys_exactly(combined):
    _, result = combined
    data = result.summary().to_dict()
    assert list(data) == ["A", "B", "C"]
    for name in "ABC":
        assert list(data[name]) == [*KEYS, *MARGIN_KEYS]  # the result knows its manipulator
        assert all(type(value) is float for value in data[name].values())
    assert list(SIZING_KEYS) == KEYS
    json.dumps(data)  # plain floats


def test_the_summary_is_frozen(combined):
    summary = combined[1].summary()
    with pytest.raises(dataclasses.FrozenInstanceError):
        summary.A.peak_force = 0.0
    with pytest.raises(dataclasses.FrozenInstanceError):
        summary.A = summary.B
    with pytest.raises(KeyError, match="no actuator 'D'"):
        summary["D"]


def test_refuses_a_result_without_times():
    m = upu3.Manipulator.paper()
    position = np.array([[0.0, 0.0, H]] * 3)
    result = upu3.inverse_dynamics(m, position, np.zeros((3, 3)), np.zeros((3, 3)))
    with pytest.raises(upu3.MotionError, match="no times"):
        result.summary()


def test_refuses_fewer_than_two_samples():
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("vertical", m), [1.0])
    with pytest.raises(upu3.MotionError, match="has 1 sample; .* at least 2"):
        result.summary()


def test_refuses_times_that_do_not_increase():
    with pytest.raises(upu3.MotionError, match=r"time\[2\] = 1.0 s does not come after"):
        size_actuators(synthetic([0.0, 1.0, 1.0], [1.0, 2.0, 3.0]))


def test_without_reactions_there_is_no_yaw_moment():
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(
        m, upu3.paper_motion("vertical", m), [0.0, 1.5, 3.0], reactions=False
    )
    summary = result.summary()
    assert summary.peak_yaw_moment is None
    assert summary.A.peak_force == np.max(np.abs(result.force[:, 0]))


def test_size_json_is_the_library_summary(capsys):
    status, out, err = run(
        capsys, "size", "--case", "horizontal", "--samples", "41", "--format", "json"
    )
    assert status == 0 and err == ""
    data = json.loads(out)
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("horizontal", m), upu3.uniform_times(3.0, 41))
    assert data == result.summary(m).to_dict()  # floats round-trip exactly through JSON
    # The nine keys, then the margins to the manipulator's stroke limits.
    margins = ["stroke_margin_low", "stroke_margin_high"]
    assert list(data) == ["A", "B", "C"] and all(list(v) == KEYS + margins for v in data.values())


def test_size_table_is_aligned_with_units_in_the_header(capsys, tmp_path):
    config = tmp_path / "m.toml"
    status, out, _ = run(capsys, "config")
    config.write_text(out)
    status, out, err = run(
        capsys, "size", "--amplitude", "0.05,0.05,0.15", "--samples", "61", "--config", str(config)
    )
    assert status == 0 and err == ""
    lines = out.splitlines()
    assert len(lines) == 4
    header = lines[0]
    for title in (
        "peak |f| [N]",
        "RMS f [N]",
        "peak |P| [W]",
        "work > 0 [J]",
        "work < 0 [J]",
        "net work [J]",
        "peak |v32| [m/s]",
        "peak |a32| [m/s^2]",
        "stroke min [m]",
        "stroke max [m]",
        "margin to min [m]",
        "margin to max [m]",
    ):
        assert title in header
    # Right-aligned: every number ends where its column's title ends.
    ends = [match.end() for match in re.finditer(r"\]", header)]
    m = upu3.Manipulator.paper()
    _, motion = cosine_motion(m, amplitude=(0.05, 0.05, 0.15))
    result = upu3.solve_motion(m, motion, upu3.uniform_times(3.0, 61), reactions=False)
    summary = result.summary(m)
    for line, item in zip(lines[1:], summary.actuators, strict=True):
        assert line.startswith(item.name + " ")
        numbers = [float(word) for word in line.split()[1:]]
        assert [match.end() for match in re.finditer(r"\S+", line)][1:] == ends
        margins = ["stroke_margin_low", "stroke_margin_high"]
        expected = [getattr(item, key) for key in KEYS + margins]
        np.testing.assert_allclose(numbers, expected, rtol=5e-6, atol=0)


def test_size_refuses_a_single_time(capsys):
    status, out, err = run(capsys, "size", "--times", "1.5")
    one_line_error(status, out, err)
    assert "--times 1.5: 1 sample; size needs at least 2" in err


def test_size_suggests_an_amplitude_that_fits(capsys):
    status, out, err = run(capsys, "size", "--amplitude", "0,0,0.6")
    one_line_error(status, out, err)
    assert "--amplitude 0,0,0.6" in err and "the manipulator follows --amplitude" in err


# --- the margins to the stroke limits -----------------------------------------------------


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
    # The Model of the manipulator gives the same, and so does the result alone (it keeps
    # the manipulator it was solved on); without one there are no margins.
    assert result.summary(m.model) == sizing == result.summary()
    alone = dataclasses.replace(result, model=None).summary()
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
    # The designer's geometry along waypoints: the margins are in the table too.
    designer = write_file(tmp_path, "lim.toml", DESIGNER_TOML + "[limits]\nstroke = [0.05, 0.6]\n")
    traj = write_file(
        tmp_path,
        "wp.toml",
        '[trajectory]\nkind = "waypoints"\n'
        "points = [[0.0, 0.0, 0.6], [0.05, 0.0, 0.55]]\ndurations = [1.0]\n",
    )
    status, out, err = run(capsys, "size", "--config", designer, "--trajectory", traj)
    assert status == 0, err
    assert "margin" in out.lower()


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
    alone = dataclasses.replace(result, model=None).summary()
    assert "margin" not in summary_text({"horizontal": alone}, m.base_axis)
