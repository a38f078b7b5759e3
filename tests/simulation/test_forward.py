"""Forward dynamics: inverse then forward gives the motion back; energy along simulations."""

from __future__ import annotations

import csv
import io
import json
import os
import re
import sys
import warnings

import numpy as np
import pytest
from conftest import LIMITED_DESIGNER_TOML, run, write_file
from physics import leg_geometry, mechanical_energy
from scipy.integrate import simpson
from scipy.interpolate import CubicSpline

import upu3
from upu3.app.cli import main
from upu3.dynamics import FORCE_LIMIT, solve_motion
from upu3.io.forcetable import parse_force_table
from upu3.motion.base import uniform_times
from upu3.motion.cosine import paper_motion
from upu3.simulation.forces import ForceTable
from upu3.simulation.forward import SimulationError, simulate

T = np.linspace(0.0, 3.0, 301)


@pytest.mark.parametrize("case", list(upu3.PAPER_CASES))
def test_inverse_then_forward_gives_the_motion_back_tangent_axes(case):
    m = upu3.Manipulator(base_axis="tangent")
    prescribed = upu3.solve_motion(m, upu3.paper_motion(case, m), T)
    sim = simulate(m, ForceTable(T, prescribed.force), times=T)
    assert not sim.yaw_free
    np.testing.assert_allclose(sim.position, prescribed.position, rtol=0, atol=1e-6)
    np.testing.assert_allclose(sim.slider_velocity, prescribed.slider_velocity, rtol=0, atol=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("case", ["vertical", "horizontal"])
def test_vertical_axes_hold_still_only_with_the_holding_moment(case, stored_simulate):
    m = upu3.Manipulator.paper()
    prescribed = upu3.solve_motion(m, upu3.paper_motion(case, m), T)
    table = ForceTable(T, prescribed.force)
    holding = CubicSpline(T, prescribed.yaw_moment)
    held = simulate(m, table, times=T, yaw_moment=lambda t: float(holding(t)))
    assert held.yaw_free
    np.testing.assert_allclose(held.position, prescribed.position, rtol=0, atol=1e-6)
    np.testing.assert_allclose(held.yaw, 0.0, atol=1e-6)
    free = stored_simulate(m, table, times=T)  # tests/dynamics/test_engines.py's too
    assert np.max(np.abs(free.yaw)) > np.radians(30)  # the trap: it turns, and far


@pytest.mark.slow
def test_energy_balance_along_a_free_yaw_simulation():
    """Work of the actuators = change of kinetic + potential energy (including the
    platform's turning), along the simulated motion, energies from tests/physics.py."""
    m = upu3.Manipulator.paper()
    prescribed = upu3.solve_motion(m, upu3.paper_motion("combined", m), T)
    t = np.linspace(0.0, 1.5, 3001)
    sim = simulate(m, ForceTable(T, prescribed.force), (0.0, 1.5), times=t)
    energy = mechanical_energy(m, sim.position, sim.velocity, sim.yaw, sim.yaw_rate)
    power = np.sum(sim.force * sim.slider_velocity, axis=1)
    work = simpson(power, x=t)
    np.testing.assert_allclose(energy[-1] - energy[0], work, rtol=0, atol=1e-7)
    # And the reported slider rates are those of the simulated geometry.
    _, _, e, _, _ = leg_geometry(m, sim.position, sim.velocity, sim.yaw, sim.yaw_rate)
    d, d_dot, *_ = leg_geometry(m, sim.position, sim.velocity, sim.yaw, sim.yaw_rate)
    np.testing.assert_allclose(sim.slider_velocity, np.sum(e * d_dot, -1), atol=1e-12)


@pytest.mark.slow
def test_callable_forces_and_errors():
    m = upu3.Manipulator(base_axis="tangent")
    prescribed = upu3.solve_motion(m, upu3.paper_motion("vertical", m), T)
    spline = CubicSpline(T, prescribed.force, axis=0)
    sim = simulate(m, lambda t: spline(t), (0.0, 1.0), times=[0.0, 0.5, 1.0])
    np.testing.assert_allclose(sim.position, prescribed.position[[0, 50, 100]], atol=1e-6)
    with pytest.raises(upu3.MotionError, match="t_span: required"):
        simulate(m, lambda t: spline(t))
    with pytest.raises(upu3.MotionError, match="outside the force table"):
        simulate(m, ForceTable(T, prescribed.force), (0.0, 4.0))
    # No actuator force at all: the platform falls and the legs leave their stroke.
    with pytest.raises(SimulationError, match=r"at t = .* leaves the workspace: .*leg"):
        simulate(m, lambda t: np.zeros(3), (0.0, 3.0))


def test_platform_inertia_defaults_to_a_disc_and_reads_from_toml(tmp_path):
    m = upu3.Manipulator.paper()
    np.testing.assert_allclose(m.platform_inertia, (5 * 0.04 / 4, 5 * 0.04 / 4, 5 * 0.04 / 2))
    path = tmp_path / "m.toml"
    path.write_text("[inertia]\nplatform = [0.1, 0.1, 0.15]\n")
    assert upu3.Manipulator.from_toml(path).platform_inertia == (0.1, 0.1, 0.15)
    path.write_text("[inertia]\nplatform = [0.1, 0.1, 0.5]\n")
    with pytest.raises(upu3.ConfigError, match="triangle"):
        upu3.Manipulator.from_toml(path)


def _run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


@pytest.mark.slow
def test_simulate_command(capsys, tmp_path):
    status, out, _ = _run(
        capsys, "solve", "--base-axis", "tangent", "--case", "horizontal", "--samples", "301"
    )
    forces = tmp_path / "forces.csv"
    forces.write_text(out)
    status, out, err = _run(
        capsys, "simulate", "--forces", str(forces), "--base-axis", "tangent", "--times", "0,1.5,3"
    )
    assert status == 0, err
    header = out.splitlines()[0].split(",")
    assert header[:4] == ["t", "x", "y", "z"]
    assert header[4:10] == ["lambda32_A", "lambda32_B", "lambda32_C", "v32_A", "v32_B", "v32_C"]
    rows = list(csv.DictReader(io.StringIO(out)))
    np.testing.assert_allclose(float(rows[2]["x"]), 0.1, atol=1e-6)
    status, out, _ = _run(
        capsys, "simulate", "--forces", str(forces), "--samples", "4", "--format", "json"
    )
    assert status == 0 and '"yaw_free": true' in out


BAD_TABLES = [
    ("t,f_A,f_B,f_C\n0,1,2,3\n0,1,2,3\n", "does not increase"),
    ("t,f_A,f_B,f_C\n0,1,2,3\n1,nan,2,3\n", "line 3, column f_A: 'nan' is not finite"),
    ("t,f_A,f_C\n0,1,3\n1,1,3\n", "missing column(s) f_B"),
    # A misspelt known column is refused with the suggestion (#18 item 12), never ignored.
    ("t,f_A,f_B,F_c\n0,1,2,3\n1,1,2,3\n", "unknown column 'F_c'; did you mean 'f_C'?"),
    ("t,f_A,f_B,f_C,x,y,z,vx,vy,v_z\n0,1,2,3,0,0,1,0,0,0\n", "did you mean 'vz'?"),
    ("t,f_A,f_B,fc\n0,1,2,3\n1,1,2,3\n", "did you mean 'f_C'?"),
    ("t,f_A,f_B,f_C\n0,1,2,3\n", "1 data row(s)"),
    ("t,f_A,f_B,f_C\n0,1,2\n1,2,3,4\n", "line 2: 3 values for 4 columns"),
    ("t,f_A,f_B,f_C\n0,1,2,x\n1,2,3,4\n", "column f_C: 'x' is not a number"),
    ("", "empty"),
]


@pytest.mark.parametrize(("text", "needle"), BAD_TABLES)
def test_bad_force_tables_give_one_line(capsys, tmp_path, text, needle):
    path = tmp_path / "forces.csv"
    path.write_text(text)
    status, out, err = _run(capsys, "simulate", "--forces", str(path))
    assert status == 2 and out == ""
    assert needle in err and len(err.strip().splitlines()) == 1, err


def test_extra_and_partial_state_columns_of_a_force_table_are_named_once():
    """#18 item 12, the rule of every table reader: the known columns are used, the
    others ignored with one warning naming them; a part of the state (x, y, z without
    the velocities) is not a state, and is named too, never dropped in silence."""
    from upu3.io.forcetable import parse_force_table

    text = "t,f_A,comment,f_B,f_C,x,y,z\n0,1,a,2,3,0,0,1\n1,1,b,2,3,0,0,1\n"
    with pytest.warns(upu3.errors.IgnoredColumnsWarning) as record:
        table = parse_force_table(text, "f.csv")
    assert len(record) == 1
    message = str(record[0].message)
    assert message.startswith("f.csv: 4 columns ignored ('comment', 'x', 'y', 'z')"), message
    assert "the state needs all six" in message
    assert table.position is None
    np.testing.assert_array_equal(table.force, [[1.0, 2.0, 3.0]] * 2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the known columns alone: no warning
        parse_force_table("t,f_A,f_B,f_C\n0,1,2,3\n1,1,2,3\n", "f.csv")


# --- a joint limit ends the simulation (#18) ----------------------------------------------


def _light_legs(tmp_path, limits=None):
    """The designer with legs of negligible mass: under zero actuator forces a massless
    UPU leg carries no force (only couples, about the platform's held orientation), so
    the platform falls freely, z = h + g t^2 / 2."""
    import dataclasses

    m = upu3.Manipulator.from_toml(write_file(tmp_path, "mine.toml", LIMITED_DESIGNER_TOML))
    light = dataclasses.replace(
        m,
        cylinder_mass=1e-9,
        piston_mass=1e-9,
        cylinder_inertia=(1e-10, 1e-9, 1e-9),
        piston_inertia=(1e-9, 1e-9, 1e-10),
    )
    if limits is not None:
        light = dataclasses.replace(light, limits=dataclasses.replace(m.limits, **limits))
    return light


@pytest.mark.slow
def test_a_free_fall_stops_where_the_stroke_limit_is_reached_by_hand(tmp_path):
    """Zero forces: the simulation used to run to the cylinder's end (0.55 m) and raise
    with nothing of the motion; the stroke's max 0.53 m now ends it, at the instant a hand
    calculation gives: the leg |A1A4| = 0.53 + l3 with G on the axis, |c - G|^2 = d^2 +
    z^2 (c = A1 - (A4 - G) in the base plane, d its distance from the axis)."""
    m = _light_legs(tmp_path)
    times = np.linspace(0.0, 1.0, 101)
    with pytest.raises(upu3.JointLimitStop) as caught:
        simulate(m, lambda t: np.zeros(3), (0.0, 1.0), times=times)
    stop = caught.value
    centres = m.base_joints - m.platform_joint_offsets
    d = float(np.hypot(*centres[0, :2]))
    z_stop = np.sqrt((0.53 + m.piston_length) ** 2 - d**2)
    t_stop = np.sqrt(2.0 * (z_stop - m.height) / m.gravity)
    assert abs(stop.time - t_stop) < 1e-9, (stop.time, t_stop)
    assert re.search(
        r"^at t = 0\.30287960\d* s the simulated motion reaches a joint limit: leg [ABC] "
        r"slider position lambda32 = 0\.53 m reaches the stroke limit max = 0\.53 m "
        r"\(limits\.stroke = \[0\.02, 0\.53\]\)$",
        str(stop),
    ), str(stop)
    # The motion up to the stop: the output times before it, the free fall's.
    partial = stop.partial
    np.testing.assert_array_equal(partial.time, times[times <= t_stop])
    np.testing.assert_allclose(
        partial.position[:, 2], m.height + 0.5 * m.gravity * partial.time**2, atol=1e-9
    )
    np.testing.assert_allclose(partial.position[:, :2], 0.0, atol=1e-12)
    assert np.all(partial.slider_position <= 0.53)
    # Allowed, it goes on past the limit, to the cylinder's end (0.55 m).
    with pytest.warns(upu3.LimitWarning, match=r"at t = 0\.30287960\d* s leg [ABC] slider"):
        with pytest.raises(SimulationError, match="above cylinder_length = 0.55 m") as edge:
            simulate(m, lambda t: np.zeros(3), (0.0, 1.0), times=times, allow_limits=True)
    z_edge = np.sqrt((0.55 + m.piston_length) ** 2 - d**2)
    assert abs(edge.value.time - np.sqrt(2.0 * (z_edge - m.height) / m.gravity)) < 1e-9


def test_a_universal_joint_angle_limit_ends_the_simulation_where_it_is_reached(tmp_path):
    """phi10 within +-8 deg: the falling platform turns each leg's cross about its
    (tangent) base axis, and the angle's limit is reached before the stroke's; the time is
    that of the free fall to the height where inverse kinematics gives phi10 = 8 deg
    (found here by root-finding on the pose alone, no integrator)."""
    from scipy.optimize import brentq

    m = _light_legs(tmp_path, {"phi10_deg": (-8.0, 8.0)})
    with pytest.raises(upu3.JointLimitStop, match="universal-joint angle phi10 = ") as caught:
        simulate(m, lambda t: np.zeros(3), (0.0, 1.0))

    def past_the_limit(z):
        joints = upu3.inverse_kinematics(m, [0.0, 0.0, z]).joint_position
        return float(np.degrees(joints[0, 0, 0])) - 8.0

    z_stop = brentq(past_the_limit, m.height + 1e-3, 0.97, xtol=1e-15)
    t_stop = np.sqrt(2.0 * (z_stop - m.height) / m.gravity)
    assert abs(caught.value.time - t_stop) < 1e-9, (caught.value.time, t_stop)
    assert "reaches the limit max = 8.0 deg (limits.phi10_deg = [-8.0, 8.0])" in str(caught.value)


def test_simulate_writes_the_motion_up_to_the_stop(capsys, tmp_path):
    """simulate had no -o; now it has it as solve does, and a motion that reaches a joint
    limit is written up to there, the reason on stderr, exit status 1."""
    import json

    config = write_file(tmp_path, "mine.toml", LIMITED_DESIGNER_TOML)
    forces = write_file(tmp_path, "zero.csv", "t,f_A,f_B,f_C\n0,0,0,0\n1,0,0,0\n")
    out = tmp_path / "motion.csv"
    argv = ["simulate", "--config", config, "--forces", forces, "--samples", "11"]
    status, stdout, err = run(capsys, *argv, "-o", str(out))
    assert status == 1 and stdout == ""
    lines = err.strip().splitlines()
    assert (
        lines[-1].startswith("upu3: simulate: at t = 0.30993776")
        and "stroke limit max = 0.53 m" in lines[-1]
    )
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    assert [float(row["t"]) for row in rows] == [0.0, 0.1, 0.2, 0.30000000000000004]
    assert max(float(row[f"lambda32_{leg}"]) for row in rows for leg in "ABC") <= 0.53
    # The same on standard output, and as JSON saying where and why it stopped.
    status, stdout, err = run(capsys, *argv)
    assert status == 1 and stdout == out.read_text()
    status, stdout, err = run(capsys, *argv, "--format", "json")
    assert status == 1
    stopped = json.loads(stdout)["meta"]["stopped"]
    assert abs(stopped["time"] - 0.30993776) < 1e-8 and "stroke limit" in stopped["reason"]
    # A motion within the limits: written whole, status 0.
    status, stdout, err = run(capsys, *argv, "--duration", "0.2", "-o", str(out))
    assert status == 0 and stdout == "" and len(out.read_text().splitlines()) == 12


# --- simulate from standard input and from the state solve wrote --------------------------


def stdin_of(monkeypatch, data: bytes) -> None:
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))


def test_simulate_reads_stdin(capsys, monkeypatch):
    stdin_of(monkeypatch, b"t,f_A,f_B,f_C\n0,40,40,40\n0.2,40,40,40\n")
    status, out, err = run(capsys, "simulate", "--forces", "-", "--base-axis", "tangent")
    assert status == 0, err
    rows = list(csv.DictReader(io.StringIO(out)))
    assert [float(r["t"]) for r in rows] == [0.0, 0.2]
    assert err.strip() == (
        "upu3: simulate started from the central configuration at rest (the force table has "
        "no x,y,z,vx,vy,vz columns)"
    )


@pytest.mark.slow
def test_simulate_starts_from_the_state_solve_wrote(capsys, monkeypatch):
    """The second half of the vertical example (tangent axes: the joints hold the yaw).
    From the table's first row the simulated motion ends where the prescribed one does;
    from the central configuration at rest it would leave the workspace."""
    times = ",".join(repr(float(t)) for t in np.linspace(1.5, 3.0, 151))
    status, solved, _ = run(capsys, "solve", "--base-axis", "tangent", "--times", times)
    assert status == 0
    stdin_of(monkeypatch, solved.encode())
    status, out, err = run(capsys, "simulate", "--forces", "-", "--base-axis", "tangent")
    # The solve's other columns are ignored, named in one warning (#18 item 12), nothing else.
    assert status == 0, err
    assert len(err.splitlines()) == 1 and "columns ignored ('ax', 'ay', 'az'" in err, err
    end = next(iter(reversed(list(csv.DictReader(io.StringIO(out))))))
    target = upu3.paper_motion("vertical").evaluate(np.array([3.0])).position[0]
    reached = np.array([float(end[k]) for k in "xyz"])
    # A cubic spline through forces 10 ms apart: its error moves G by ~1e-10 m here.
    np.testing.assert_allclose(reached, target, rtol=0, atol=1e-8)
    stdin_of(monkeypatch, solved.encode())
    status, out, err = run(
        capsys, "simulate", "--forces", "-", "--base-axis", "tangent", "--format", "json"
    )
    assert status == 0, err
    meta = json.loads(out)["meta"]
    start = upu3.paper_motion("vertical").evaluate(np.array([1.5]))
    np.testing.assert_allclose(meta["initial_state"]["position"], start.position[0], atol=1e-15)
    np.testing.assert_allclose(meta["initial_state"]["velocity"], start.velocity[0], atol=1e-15)


# --- a simulation that leaves the workspace gives back the motion up to there -------------


WIDE = "[geometry]\nplatform_radius = 0.35\n"


@pytest.mark.slow
def test_simulate_gives_back_the_motion_integrated_before_leaving_the_workspace(tmp_path):
    config = tmp_path / "wide.toml"
    config.write_text(WIDE)
    m = upu3.Manipulator.from_toml(config)
    motion = paper_motion("vertical", m)
    times = uniform_times(motion.duration, 61)
    forces = ForceTable(times, solve_motion(m, motion, times).force)
    with pytest.raises(SimulationError, match="leaves the workspace") as caught:
        simulate(m, forces, times=times)
    error = caught.value
    assert 1.0 < error.time < 1.2 and "leg A" in error.reason
    partial = error.partial
    assert partial.time.tolist() == times[times <= error.time].tolist()
    # The same motion, simulated only over the span the partial one covers.
    full = simulate(m, forces, t_span=(0.0, float(partial.time[-1])), times=partial.time)
    for name in ("position", "velocity", "rotation", "rotation_rate", "slider_position"):
        np.testing.assert_allclose(getattr(partial, name), getattr(full, name), atol=1e-9)
    assert np.max(np.abs(partial.rotation)) > np.radians(30)  # it did turn


def test_simulation_error_before_integrating_has_no_partial_motion():
    m = upu3.Manipulator.paper()
    forces = ForceTable(np.array([0.0, 1.0]), np.zeros((2, 3)))
    with pytest.raises(SimulationError, match="initial_state") as caught:
        simulate(m, forces, initial_state={"position": [0.0, 0.0, 5.0]})
    assert caught.value.partial is None and caught.value.time is None


@pytest.mark.slow
def test_a_table_with_part_of_the_state_says_which_columns_are_missing(capsys, tmp_path):
    """x,y,z without vx,vy,vz: the state needs all six; the message says which are there
    and which are missing (it used to say the table had none)."""
    rows = ["t,f_A,f_B,f_C,x,y,z"]
    for t in (0.0, 0.5, 1.0):
        rows.append(f"{t},-28.28,-28.28,-28.28,0.0,0.0,0.8")
    path = tmp_path / "partial.csv"
    path.write_text("\n".join(rows) + "\n")
    status = main(["simulate", "--forces", str(path), "--base-axis", "tangent"])
    err = capsys.readouterr().err
    assert status == 0, err
    assert "(the force table has x,y,z but not vx,vy,vz: the state needs all six)" in err


# --- forces beyond the limit in a force table or a callable -------------------------------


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
    # Forces that would overflow the integration from its first row: refused up front in
    # one line naming the table's line and column (not a breakdown of the integration),
    # and nothing written.
    (tmp_path / "f.csv").write_text("t,f_A,f_B,f_C\n0,1e300,1e300,1e300\n3,1e300,1e300,1e300\n")
    assert main(["simulate", "--forces", "f.csv"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1, err
    assert "f.csv: line 2, column f_A: the forces are too large" in err, err
    assert "beyond 1e+13 N" in err and "Traceback" not in err
    assert os.listdir(tmp_path) == ["f.csv"]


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


# --- a bound on the integrator's steps ----------------------------------------------------


def _holding_table(span: float, source: str | None = None) -> ForceTable:
    from upu3.io.forcetable import parse_force_table

    m = upu3.Manipulator.paper()
    weight = upu3.solve_motion(m, upu3.paper_motion("vertical", m), [0.0]).force[0]
    rows = "".join(f"{t!r},{','.join(repr(float(f)) for f in weight)}\n" for t in (0.0, span))
    return parse_force_table("t,f_A,f_B,f_C\n" + rows, source or "forces")


def test_a_huge_span_fails_at_the_step_bound():
    # The bound, not the clock, is what is checked: the message names the 30 steps.
    with pytest.raises(upu3.SimulationError) as caught:
        upu3.simulate(upu3.Manipulator.paper(), _holding_table(1e300), max_steps=30)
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


@pytest.mark.slow
def test_failures_inside_simulate_say_the_time_not_a_sample():
    with pytest.raises(upu3.SimulationError) as caught:
        upu3.simulate(upu3.Manipulator.paper(), lambda t: np.zeros(3), (0.0, 3.0))
    message = str(caught.value)
    assert re.match(
        r"at t = [0-9.]+ s the simulated motion leaves the workspace: position = ", message
    )
    assert "sample" not in message and "position[" not in message
