"""``upu3 retime`` (issue 23, item 2): the table it writes is a trajectory every command
takes, and the limits hold when ``upu3 solve`` reads it back."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from conftest import one_line_error, run


def test_retime_writes_a_table_that_solve_reads_within_the_limits(capsys, tmp_path):
    fast = tmp_path / "fast.csv"
    argv = ["retime", "--case", "combined", "--force-limit", "60", "--speed-limit", "0.3"]
    status, out, err = run(capsys, *argv, "--gridpoints", "60", "-o", str(fast), "--format", "json")
    assert status == 0, err
    durations = json.loads(out)
    assert set(durations) == {"duration", "uniform_duration"}
    assert 0.0 < durations["duration"] < durations["uniform_duration"]
    status, out, err = run(capsys, "solve", "--trajectory", str(fast))
    assert status == 0, err
    rows = list(csv.DictReader(out.splitlines()))
    assert float(rows[-1]["t"]) == pytest.approx(durations["duration"], rel=1e-15)
    force = np.array([[float(row[f"f_{leg}"]) for leg in "ABC"] for row in rows])
    speed = np.array([[float(row[f"v32_{leg}"]) for leg in "ABC"] for row in rows])
    assert np.abs(force).max() <= 60.0 * (1 + 1e-6)
    assert np.abs(speed).max() <= 0.3 * (1 + 1e-6)


def test_retime_says_both_durations(capsys):
    status, out, err = run(capsys, "retime", "--case", "vertical", "--force-limit", "60,60,70")
    assert status == 0, err
    assert out.startswith("minimum duration: ") and "uniform time scaling" in out


@pytest.mark.parametrize(
    "argv, words",
    [
        (["--force-limit", "0"], "--force-limit '0': 0 must be > 0 N"),
        (["--force-limit", "60", "--speed-limit", "-1"], "--speed-limit '-1': -1 must be > 0"),
        (["--force-limit", "60,60"], "expected one number or three"),
        (["--force-limit", "30"], "below its static force, |f| = 43.41"),
        (["--force-limit", "60", "--gridpoints", "1"], "--gridpoints"),
        (["--force-limit", "60", "--blend-radius", "0.01"], "--blend-radius 0.01: only for a"),
    ],
)
def test_bad_retime_input_is_one_line(capsys, tmp_path, argv, words):
    fast = tmp_path / "fast.csv"
    status, out, err = run(capsys, "retime", "--case", "combined", *argv, "-o", str(fast))
    one_line_error(status, out, err)
    assert words in err
    assert not fast.exists()
