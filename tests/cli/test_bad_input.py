"""Bad input never crashes, never lies, never leaves a half-written file: one line
(``upu3: error: ...``, status 2) naming the parameter, its value and the limit, in plain
numbers, from every command and every public call."""

from __future__ import annotations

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
