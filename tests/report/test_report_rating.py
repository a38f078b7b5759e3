"""``upu3 report --actuator FILE.toml`` (issue 23, item 3): the rated curve drawn in the
envelope panel, and under the envelope table each actuator's check against it, the
numbers of the library's rating check (``upu3 size --actuator``'s words)."""

from __future__ import annotations

import html
import re

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.dynamics.envelope import ActuatorRating
from upu3.motion.base import uniform_times

pytest.importorskip("plotly", reason="upu3 report needs the extra upu3[report] (plotly)")

RATING = "[rating]\nspeed = [0.0, 0.1, 0.2]\nforce = [40.0, 38.0, 10.0]\nrms_force = 30.0\n"
SAMPLES = 9


def rated_by_hand(v: np.ndarray) -> np.ndarray:
    """The rated curve of RATING at |v32| = v, by hand: linear between its points, 0
    beyond."""
    rated = np.where(v <= 0.1, 40.0 - 20.0 * v, 38.0 - 280.0 * (v - 0.1))
    return np.where(v > 0.2, 0.0, rated)


def test_the_envelope_panel_draws_the_rated_curve():
    """The figure's "rating" line is the file's points, then down to 0 at the last speed
    (nothing faster); without a rating there is no such line."""
    from upu3.analysis.report_run import solve_for_report
    from upu3.app.report import envelope_panel

    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    rating = ActuatorRating((0.0, 0.1, 0.2), (40.0, 38.0, 10.0), rms_force=30.0)
    times = np.linspace(0.0, 3.0, 5)
    rated, _ = solve_for_report(m, motion, times, "combined", rating=rating)
    lines = {name: (x, y) for name, _, _, x, y in envelope_panel(rated).lines}
    assert set(lines) == {"envelope_A", "envelope_B", "envelope_C", "rating"}
    x, y = lines["rating"]
    assert x.tolist() == [0.0, 0.1, 0.2, 0.2] and y.tolist() == [40.0, 38.0, 10.0, 0.0]
    plain, _ = solve_for_report(m, motion, times, "combined")
    assert "rating" not in {line[0] for line in envelope_panel(plain).lines}


def test_the_page_says_where_each_actuator_leaves_the_rating(capsys, tmp_path):
    """Under the envelope table, per actuator: the points outside, the worst excess, its
    speed and force, and the RMS margin, as the rating check computes them on the
    operating envelope of the same solve (and counted by hand), in size's words."""
    drive = tmp_path / "drive.toml"
    drive.write_text(RATING)
    page = tmp_path / "r.html"
    argv = ["report", "--case", "combined", "--samples", str(SAMPLES), "-o", str(page)]
    status, out, err = run(capsys, *argv, "--actuator", str(drive))
    assert status == 0, err
    text = page.read_text(encoding="utf-8")
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(
        m, upu3.paper_motion("combined", m), uniform_times(3.0, SAMPLES), reactions=False
    )
    envelope = upu3.operating_envelope(result, m)
    checks = ActuatorRating.from_toml(drive).check(envelope)
    items = re.findall(r"<li>actuator ([ABC]): (.*?)</li>", text.split('id="rating"')[1])
    assert [name for name, _ in items] == ["A", "B", "C"]
    for (name, words), check, item in zip(items, checks, envelope.actuators, strict=True):
        assert name == check.name == item.name
        assert html.unescape(words) == check.verdict(SAMPLES)  # what upu3 size says
        v, f = np.abs(item.speed), np.abs(item.force)
        excess = f - rated_by_hand(v)
        assert check.outside == np.count_nonzero(excess > 1e-9)
        rms = float(re.search(r"RMS ([-+][0-9.e+-]+) N", words).group(1))
        assert rms == pytest.approx(item.sizing.rms_force - 30.0, rel=1e-5)
        if check.outside:
            worst = re.search(
                r"(\d+) of (\d+) points outside, worst (\S+) N above it at (\S+)", words
            )
            assert worst and int(worst.group(1)) == check.outside and worst.group(2) == str(SAMPLES)
            assert float(worst.group(3)) == pytest.approx(excess.max(), rel=1e-5)
            assert float(worst.group(4)) == pytest.approx(v[np.argmax(excess)], rel=1e-5)
    assert any(check.outside for check in checks) and "|f| = 40, 38, 10 N" in text


@pytest.mark.parametrize(
    "text, words",
    [
        ("speed = 1\n", "no [rating] table"),
        ("[rating]\nspeed = [0, 1]\nforce = [1, 1]\n", "rating.rms_force: missing"),
        ("[rating\n", "not TOML"),
    ],
)
def test_a_bad_rating_file_is_refused_in_one_line_naming_it(capsys, tmp_path, text, words):
    """Refused before the solve, as size and plot refuse it: one line naming the file,
    and no page written."""
    drive = tmp_path / "drive.toml"
    drive.write_text(text)
    page = tmp_path / "r.html"
    status, out, err = run(capsys, "report", "--actuator", str(drive), "-o", str(page))
    one_line_error(status, out, err)
    assert f"{drive}: " in err and words in err
    assert not page.exists()
    status, out, err = run(capsys, "size", "--actuator", str(drive))
    one_line_error(status, out, err)
    assert f"{drive}: " in err and words in err
