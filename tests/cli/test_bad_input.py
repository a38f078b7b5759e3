"""Bad input never crashes, never lies, never leaves a half-written file: one line
(``upu3: error: ...``, status 2) naming the parameter, its value and the limit, in plain
numbers, from every command and every public call."""

from __future__ import annotations

import os

import numpy as np
import pytest

import upu3
from upu3.app.cli import main
from upu3.arrays import as_times
from upu3.conditioning import ConditionLimits
from upu3.errors import show_time
from upu3.io.forcetable import parse_force_table
from upu3.motion.base import uniform_times
from upu3.simulation.forces import ForceTable

# --- messages show plain numbers ----------------------------------------------------------


def _table(text: str) -> ForceTable:
    return parse_force_table(text)


BAD_CALLS = {
    "motion duration": lambda: upu3.CosineMotion((0, 0, 0.8), (0, 0, 0.1), np.float64(-1.0)),
    "motion start": lambda: upu3.CosineMotion(np.array([0, 0, np.inf]), (0, 0, 0.1)),
    "uniform duration": lambda: uniform_times(np.float64(-2.0), 5),
    "uniform samples": lambda: uniform_times(3.0, np.int64(1)),
    "times": lambda: as_times(np.array([0.0, np.nan])),
    "span": lambda: upu3.solve_motion(
        upu3.Manipulator.paper(), upu3.paper_motion("vertical"), np.array([0.0, 5.0])
    ),
    "position": lambda: upu3.inverse_dynamics(
        upu3.Manipulator.paper(), np.array([0.0, np.nan, 0.8]), np.zeros(3), np.zeros(3)
    ),
    "condition limit": lambda: ConditionLimits(warning=np.float64(0.5)),
    "condition order": lambda: ConditionLimits(warning=np.float64(1e6), error=np.float64(1e5)),
    "t_span": lambda: upu3.simulate(
        upu3.Manipulator.paper(), lambda t: np.zeros(3), (np.float64(1.0), np.float64(0.0))
    ),
    "initial state": lambda: upu3.simulate(
        upu3.Manipulator.paper(),
        lambda t: np.zeros(3),
        (0.0, 1.0),
        initial_state={"position": np.array([np.nan, 0.0, 0.8])},
    ),
    "table times": lambda: _table("t,f_A,f_B,f_C\n0,1,1,1\n0,1,1,1\n"),
    "manipulator": lambda: upu3.Manipulator(cylinder_com=np.float64(5.0)),
    "method": lambda: upu3.inverse_dynamics(
        upu3.Manipulator.paper(), [0, 0, 0.8], np.zeros(3), np.zeros(3), method=np.str_("x")
    ),
}


@pytest.mark.parametrize("name", list(BAD_CALLS))
def test_messages_show_plain_numbers(name):
    with pytest.raises(upu3.Upu3Error) as caught:
        BAD_CALLS[name]()
    message = str(caught.value)
    assert "np." not in message and "array(" not in message, message
    assert len(message.splitlines()) == 1


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (["solve", "--times", "0,0"], "but 0.0 is followed by 0.0"),
        (["solve", "--times", "1,4"], "t = 4.0 s is outside"),
        (["check", "--times=-1,1"], "t = -1.0 s is outside"),
        (["solve", "--duration", "1e-9"], "duration = 1e-09 s is too short"),
    ],
)
def test_command_line_messages_show_plain_numbers(argv, needle, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert needle in err and "np." not in err, err


# --- times in messages --------------------------------------------------------------------


@pytest.mark.parametrize(
    ("t", "text"), [(2.4000000000000004, "2.4"), (0.0, "0.0"), (1e300, "1e+300"), (1.5, "1.5")]
)
def test_show_time(t, text):
    assert show_time(np.float64(t)) == text


def test_pose_messages_print_short_times():
    m = upu3.Manipulator.paper()
    motion = upu3.CosineMotion(m.central_position, (0.0, 0.0, -0.5), 3.0)
    with pytest.raises(upu3.UnreachablePoseError) as caught:
        upu3.solve_motion(m, motion, [0.0, 2.4000000000000004])
    assert "at t = 2.4 s (sample 1)" in str(caught.value)


# --- adversarial files and options --------------------------------------------------------


ADVERSARIAL_CONFIGS = [
    ("[geometry]\nheight = 0\n", "height = 0.0: must be > 0"),
    ("[geometry]\nheight = 1e999\n", "height = inf: must be finite"),
    ("[geometry]\nheight = nan\n", "height = nan: must be finite"),
    (
        "[geometry]\nheight = 100000\n",
        "geometry.height = 100000.0: over 100 m; values are in metres",
    ),
    ("[mass]\nplatform = 1" + "0" * 400 + "\n", "too large to be a number"),
    ("[mass]\nplatform = -5\n", "mass.platform = -5.0: must be > 0"),
    ("[mass]\nplatform = [5]\n", "mass.platform = [5]: expected a number"),
    ("[mass]\nplatfrom = 5\n", "did you mean 'platform'"),
    ("[mas]\nplatform = 5\n", "did you mean 'mass'"),
    ("geometry = 5\n", "[geometry] must be a table"),
    ("height = 0.8\n", "height = 0.8 is not in a section; did you mean 'geometry.height'?"),
    ("[inertia]\ncylinder = [0.01, 0.325, -0.325]\n", "must be > 0"),
    ('[inertia]\ncylinder = [0.01, 0.325, "a"]\n', "expected a number"),
    ('[inertia]\nreference = "centre"\n', "inertia.reference"),
    ("[inertia]\ncylinder = [0.2, 0.03, 0.03]\nreference = 'com'\n", "triangle"),
    ("[joints]\nbase_axis = true\n", "joints.base_axis = True"),
    ("[geometry]\nplatform_radius = 0.6\ntwist_deg = 0\n", "lies along the first axis"),
    ("[geometry]\nheight = 1.9\n", "cannot be assembled"),
    ("\x00\x01", "invalid TOML"),
]


@pytest.mark.parametrize(("text", "needle"), ADVERSARIAL_CONFIGS)
def test_adversarial_configs_give_one_line_and_no_files(
    text, needle, tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "bad.toml").write_text(text)
    for command in (["solve"], ["reproduce"], ["check"], ["verify", "--random", "0"]):
        status = main([*command, "--config", "bad.toml"])
        out, err = capsys.readouterr()
        assert status == 2, (command, err)
        assert err.startswith("upu3: error:") and needle in err, err
        assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
        assert sorted(os.listdir(tmp_path)) == ["bad.toml"]  # nothing written


ADVERSARIAL_OPTIONS = [
    (["solve", "--duration", "1e-200"], "duration = 1e-200 s: too short"),
    (["solve", "--amplitude", "1e308,0,0"], "the positions overflow"),
    (["solve", "--amplitude", "0,0,-0.5"], "leg A cannot reach it"),
    (["solve", "--times", ""], "'' is not a number"),
    (["solve", "--times", "0,0"], "must increase"),
    (["solve", "--times", "-1"], "outside the motion"),
    (["solve", "--samples", "0"], "--samples"),
    (["solve", "--samples", "99999999999"], "must be <="),
    (["solve", "--duration", "inf"], "--duration"),
    (["solve", "--condition-limit", "0"], "--condition-limit"),
    (["solve", "--config"], "expected one argument"),
    (["reproduce", "--out", "a/b/c"], "parent folder"),
    (["reproduce", "--samples", "1"], "--samples"),
    (["check", "--amplitude", "x"], "--amplitude"),
    (["verify", "--random", "-3"], "--random"),
    (["solve", "--config", "."], "is a directory"),
    (["solve", "--config", "/dev/zero"], "not a regular file"),
    (["simulate", "--forces", "/dev/zero"], "line 1: longer than"),  # a stream, no line end
    (["simulate"], "required: --forces"),
    (["export", "mjcf"], "required: -o"),
    (["export", "mjcf", "-o", "."], "is a folder"),
    (["export", "stl", "-o", "x.stl"], "invalid choice"),
    (["verify", "--random", "100000"], "must be <="),
]


@pytest.mark.parametrize(("argv", "needle"), ADVERSARIAL_OPTIONS)
def test_adversarial_options_give_one_line_and_no_files(
    argv, needle, tmp_path, capsys, monkeypatch
):
    monkeypatch.chdir(tmp_path)
    status = main(argv)
    out, err = capsys.readouterr()
    assert status == 2, err
    assert err.startswith("upu3: error:") and needle in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert os.listdir(tmp_path) == []
