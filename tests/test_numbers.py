"""Numbers at the edges: declared version floors, derived defaults, motion spans, output
magnitudes, plain numbers in messages, and tables of force-only results."""

from __future__ import annotations

import dataclasses
import re
import tomllib
from pathlib import Path

import numpy as np
import pytest
from conftest import heavy_model

import upu3
from upu3.app.cli import main
from upu3.arrays import as_times
from upu3.conditioning import ConditionLimits
from upu3.dynamics import FORCE_LIMIT
from upu3.dynamics.holding import platform_couples
from upu3.io.forcetable import parse_force_table
from upu3.io.tables import result_table
from upu3.motion.base import uniform_times
from upu3.simulation.forces import ForceTable

ROOT = Path(__file__).resolve().parents[1]


# --------------------------------------------------------------- item 9: version floors
def _declared_floors() -> dict[str, str]:
    """``name -> lower bound`` of every requirement in pyproject.toml with a ``>=``."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    requirements = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        requirements += extra
    floors = {}
    for requirement in requirements:
        match = re.fullmatch(r"([A-Za-z0-9_.-]+)\s*>=\s*([0-9.]+)\s*(,.*)?", requirement)
        if match:
            floors[match.group(1).lower()] = match.group(2)
    return floors


def _floor_pins() -> dict[str, str]:
    pins = {}
    for line in (ROOT / ".ci" / "floor.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, version = line.split("==")
            pins[name.strip().lower()] = version.strip()
    return pins


def _release(version: str) -> tuple[int, ...]:
    numbers = [int(part) for part in version.split(".")]
    return tuple(numbers + [0] * (3 - len(numbers)))


def test_the_floor_run_installs_exactly_the_declared_floors():
    floors, pins = _declared_floors(), _floor_pins()
    for name in ("numpy", "scipy", "matplotlib", "pytest", "hypothesis"):
        assert name in pins, f"{name} is not installed at its floor by make test-floor"
    for name, version in pins.items():
        assert name in floors, f".ci/floor.txt pins {name}, which pyproject.toml does not declare"
        assert _release(version) == _release(floors[name]), (name, version, floors[name])


def test_ci_runs_the_suite_at_the_floors_after_make_test():
    run = (ROOT / ".ci" / "run").read_text()
    assert "make test\n" in run or "make test " in run
    assert run.index("make test-floor") > run.index("make test")
    assert "set -e" not in run or "status" in run  # both runs must report
    makefile = (ROOT / "Makefile").read_text()
    assert re.search(r"^test-floor:", makefile, re.M)
    assert "-r .ci/floor.txt" in makefile and "-c .ci/floor.txt -e ." in makefile


def test_the_couples_need_only_the_pinv_of_numpy_1_24(monkeypatch):
    """NumPy 1.24's pinv has no ``rtol``: the platform statics must not need it."""
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    t = np.linspace(0.0, 3.0, 7)
    newest = upu3.solve_motion(m, motion, t)
    real_pinv = np.linalg.pinv

    def pinv_of_numpy_1_24(a, rcond=1e-15, hermitian=False):
        return real_pinv(a, rcond, hermitian)

    monkeypatch.setattr(np.linalg, "pinv", pinv_of_numpy_1_24)
    oldest = upu3.solve_motion(m, motion, t)
    np.testing.assert_array_equal(oldest.reactions.couple, newest.reactions.couple)
    np.testing.assert_array_equal(oldest.holding_moment, newest.holding_moment)
    # The least-norm split is a split: the couples carry what lies in their span.
    couples = np.tile(np.eye(3)[[0, 1, 0]], (1, 1, 1))
    magnitude, remainder = platform_couples(couples, np.array([[1.0, 2.0, 3.0]]))
    np.testing.assert_allclose(magnitude, [[0.5, 2.0, 0.5]], atol=1e-15)
    np.testing.assert_allclose(remainder, [[0.0, 0.0, 3.0]], atol=1e-15)


# ------------------------------------------------------------ item 13: derived defaults
def _disc(mass: float, radius: float) -> tuple[float, float, float]:
    moment = mass * radius**2
    return (moment / 4.0, moment / 4.0, moment / 2.0)


def _toml(tmp_path: Path, text: str) -> upu3.Manipulator:
    path = tmp_path / "m.toml"
    path.write_text(text)
    return upu3.Manipulator.from_toml(path)


def test_centres_of_mass_follow_the_lengths_however_built(tmp_path):
    built = upu3.Manipulator(cylinder_length=1.1, piston_length=0.5)
    read = _toml(tmp_path, "[geometry]\ncylinder_length = 1.1\npiston_length = 0.5\n")
    replaced = dataclasses.replace(upu3.Manipulator(), cylinder_length=1.1, piston_length=0.5)
    for m in (built, read, replaced):
        assert (m.cylinder_com, m.piston_com) == (0.55, 0.25)
    again = dataclasses.replace(read, cylinder_length=1.05)
    assert again.cylinder_com == 0.525 and again.piston_com == 0.25


def test_the_disc_inertia_follows_radius_and_mass_however_built(tmp_path):
    read = _toml(tmp_path, "[geometry]\nplatform_radius = 0.3\n")
    for m in (
        upu3.Manipulator(platform_radius=0.3),
        read,
        dataclasses.replace(upu3.Manipulator(), platform_radius=0.3),
    ):
        assert m.platform_inertia == _disc(5.0, 0.3)
    heavier = dataclasses.replace(read, platform_mass=8.0)
    assert heavier.platform_inertia == _disc(8.0, 0.3)


def test_given_values_are_kept_when_another_field_is_replaced(tmp_path):
    m = upu3.Manipulator(cylinder_com=0.4, piston_com=0.2, platform_inertia=(0.1, 0.1, 0.15))
    changed = dataclasses.replace(m, cylinder_length=1.1, piston_length=0.5, platform_radius=0.3)
    assert changed.cylinder_com == 0.4 and changed.piston_com == 0.2
    assert changed.platform_inertia == (0.1, 0.1, 0.15)
    read = _toml(tmp_path, "[mass]\ncylinder_com = 0.45\n[inertia]\nplatform = [0.1, 0.1, 0.15]\n")
    changed = dataclasses.replace(read, cylinder_length=1.1, platform_mass=8.0)
    assert changed.cylinder_com == 0.45 and changed.platform_inertia == (0.1, 0.1, 0.15)
    # A derived default replaced by a given number is that number from then on.
    fixed = dataclasses.replace(upu3.Manipulator(), cylinder_com=0.5)
    assert dataclasses.replace(fixed, cylinder_length=1.1).cylinder_com == 0.5


def test_com_reference_shifts_by_the_derived_centre_of_mass(tmp_path):
    """Inertia given about the centre of mass is shifted to A2 by the default l2/2."""
    m = _toml(
        tmp_path,
        '[geometry]\ncylinder_length = 1.2\n[inertia]\nreference = "com"\n'
        "cylinder = [0.01, 0.2, 0.2]\n",
    )
    assert m.cylinder_com == 0.6
    np.testing.assert_allclose(m.cylinder_inertia, (0.01, 0.2 + 1.0 * 0.36, 0.2 + 0.36))


def test_derived_defaults_are_written_as_numbers_and_compare_as_numbers(tmp_path):
    m = dataclasses.replace(upu3.Manipulator(), cylinder_length=1.1, platform_radius=0.3)
    document = m.to_dict()
    assert type(document["cylinder_com"]) is float and document["cylinder_com"] == 0.55
    assert type(document["platform_inertia"]) is tuple
    assert all(type(v) is float for v in document["platform_inertia"])
    read = _toml(tmp_path, m.to_toml())
    assert read == m and hash(read) == hash(m)
    assert read.cylinder_com == 0.55 and read.platform_inertia == _disc(5.0, 0.3)
    spelled = upu3.Manipulator(
        cylinder_length=1.1, platform_radius=0.3, cylinder_com=0.55, piston_com=0.3,
        platform_inertia=_disc(5.0, 0.3),
    )  # fmt: skip
    assert spelled == m and hash(spelled) == hash(m)
    # The physics reads the effective numbers: the same forces as the spelled-out machine.
    motion = upu3.CosineMotion(tuple(m.central_position), (0.02, 0.01, 0.03))
    t = np.linspace(0.0, 3.0, 5)
    np.testing.assert_array_equal(
        upu3.solve_motion(m, motion, t).force, upu3.solve_motion(spelled, motion, t).force
    )


# ------------------------------------------------------------------ item 14: motion span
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


# ------------------------------------------------------------ item 15: output magnitude
def test_forces_beyond_the_limit_name_the_short_duration(capsys):
    assert main(["solve", "--duration", "1e-9"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1, err
    assert err.startswith("upu3: error: force f_")
    assert "at t = 0.0 s" in err and f"beyond {FORCE_LIMIT:g} N" in err
    assert "the motion is too fast" in err and "duration = 1e-09 s is too short" in err
    # eq. (4): the acceleration at t = 0 is z* (pi / T)^2, upward (z0 points down).
    assert f"acceleration = [0.0, 0.0, {-0.15 * (np.pi / 1e-9) ** 2!r}] m/s^2" in err
    assert "np.float64" not in err


def test_the_force_limit_is_the_heaviest_weight_the_inputs_allow():
    assert FORCE_LIMIT == upu3.model.checks.LIMITS["mass"] * upu3.model.checks.LIMITS["gravity"]


def test_a_fast_motion_from_arrays_is_blamed_on_the_velocity():
    m = upu3.Manipulator.paper()
    expected = r"the motion is too fast.*velocity = \[10000000\.0, 0\.0, 0\.0\] m/s"
    with pytest.raises(upu3.MotionError, match=expected):
        upu3.inverse_dynamics(m, m.central_position, [1e7, 0.0, 0.0], np.zeros(3))


def test_weights_beyond_the_limit_are_blamed_on_the_masses():
    """A flat machine of the heaviest allowed masses in the strongest allowed gravity.

    At rest the legs' axial forces carry the weight: sum f_i sin(beta) ~ total weight,
    here about 3e13 N / (3 sin beta) per leg with sin beta ~ 0.2, beyond 1e13 N.
    """
    heavy = {"platform_mass": 1e9, "cylinder_mass": 1e9, "piston_mass": 1e9}
    inertia = {"cylinder_inertia": (1e9, 1e9, 1e9), "piston_inertia": (1e9, 1e9, 1e9)}
    m = heavy_model({**heavy, **inertia, "gravity": 1e4}, height=0.1, piston_length=0.3)
    with pytest.raises(upu3.MotionError, match="the masses or gravity are too large"):
        upu3.inverse_dynamics(m, m.central_position, np.zeros(3), np.zeros(3), time=[0.5])


def test_forces_within_the_limit_pass():
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("vertical", m, duration=1e-5)  # about 1e9 m/s^2, 5e10 N
    result = upu3.solve_motion(m, motion, [0.0, 1e-5])
    assert 1e9 < np.max(np.abs(result.force)) < FORCE_LIMIT


# --------------------------------------------------------- item 16: messages and blame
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


def test_huge_forces_in_a_table_are_blamed_on_the_table(tmp_path, capsys, monkeypatch):
    text = "t,f_A,f_B,f_C\n0,1,2,3\n1.5,4,1e308,6\n3,1,2,3\n"
    with pytest.raises(upu3.SimulationError) as caught:
        upu3.simulate(upu3.Manipulator.paper(), parse_force_table(text))
    message = str(caught.value)
    assert f"the forces are too large: f_B = 1e+308 N at t = 1.5 s is beyond {FORCE_LIMIT:g}" in (
        message
    )
    assert "position" not in message and "np." not in message
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f.csv").write_text(text)
    assert main(["simulate", "--forces", "f.csv"]) == 2
    err = capsys.readouterr().err
    assert "f_B = 1e+308 N at t = 1.5 s" in err and "position" not in err, err


# ------------------------------------------------------------- item 17: force-only tables
@pytest.mark.parametrize("method", list(upu3.METHODS))
def test_result_table_of_a_force_only_result(method):
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    t = np.linspace(0.0, 3.0, 5)
    full = result_table(upu3.solve_motion(m, motion, t, method=method))
    light = result_table(upu3.solve_motion(m, motion, t, method=method, reactions=False))
    reaction_columns = {"M_yaw", "M_hold_x", "F1x_A", "M4z_C", "C_B"}
    assert reaction_columns <= set(full.columns)
    assert not reaction_columns & set(light.columns)
    assert set(light.columns) < set(full.columns)
    for name, values in light.columns.items():
        np.testing.assert_array_equal(values, full.columns[name], err_msg=name)
        assert light.units[name] == full.units[name]
    assert light.to_csv().splitlines()[0].split(",") == list(light.columns)
