"""The operating envelope (issue 23, item 3): the staircase against its definition point
by point, a rating's check against a hand count, and the commands that show them."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.dynamics.envelope import ActuatorRating, envelope_points, operating_envelope
from upu3.errors import ConfigError


def test_the_envelope_is_the_largest_force_at_that_speed_or_faster(rng):
    speed, force = rng.normal(size=200), rng.normal(size=200) * 50
    v, f = envelope_points(speed, force)
    assert np.all(np.diff(v) > 0) and np.all(np.diff(f) < 0)
    for corner_v, corner_f in zip(v, f, strict=True):
        assert corner_f == np.max(np.abs(force)[np.abs(speed) >= corner_v])
    # No point lies above the staircase.
    for k in range(200):
        covering = f[v >= abs(speed[k])]
        assert covering.size and covering.max() >= abs(force[k])


@pytest.fixture(scope="module")
def solved():
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    return m, upu3.solve_motion(m, motion, np.linspace(0.0, 3.0, 61), reactions=False)


def test_the_envelope_carries_the_sizing(solved):
    m, result = solved
    envelope = operating_envelope(result, m)
    sizing = result.summary(m)
    for j, name in enumerate("ABC"):
        item = envelope[name]
        assert item.envelope_force.max() == sizing[name].peak_force
        assert item.envelope_speed.max() == sizing[name].peak_speed
        np.testing.assert_array_equal(item.force, result.force[:, j])
        assert item.at([0.0])[0] == sizing[name].peak_force
        assert item.at([sizing[name].peak_speed * 1.01])[0] == 0.0


def test_a_rating_counts_the_points_above_it(solved):
    m, result = solved
    envelope = operating_envelope(result, m)
    rating = ActuatorRating((0.0, 0.1, 0.2), (40.0, 38.0, 10.0), rms_force=30.0)
    for check, item in zip(rating.check(envelope), envelope.actuators, strict=True):
        v, f = np.abs(item.speed), np.abs(item.force)
        rated = np.where(v <= 0.1, 40.0 - 20.0 * v, 38.0 - 280.0 * (v - 0.1))
        rated = np.where(v > 0.2, 0.0, rated)
        assert check.outside == np.count_nonzero(f > rated + 1e-9)
        assert check.worst_excess == pytest.approx(np.max(f - rated), abs=1e-9)
        assert check.rms_excess == pytest.approx(item.sizing.rms_force - 30.0)


@pytest.mark.parametrize(
    "text, words",
    [
        ("[rating]\nspeed = [0, 1]\nforce = [1, 1]\n", "rating.rms_force: missing"),
        ("[rating]\nspeed = [0, 1]\nforce = [1]\nrms_force = 1\n", "the same length"),
        ("[rating]\nspeed = [1, 0]\nforce = [1, 1]\nrms_force = 1\n", "increasing"),
        ("[rating]\nspeed = [0, 1]\nforce = [1, -1]\nrms_force = 1\n", "rating.force"),
        ("[rating]\nspeed = [0, 1]\nforce = [1, 1]\nrms_force = 0\n", "rating.rms_force = 0.0"),
        ("[rating]\nspeed = [0, 1]\nforce = [1, 1]\nrms = 1\n", "unknown key 'rating.rms'"),
        ("speed = 1\n", "no [rating] table"),
    ],
)
def test_bad_rating_files_are_refused(tmp_path, text, words):
    path = tmp_path / "rating.toml"
    path.write_text(text)
    with pytest.raises(ConfigError) as error:
        ActuatorRating.from_toml(path)
    assert words in str(error.value)


def test_size_says_the_envelope_and_the_rating(capsys, tmp_path):
    rating = tmp_path / "drive.toml"
    rating.write_text("[rating]\nspeed = [0.0, 0.1]\nforce = [50.0, 40.0]\nrms_force = 30.0\n")
    argv = ["size", "--case", "combined", "--envelope", "--actuator", str(rating)]
    status, out, err = run(capsys, *argv, "--format", "json")
    assert status == 0, err
    report = json.loads(out)
    assert set(report["A"]["envelope"]) >= {"envelope_speed", "envelope_force", "rms_force"}
    assert set(report["C"]["rating"]) == {
        "outside", "worst_excess", "worst_speed", "worst_force", "rms_excess",
    }  # fmt: skip
    status, out, err = run(capsys, *argv)
    assert status == 0, err
    assert "operating envelope" in out
    assert [line[:8] for line in out.splitlines() if line.startswith("rating")] == [
        "rating A", "rating B", "rating C",
    ]  # fmt: skip


def test_plot_draws_the_envelope_with_the_rating(capsys, tmp_path):
    rating = tmp_path / "drive.toml"
    rating.write_text("[rating]\nspeed = [0.0, 0.1]\nforce = [50.0, 40.0]\nrms_force = 30.0\n")
    out = tmp_path / "plots"
    argv = ["plot", "--case", "vertical", "--samples", "11", "--out", str(out)]
    status, text, err = run(capsys, *argv, "--quantities", "envelope", "--actuator", str(rating))
    assert status == 0, err
    assert sorted(p.name for p in out.iterdir()) == ["envelope.png", "envelope.svg"]
    status, text, err = run(capsys, *argv, "--actuator", str(rating))
    one_line_error(status, text, err)
    assert "only with --quantities envelope" in err


def test_the_reports_envelope_table_is_the_envelope(solved):
    from upu3.app.report_content import envelope_rows

    m, result = solved
    rows = envelope_rows(result, m)
    envelope = operating_envelope(result, m)
    assert [row[0] for row in rows] == [f"{k / 10:.1f}" for k in range(11)]
    for j, item in enumerate(envelope.actuators):
        speeds = np.array([float(row[1 + 2 * j]) for row in rows])
        forces = np.array([float(row[2 + 2 * j]) for row in rows])
        np.testing.assert_allclose(speeds[-1], item.sizing.peak_speed, rtol=1e-5)
        exact = item.at(np.linspace(0.0, 1.0, 11) * item.sizing.peak_speed)
        np.testing.assert_allclose(forces, exact, rtol=1e-5)


def test_the_plot_says_by_how_much_the_motion_leaves_the_rating(solved):
    """Each panel of the envelope figure writes its actuator's count of points outside,
    the worst excess and where (and the RMS margin), the rating's check's numbers."""
    from upu3.app.envelope_plots import envelope_figure

    m, result = solved
    envelope = operating_envelope(result, m)
    rating = ActuatorRating((0.0, 0.1, 0.2), (40.0, 38.0, 10.0), rms_force=30.0)
    figure = envelope_figure(envelope, "combined", rating)
    for panel, check in zip(figure.axes, rating.check(envelope), strict=True):
        words = " ".join(text.get_text() for text in panel.texts)
        if check.outside:
            assert f"{check.outside} points outside, worst +{check.worst_excess:.3g} N" in words
            assert f"at {check.worst_speed:.3g} m/s" in words
        else:
            assert "within the rating" in words
        assert f"RMS {check.rms_excess:+.3g} N" in words
    assert sum(check.outside > 0 for check in rating.check(envelope)) >= 1
