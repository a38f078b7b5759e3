"""The command line: solve, reproduce, config, and one-line errors."""

from __future__ import annotations

import csv
import io
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.app.cli import main


def test_solve_csv_columns_and_values(capsys):
    status, out, err = run(capsys, "solve", "--case", "horizontal", "--times", "0,1.5,3")
    assert status == 0 and err == ""
    rows = list(csv.DictReader(io.StringIO(out)))
    header = out.splitlines()[0].split(",")
    assert header[:4] == ["t", "x", "y", "z"]
    for name in ("lambda32_A", "v32_B", "phi10_C", "f_A", "f_B", "f_C", "P_A", "P_B", "P_C"):
        assert name in header
    assert [float(r["t"]) for r in rows] == [0.0, 1.5, 3.0]
    # Reference values (docs/theory.md#reference-values) at t = 3 s (four significant figures).
    np.testing.assert_allclose(
        [float(rows[2][f"f_{leg}"]) for leg in "ABC"], (-36.39, -35.58, -10.43), rtol=6e-4
    )
    # full precision: the CSV holds the library's floats exactly
    result = upu3.solve_motion(upu3.Manipulator.paper(), upu3.paper_motion("horizontal"), [1.5])
    assert float(rows[1]["f_A"]) == result.force[0, 0]
    assert float(rows[1]["P_C"]) == result.power[0, 2]


def test_solve_json_and_amplitude(capsys):
    status, out, _ = run(
        capsys,
        "solve",
        "--amplitude",
        "0.02,-0.01,0.05",
        "--duration",
        "2",
        "--samples",
        "5",
        "--format",
        "json",
    )
    assert status == 0
    document = json.loads(out)
    assert document["meta"]["motion"]["amplitude"] == [0.02, -0.01, 0.05]
    assert document["units"]["f_A"] == "N" and document["units"]["P_A"] == "W"
    assert document["columns"]["t"] == [0.0, 0.5, 1.0, 1.5, 2.0]


def test_solve_other_manipulator_from_toml(capsys, tmp_path):
    config = tmp_path / "m.toml"
    config.write_text("[mass]\nplatform = 8.0\n[geometry]\nheight = 0.9\n")
    status, out, _ = run(capsys, "solve", "--config", str(config), "--times", "0")
    assert status == 0
    row = next(csv.DictReader(io.StringIO(out)))
    assert float(row["z"]) == 0.9
    m = upu3.Manipulator(platform_mass=8.0, height=0.9)
    expected = upu3.solve_motion(m, upu3.paper_motion("vertical", m), [0.0]).force[0, 0]
    assert float(row["f_A"]) == expected


def test_config_round_trip(capsys, tmp_path):
    status, out, _ = run(capsys, "config")
    assert status == 0
    path = tmp_path / "paper.toml"
    path.write_text(out)
    assert upu3.Manipulator.from_toml(path) == upu3.Manipulator.paper()


def test_reproduce_writes_figures_tables_and_summary(paper_reproduction):
    """``upu3 reproduce --samples 31``, the run the tests share (tests/conftest.py)."""
    out_dir, status = paper_reproduction.folder, paper_reproduction.status
    out, err = paper_reproduction.out, paper_reproduction.err
    assert status == 0, err
    names = sorted(p.name for p in out_dir.iterdir())
    for number, case, quantity in (
        (2, "vertical", "force"),
        (3, "vertical", "power"),
        (4, "horizontal", "force"),
        (5, "horizontal", "power"),
    ):
        for suffix in ("png", "svg"):
            path = out_dir / f"fig{number}_{case}_{quantity}.{suffix}"
            assert path.stat().st_size > 1000
    for extra in ("fig6_yaw_moment", "fig7_tangent_axes_force"):
        assert (out_dir / f"{extra}.png").stat().st_size > 1000
        assert (out_dir / f"{extra}.svg").stat().st_size > 1000
    assert "tangent_vertical.csv" in names and "tangent_horizontal.csv" in names
    assert "vertical.csv" in names and "horizontal.csv" in names and "summary.csv" in names
    assert not [n for n in names if n.startswith(".")]  # no temporary files left
    svg = (out_dir / "fig2_vertical_force.svg").read_text()
    assert "Fig. 2. Input forces of the three actuators, vertical motion (example 1)" in svg
    assert "peak |f| [N]" in out and "work [J]" in out
    table = list(csv.DictReader(io.StringIO((out_dir / "vertical.csv").read_text())))
    assert len(table) == 31


BAD = [
    (["solve", "--times", "0,a"], "--times"),
    (["solve", "--times", "0,2,1"], "--times"),
    (["solve", "--times", "0,4"], "outside the motion"),
    (["solve", "--case", "diagonal"], "--case"),
    (["solve", "--amplitude", "0.1,0.2"], "--amplitude"),
    (["solve", "--amplitude", "0,0,nan"], "--amplitude"),
    (["solve", "--amplitude", "0,0,2"], "leg A"),
    (["solve", "--duration", "-1"], "--duration"),
    (["solve", "--samples", "1"], "--samples"),
    (["solve", "--samples", "x"], "--samples"),
    (["solve", "--method", "euler"], "--method"),
    (["solve", "--format", "xml"], "--format"),
    (["solve", "--config", "/nonexistent/m.toml"], "no such file"),
    (["solve", "--times", "0", "--samples", "3"], "not allowed with"),
    (["frobnicate"], "invalid choice"),
]


@pytest.mark.parametrize(("argv", "needle"), BAD)
def test_bad_options_give_one_line(capsys, argv, needle):
    status, out, err = run(capsys, *argv)
    assert status == 2
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("upu3: error:") and needle in err
    assert "Traceback" not in err


def test_bad_config_values_are_named(capsys, tmp_path):
    for text, needle in (
        ("[geometry]\nbase_radus = 0.6\n", "did you mean 'base_radius'"),
        ("[geometry]\nheight = -0.8\n", "geometry.height = -0.8"),
        ("[mass]\npiston = 'heavy'\n", "mass.piston = 'heavy'"),
        ("[inertia]\ncylinder = [0.01, 0.325]\n", "inertia.cylinder"),
        ("[inertia]\ncylinder = [0.3, 0.01, 0.01]\nreference = 'com'\n", "triangle"),
        ("[geometry\n", "invalid TOML"),
    ):
        path = tmp_path / "bad.toml"
        path.write_text(text)
        status, _, err = run(capsys, "solve", "--config", str(path))
        assert status == 2 and needle in err and len(err.strip().splitlines()) == 1, err


def test_failed_reproduce_creates_no_folder(capsys, tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[geometry]\nheight = 0\n")
    out_dir = tmp_path / "results"
    status, _, err = run(capsys, "reproduce", "--config", str(path), "--out", str(out_dir))
    assert status == 2 and "height" in err
    assert not out_dir.exists()
    assert list(tmp_path.iterdir()) == [path]


def test_console_script_runs():
    completed = subprocess.run(
        [sys.executable, "-m", "upu3", "solve", "--times", "0,3"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert completed.returncode == 0, completed.stderr
    assert completed.stdout.startswith("t,x,y,z,")


def test_solve_reports_yaw_moment_and_reactions(capsys):
    status, out, _ = run(capsys, "solve", "--case", "vertical", "--times", "0")
    assert status == 0
    row = next(csv.DictReader(io.StringIO(out)))
    # docs/theory.md#reference-values
    np.testing.assert_allclose(float(row["M_yaw"]), 6.100, rtol=1e-4)
    assert float(row["M_hold_x"]) == 0.0 and float(row["M_hold_y"]) == 0.0
    for name in ("F1x_A", "M1z_B", "F32y_C", "M32x_A", "F4z_B", "M4y_C", "C_A"):
        assert name in row
    status, out, _ = run(capsys, "solve", "--base-axis", "tangent", "--times", "0")
    row = next(csv.DictReader(io.StringIO(out)))
    assert float(row["M_yaw"]) == 0.0
    assert abs(float(row["C_A"])) > 0.1  # the joints carry the moment instead


def test_joint_axes_from_toml(capsys, tmp_path):
    path = tmp_path / "tsai.toml"
    path.write_text('[joints]\nbase_axis = "tangent"\n')
    assert upu3.Manipulator.from_toml(path).base_axis == "tangent"
    status, out, _ = run(capsys, "config", "--config", str(path))
    assert status == 0 and 'base_axis = "tangent"' in out
    path.write_text(
        "[joints]\nbase_axis = [[0.0, 1.0, 0.0], [-0.8660254037844386, -0.5, 0.0],"
        " [0.8660254037844386, -0.5, 0.0]]\n"
    )
    explicit = upu3.Manipulator.from_toml(path)
    np.testing.assert_allclose(
        explicit.base_axis_vectors,
        upu3.Manipulator(base_axis="tangent").base_axis_vectors,
        atol=1e-15,
    )
    status, out, _ = run(capsys, "config", "--config", str(path))
    (tmp_path / "again.toml").write_text(out)
    assert upu3.Manipulator.from_toml(tmp_path / "again.toml") == explicit
    for text, needle in (
        ('[joints]\nbase_axis = "radial"\n', "joints.base_axis = 'radial'"),
        ("[joints]\nbase_axis = [[0, 0, 1]]\n", "three"),
        ("[joints]\nbase_axis = [[0, 0, 0], [0, 0, 1], [0, 0, 1]]\n", "must not be zero"),
        ("[joints]\nbase_axes = 'vertical'\n", "did you mean 'base_axis'"),
    ):
        path.write_text(text)
        status, _, err = run(capsys, "solve", "--config", str(path))
        assert status == 2 and needle in err and len(err.strip().splitlines()) == 1, err
    status, _, err = run(capsys, "solve", "--base-axis", "diagonal")
    assert status == 2 and "--base-axis" in err


@pytest.mark.parametrize(
    "argv",
    [
        ("solve", "--case", "combined", "--samples", "3"),
        ("solve", "--case", "vertical", "--samples", "3", "--format", "json"),
        ("size", "--case", "vertical", "--samples", "3"),
    ],
)
def test_a_command_calls_the_solver_from_its_run(capsys, argv):
    """main -> the command's run -> the library's solve: at most 3 upu3 frames from main
    to the first frame of upu3.dynamics (no app or io layer between the command and the
    computation, which pulls the library's chunks itself)."""
    from pathlib import Path

    package = Path(upu3.__file__).parent
    app = str(package / "app")
    entry = upu3.solve_motion.__code__.co_filename  # the module of the public solves
    entered = []

    def upu3_depth(frame) -> int:
        depth = 0
        while frame is not None:
            depth += frame.f_code.co_filename.startswith(str(package))
            frame = frame.f_back
        return depth

    def profile(frame, event, arg):
        caller = frame.f_back
        if event == "call" and frame.f_code.co_filename == entry and caller is not None:
            where = caller.f_code.co_filename
            if where != entry and not where.startswith(str(package / "dynamics")):
                entered.append((upu3_depth(frame), where, frame.f_code.co_name))

    sys.setprofile(profile)
    try:
        status, out, err = run(capsys, *argv)
    finally:
        sys.setprofile(None)
    assert status == 0, err
    assert entered, "the solve was not seen"
    # Entered from the command alone (not from io, say), 3 frames under main at most.
    assert all(where.startswith(app) and depth <= 3 for depth, where, _ in entered), entered


def test_the_parser_overrides_no_private_member_of_argparse():
    """Parser works through argparse's public methods (print_help, print_usage, exit,
    add_argument, parse_known_args), so that a Python release that changes argparse's
    internals cannot change its messages; negative-number values are joined to their
    option (``--amplitude=-0.1,0,0``) instead of replacing argparse's matcher."""
    import argparse

    from upu3.app.arguments import Parser

    ours = {name for name in vars(Parser) if name.startswith("_") and not name.startswith("__")}
    assert not {name for name in ours if hasattr(argparse.ArgumentParser, name)}
    plain = argparse.ArgumentParser(prog="x")
    assert vars(Parser(prog="x")).keys() - vars(plain).keys() == {"known_actions"}
    parser = Parser(prog="x")
    parser.add_argument("--amplitude")
    group = parser.add_mutually_exclusive_group()
    group.add_argument("--times")
    args = parser.parse_args(["--amplitude", "-0.1,0,0", "--times", "-.5,1"])
    assert (args.amplitude, args.times) == ("-0.1,0,0", "-.5,1")


# --- negative numbers are values, an empty --config, no abbreviations ---------------------


@pytest.mark.parametrize(
    "amplitude", ["-0.1,0,0", "-0.01,-0.01,-0.01", "-.02,0.01,-1e-2", "-0.04,0,0.02"]
)
def test_negative_amplitudes_need_no_equals_sign(capsys, amplitude):
    status, out, err = run(capsys, "solve", "--amplitude", amplitude, "--times", "0,1.5")
    assert status == 0, err
    rows = list(csv.DictReader(io.StringIO(out)))
    expected = np.array([float(v) for v in amplitude.split(",")])
    start = upu3.Manipulator.paper().central_position
    # eq. (4): G moves by 2 x* (x* is half the travel): at t = T/2 it is x* from the start;
    # z* > 0 is up, and z0 points down.
    reached = np.array([float(rows[1][k]) for k in "xyz"])
    np.testing.assert_allclose(reached - start, expected * [1, 1, -1], atol=1e-15)


def test_negative_times_are_refused_as_outside_the_motion(capsys):
    status, out, err = run(capsys, "solve", "--times", "-1,0")
    one_line_error(status, out, err)
    assert "--times: t = -1.0 s is outside the motion" in err
    status, out, err = run(capsys, "check", "--times", "-0.5")
    one_line_error(status, out, err)
    assert "t = -0.5 s" in err


def test_negative_simulate_times_are_values(capsys, tmp_path):
    table = tmp_path / "f.csv"
    table.write_text("t,f_A,f_B,f_C\n0,1,1,1\n1,1,1,1\n")
    status, out, err = run(capsys, "simulate", "--forces", str(table), "--times", "-1,0")
    one_line_error(status, out, err)
    assert "--times" in err and "expected one argument" not in err


@pytest.mark.parametrize("command", ["solve", "check", "config", "verify"])
def test_empty_config_is_refused(capsys, command):
    status, out, err = run(capsys, command, "--config", "")
    one_line_error(status, out, err)
    assert "--config ''" in err and "empty file name" in err


@pytest.mark.parametrize(
    ("argv", "needle"),
    [
        (
            ["solve", "--duraton", "3"],
            "upu3 solve: unrecognized argument --duraton; did you mean --duration?",
        ),
        (["solve", "--dur", "3"], "unrecognized argument --dur; did you mean --duration?"),
        (["solve", "--ampl=0,0,0.1"], "unrecognized argument --ampl; did you mean --amplitude?"),
        (["check", "--strct"], "upu3 check: unrecognized argument --strct; did you mean --strict?"),
        (["simulate", "--force", "f.csv"], "did you mean --forces?"),
        (["--verbos", "solve"], "upu3: unrecognized argument --verbos; did you mean --verbose?"),
        (["solve", "stray"], "unrecognized argument stray"),
    ],
)
def test_unknown_options_suggest_the_nearest(capsys, argv, needle):
    status, out, err = run(capsys, *argv)
    one_line_error(status, out, err)
    assert needle in err, err


def test_amplitude_help_says_half_the_travel(capsys):
    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "the amplitude is half the travel" in out


@pytest.mark.parametrize(
    ("argv", "hint"),
    [
        (["solv"], "; did you mean 'solve'?"),
        (["exprt"], "; did you mean 'export'?"),
        (["solve", "--case", "vertcal"], "; did you mean 'vertical'?"),
    ],
)
def test_mistyped_commands_and_choices_suggest_the_nearest(capsys, argv, hint):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.rstrip().endswith(hint)


@pytest.mark.slow
def test_results_are_bit_for_bit_deterministic(tmp_path):
    """The same bytes under two hash seeds (a process each: the seed is fixed at start),
    both methods in each process."""
    code = (
        "import sys\n"
        "from upu3.app.cli import main\n"
        "for method in ('recursive', 'lagrange'):\n"
        "    argv = ['solve', '--case', 'combined', '--samples', '40', '--format', 'json']\n"
        "    assert main([*argv, '--method', method]) == 0\n"
        "    sys.stdout.write('\\n--- next method ---\\n')\n"
    )
    outputs = []
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        done = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, env=env, check=True
        )
        recursive, lagrange, rest = done.stdout.split(b"\n--- next method ---\n")
        assert recursive.startswith(b"{") and lagrange.startswith(b"{") and rest == b""
        assert recursive != lagrange
        outputs.append(done.stdout)
    assert outputs[0] == outputs[1]
