"""``[limits] force`` (issue 23): read as a number or one per actuator, refused in one
line when it is not a force > 0, written back by ``upu3 config``, carried along when the
stroke's default is derived again."""

from __future__ import annotations

import dataclasses

import pytest
from conftest import run

import upu3


def test_a_number_or_one_per_actuator():
    assert upu3.Manipulator(limits={"force": 60}).limits.force == (60.0, 60.0, 60.0)
    m = upu3.Manipulator.from_mapping({"limits": {"force": [60, 65.5, 70]}}, "m.toml")
    assert m.limits.force == (60.0, 65.5, 70.0)
    assert upu3.Manipulator().limits.force is None  # absent: none
    assert dataclasses.replace(m, cylinder_length=1.1).limits.force == m.limits.force


@pytest.mark.parametrize(
    ("value", "words"),
    [
        (0, "limits.force = 0.0: must be > 0 N"),
        ([60, -1, 60], r"limits.force\[1\] = -1.0: must be > 0 N"),
        ([60, 60], r"limits.force = \[60, 60\]: expected a number or \[A, B, C\] in N"),
        (float("nan"), "limits.force = nan: must be finite"),
        (1e14, "limits.force"),
    ],
)
def test_a_bad_force_limit_is_refused_naming_it(value, words):
    with pytest.raises(upu3.ConfigError, match=words):
        upu3.Manipulator.from_mapping({"limits": {"force": value}}, "m.toml")


def test_the_written_file_reads_back_and_a_bad_file_is_one_line(capsys, tmp_path):
    config = tmp_path / "m.toml"
    config.write_text("[limits]\nforce = [60, 65, 70]\n")
    status, out, err = run(capsys, "config", "--config", str(config))
    assert status == 0, err
    again = tmp_path / "again.toml"
    again.write_text(out)
    assert upu3.Manipulator.from_toml(again).limits.force == (60.0, 65.0, 70.0)
    status, out, err = run(capsys, "config")  # the paper's file: an example, commented out
    assert "# force = 500.0" in out
    config.write_text("[limits]\nforce = -5\n")
    status, out, err = run(capsys, "solve", "--config", str(config), "--samples", "3")
    assert status != 0 and out == "" and "limits.force = -5.0: must be > 0 N" in err
    assert len(err.strip().splitlines()) == 1
