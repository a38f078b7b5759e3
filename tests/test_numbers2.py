"""Numbers at the edges, second round: derived defaults in written files, messages that
blame the input at fault in the user's own names, numbers that arrive as NumPy objects,
and simulate's guards on forces, spans and initial states."""

from __future__ import annotations

import dataclasses
import re
import time

import numpy as np
import pytest

import upu3
from upu3.conditioning import ConditionLimits
from upu3.errors import show_time
from upu3.simulation.forces import ForceTable


# ------------------------------------------- item 1: derived defaults in `upu3 config`
def _edit(text: str, key: str, value: str) -> str:
    edited, count = re.subn(rf"(?m)^{key} = [^ ]+", f"{key} = {value}", text)
    assert count == 1, key
    return edited


def test_edited_dump_derives_the_defaults_again(tmp_path):
    text = upu3.Manipulator.paper().to_toml()
    text = _edit(text, "platform_radius", "0.3")
    text = _edit(text, "cylinder_length", "1.1")
    # The paper's cylinder inertia about A2 does not fit a longer cylinder's centre of mass:
    # give one that does (a uniform rod of 1 kg and 1.1 m about its end, thin: J_x small).
    text = re.sub(r"(?m)^cylinder = \[.*?\]", "cylinder = [0.01, 0.41, 0.41]", text)
    path = tmp_path / "my.toml"
    path.write_text(text)
    m = upu3.Manipulator.from_toml(path)
    assert m.cylinder_com == 1.1 / 2
    disc = 5.0 * 0.3**2  # mp r^2 of the uniform disc
    assert m.platform_inertia == pytest.approx((disc / 4, disc / 4, disc / 2), rel=1e-15)
    assert m.piston_com == 0.6 / 2


def test_dump_says_which_values_are_derived_and_how():
    text = upu3.Manipulator.paper().to_toml()
    assert re.search(r"(?m)^# cylinder_com = 0\.5 .*derived: cylinder_length / 2", text)
    assert re.search(r"(?m)^# platform = \[.*derived: uniform disc", text)
    assert "(default: uniform disc)" not in text


def test_given_values_survive_the_round_trip(tmp_path):
    given = upu3.Manipulator(cylinder_com=0.45, platform_inertia=(0.06, 0.06, 0.1))
    path = tmp_path / "given.toml"
    path.write_text(given.to_toml())
    text = _edit(path.read_text(), "cylinder_length", "0.95")
    path.write_text(text)
    back = upu3.Manipulator.from_toml(path)
    assert back.cylinder_com == 0.45
    assert back.platform_inertia == (0.06, 0.06, 0.1)


@pytest.mark.parametrize(
    "manipulator",
    [
        upu3.Manipulator.paper(),
        upu3.Manipulator(cylinder_com=0.45, piston_mass=0.8),
        upu3.Manipulator(platform_radius=0.25, platform_inertia=(0.1, 0.1, 0.15)),
        upu3.Manipulator(base_axis="tangent"),
    ],
)
def test_from_toml_of_the_dump_equals_the_original(tmp_path, manipulator):
    path = tmp_path / "m.toml"
    path.write_text(manipulator.to_toml())
    back = upu3.Manipulator.from_toml(path)
    assert back == manipulator
    # ... and a derived default stays derived: replacing a length moves it.
    assert dataclasses.replace(back, piston_length=0.5).piston_com == (
        0.25 if manipulator.piston_com == 0.3 else manipulator.piston_com
    )


# -------------------------------- item 2: an inertia the user never set is named as such
def test_longer_cylinder_in_a_file_names_the_key_and_the_remedy():
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator.from_mapping({"geometry": {"cylinder_length": 1.2}}, "my.toml")
    message = str(caught.value)
    assert message.startswith("my.toml: inertia.cylinder = [0.01, 0.325, 0.325]")
    assert "about A2 (the paper's default)" in message
    assert "geometry.cylinder_length = 1.2 m" in message
    assert "mass.cylinder_com = 0.6 m (derived" in message
    assert "[0.01, -0.035, -0.035]" in message
    assert "give [inertia] cylinder" in message and 'reference = "com"' in message
    assert "cylinder_inertia" not in message


def test_heavier_cylinder_by_replace_names_the_python_names():
    with pytest.raises(upu3.ConfigError) as caught:
        dataclasses.replace(upu3.Manipulator.paper(), cylinder_mass=3.0)
    message = str(caught.value)
    assert message.startswith("cylinder_inertia = [0.01, 0.325, 0.325] kg m^2 about A2")
    assert "(the paper's default)" in message and "cylinder_mass = 3.0 kg" in message
    assert "give cylinder_inertia" in message


def test_heavier_piston_is_blamed_on_the_piston_inertia():
    with pytest.raises(upu3.ConfigError, match=r"^config: inertia\.piston = .* about A3 "):
        upu3.Manipulator.from_mapping({"mass": {"piston": 4.0}})


def test_a_given_inertia_is_not_called_the_paper_default():
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator(cylinder_inertia=(0.01, 0.2, 0.2))
    assert "paper's default" not in str(caught.value)
    assert "would be [0.01, -0.05, -0.05]" in str(caught.value)


@pytest.mark.parametrize(
    ("data", "needle"),
    [
        ({"mass": {"cylinder_com": 1.5}}, "config: mass.cylinder_com = 1.5: must lie on the"),
        ({"mass": {"piston_com": 0.9}}, "geometry.piston_length = 0.6 m"),
        ({"inertia": {"platform": [1.0, 1.0, 5.0]}}, "config: inertia.platform (about G) = "),
        ({"geometry": {"height": 2.0}}, "config: geometry.height = 2.0: the central"),
        (  # a disc inertia beyond 1e12 kg m^2 needs a mass or radius in the wrong unit
            {"mass": {"platform": 1e9}, "geometry": {"platform_radius": 1000.0}},
            "config: mass.platform = 1000000000.0: over 100000 kg; values are in kilograms",
        ),
    ],
)
def test_messages_from_a_file_name_toml_keys(data, needle):
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator.from_mapping(data)
    assert needle in str(caught.value)
    python_name = r"(?<![\w.])(cylinder_com|piston_com|platform_inertia|height) ="
    assert not re.search(python_name, str(caught.value))


def test_constructor_messages_keep_python_names_after_a_file_failed():
    with pytest.raises(upu3.ConfigError):
        upu3.Manipulator.from_mapping({"mass": {"cylinder_com": 1.5}})
    with pytest.raises(upu3.ConfigError, match=r"^cylinder_com = 1\.5: must lie"):
        upu3.Manipulator(cylinder_com=1.5)


# --------------------------------------------- item 3: NumPy 0-d arrays and scalars
@pytest.mark.parametrize("value", [np.array(5.0), np.float32(5.0), np.array(5), np.int64(5)])
def test_numpy_numbers_are_numbers(value):
    m = upu3.Manipulator(platform_mass=value)
    assert m.platform_mass == 5.0 and type(m.platform_mass) is float


def test_numpy_booleans_and_arrays_are_not_numbers():
    for value in (np.array(True), np.bool_(True), np.array([5.0])):
        with pytest.raises(upu3.ConfigError, match="platform_mass = .*: expected a number"):
            upu3.Manipulator(platform_mass=value)


# --------------------------------------- item 8: a lower error limit lowers the warning
def test_error_below_the_default_warning_lowers_it():
    limits = ConditionLimits(error=2.0)
    assert limits.warning == 2.0 and limits.error == 2.0
    assert ConditionLimits(error=1e6).warning == 1e3
    assert ConditionLimits().warning == 1e3


def test_explicit_warning_above_error_is_still_refused():
    with pytest.raises(upu3.MotionError, match="warning = 5.0: must not exceed error = 2.0"):
        ConditionLimits(warning=5.0, error=2.0)


# ------------------------------------------------------- item 7: times in messages
@pytest.mark.parametrize(
    ("t", "text"), [(2.4000000000000004, "2.4"), (0.0, "0.0"), (1e300, "1e+300"), (1.5, "1.5")]
)
def test_show_time(t, text):
    assert show_time(np.float64(t)) == text


# ------------------------------------------- item 4: a forces callable and solve's times
def test_forces_callable_of_the_wrong_shape_is_named():
    with pytest.raises(upu3.MotionError, match=r"^forces\(t\) at t = 0\.0 s returned \[-28, -28\]"):
        upu3.simulate(upu3.Manipulator.paper(), lambda t: [-28, -28], (0, 1))


def test_nan_from_a_forces_callable_is_blamed_on_the_callable():
    def forces(t):
        return [-28.0, np.nan if t > 0.2 else -28.0, -28.0]

    with pytest.raises(upu3.MotionError) as caught:
        upu3.simulate(upu3.Manipulator.paper(), forces, (0, 1))
    message = str(caught.value)
    assert message.startswith("forces(t) at t = ") and "returned f_B = nan: not finite" in message
    assert "magnitudes" not in message


def test_huge_force_from_a_callable_is_refused_with_the_limit():
    with pytest.raises(upu3.MotionError, match=r"returned f_C = 1e\+20 N: beyond the force limit"):
        upu3.simulate(upu3.Manipulator.paper(), lambda t: [0.0, 0.0, 1e20], (0, 1))


def test_solve_motion_refuses_decreasing_times_as_the_command_line_does():
    m = upu3.Manipulator.paper()
    with pytest.raises(upu3.MotionError, match="times must increase, but 1.0 is followed by 0.0"):
        upu3.solve_motion(m, upu3.paper_motion("vertical", m), [1, 0])


# ------------------------------------------------- item 5: a bound on integrator steps
def _holding_table(span: float, source: str | None = None) -> ForceTable:
    from upu3.io.forcetable import parse_force_table

    m = upu3.Manipulator.paper()
    weight = upu3.solve_motion(m, upu3.paper_motion("vertical", m), [0.0]).force[0]
    rows = "".join(f"{t!r},{','.join(repr(float(f)) for f in weight)}\n" for t in (0.0, span))
    return parse_force_table("t,f_A,f_B,f_C\n" + rows, source or "forces")


def test_a_huge_span_fails_quickly_with_the_step_bound():
    start = time.perf_counter()
    with pytest.raises(upu3.SimulationError) as caught:
        upu3.simulate(upu3.Manipulator.paper(), _holding_table(1e300), max_steps=30)
    assert time.perf_counter() - start < 10.0
    message = str(caught.value)
    assert message.startswith("the integration needed more than 30 steps by t = ")
    assert "(0.0, 1e+300) s: shorten the span or loosen rtol/atol" in message


def test_the_default_step_bound():
    import inspect

    from upu3.simulation.forward import MAX_STEPS

    assert MAX_STEPS == 200_000
    assert inspect.signature(upu3.simulate).parameters["max_steps"].default == MAX_STEPS
    with pytest.raises(upu3.MotionError, match="max_steps = 0: must be an integer >= 1"):
        upu3.simulate(upu3.Manipulator.paper(), _holding_table(1.0), max_steps=0)


# --------------------------------------------- item 6: forces and states of a table
@pytest.mark.parametrize("force", ["1e14", "1e20", "1e100"])
def test_huge_table_forces_name_the_file_line_and_column(force):
    from upu3.io.forcetable import parse_force_table

    table = parse_force_table(f"t,f_A,f_B,f_C\n0,1,2,3\n1,{force},0,0\n", "forces.csv")
    with pytest.raises(upu3.SimulationError) as caught:
        upu3.simulate(upu3.Manipulator.paper(), table)
    message = str(caught.value)
    assert message.startswith("forces.csv: line 3, column f_A: the forces are too large: f_A = ")
    assert f"{float(force)!r} N" in message and "beyond 1e+13 N, the force limit" in message
    assert "position" not in message and "workspace" not in message


def test_table_forces_built_in_code_name_the_row():
    table = ForceTable(np.array([0.0, 1.0]), np.array([[0.0, 0.0, 0.0], [0.0, 2e13, 0.0]]))
    with pytest.raises(upu3.SimulationError, match=r"^forces: row 2 \(t = 1\.0 s\), column f_B"):
        upu3.simulate(upu3.Manipulator.paper(), table)


def test_unreachable_first_row_of_a_table_names_file_line_and_leg(tmp_path):
    from upu3.io.forcetable import read_force_table

    path = tmp_path / "forces.csv"
    path.write_text("t,f_A,f_B,f_C,x,y,z,vx,vy,vz\n0,1,2,3,0,0,5,0,0,0\n1,1,2,3,0,0,5,0,0,0\n")
    table = read_force_table(path)
    with pytest.raises(upu3.SimulationError) as caught:
        upu3.simulate(upu3.Manipulator.paper(), table, initial_state=table.initial_state)
    message = str(caught.value)
    assert message.startswith(f"initial_state, the force table's first row ({path}: line 2")
    assert "position = [0.0, 0.0, 5.0] m: leg A cannot reach it" in message
    assert "sample" not in message


# ---------------------------------------------------- item 7: times in messages
def test_pose_messages_print_short_times():
    m = upu3.Manipulator.paper()
    motion = upu3.CosineMotion(m.central_position, (0.0, 0.0, -0.5), 3.0)
    with pytest.raises(upu3.UnreachablePoseError) as caught:
        upu3.solve_motion(m, motion, [0.0, 2.4000000000000004])
    assert "at t = 2.4 s (sample 1)" in str(caught.value)


def test_failures_inside_simulate_say_the_time_not_a_sample():
    with pytest.raises(upu3.SimulationError) as caught:
        upu3.simulate(upu3.Manipulator.paper(), lambda t: np.zeros(3), (0.0, 3.0))
    message = str(caught.value)
    assert re.match(
        r"at t = [0-9.]+ s the simulated motion leaves the workspace: position = ", message
    )
    assert "sample" not in message and "position[" not in message


def test_an_amplitude_that_does_not_fit_suggests_one_that_does(capsys):
    from upu3.app.cli import main

    assert main(["solve", "--amplitude", "10,0,0"]) == 2
    err = capsys.readouterr().err
    match = re.search(
        r"--amplitude 10,0,0 \(x\* = 10 m\) does not fit .* leg [ABC] cannot reach "
        r"it.*; the manipulator follows --amplitude ([0-9.]+),0,0\n$",
        err,
    )
    assert match, err
    # ... and the suggestion is one the manipulator follows (solve succeeds with it).
    assert main(["solve", "--amplitude", f"{match.group(1)},0,0"]) == 0
