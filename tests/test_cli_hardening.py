"""The command line's hardening: negative values, empty and mistyped options, check's
warnings and --strict, force tables read as CSV (quoted, streamed, from stdin), the
initial state of simulate, and the reports of reproduce and verify."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest

import upu3
from upu3.cli import STRICT_FAILURE, main


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def one_line_error(status, out, err):
    assert status == 2, err
    assert out == ""
    assert len(err.strip().splitlines()) == 1, err
    assert err.startswith("upu3: error:") and "Traceback" not in err


# --- item 18: negative numbers are values ----------------------------------------------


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


# --- item 19: an empty --config is refused ---------------------------------------------


@pytest.mark.parametrize("command", ["solve", "check", "config", "verify"])
def test_empty_config_is_refused(capsys, command):
    status, out, err = run(capsys, command, "--config", "")
    one_line_error(status, out, err)
    assert "--config ''" in err and "empty file name" in err


# --- item 20: no abbreviations; the nearest option and key are suggested --------------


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


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[mass]\ncylinder_mass = 2.0\n", "did you mean 'mass.cylinder'?"),
        ("[geometry]\ncylinder_mass = 2.0\n", "did you mean 'mass.cylinder'?"),
        ("[mass]\ncylinder_length = 0.5\n", "did you mean 'geometry.cylinder_length'?"),
        ("[geometry]\ngravity = 9.81\n", "did you mean 'environment.gravity'?"),
        ("[mass]\nplatform_mass = 9.0\n", "did you mean 'mass.platform'?"),
        ("[inertia]\ncylinder_inertia = [1, 1, 1]\n", "did you mean 'inertia.cylinder'?"),
        ("[mass]\nbase_axis = 'tangent'\n", "did you mean 'joints.base_axis'?"),
        ("[mass]\ncylinder_mas = 2.0\n", "did you mean 'mass.cylinder'?"),
        ("[geometry]\nbase_radus = 0.6\n", "did you mean 'base_radius'?"),
    ],
)
def test_config_keys_are_suggested_by_meaning(capsys, tmp_path, text, needle):
    path = tmp_path / "m.toml"
    path.write_text(text)
    status, out, err = run(capsys, "solve", "--config", str(path))
    one_line_error(status, out, err)
    assert needle in err, err


# --- item 23: check counts, warns like solve, and --strict ----------------------------


def test_check_counts_one_sample(capsys):
    status, out, _ = run(capsys, "check", "--times", "0")
    assert status == 0
    assert "1 sample at t = 0 s" in out and "1 samples" not in out
    status, out, _ = run(capsys, "check", "--samples", "3")
    assert "3 samples over [0, 3] s" in out


def test_check_gives_the_warnings_of_solve(capsys):
    options = ("--amplitude", "0.1,0,0", "--times", "0,1.5", "--condition-limit", "2")
    status, _, solve_err = run(capsys, "solve", *options)
    assert status == 0
    assert "gimbal lock" in solve_err
    status, _, check_err = run(capsys, "check", *options)
    assert status == 0
    assert check_err == solve_err


def test_check_strict_fails_when_the_platform_is_free(capsys):
    status, out, err = run(capsys, "check", "--times", "0,1", "--strict")
    assert status == STRICT_FAILURE != 0
    assert "rotate about z0" in out
    assert err.strip() == (
        "upu3: check --strict: the platform has a free motion at 2 of 2 samples, first at t = 0 s"
    )
    status, out, err = run(capsys, "check", "--times", "0,1")
    assert status == 0 and err == ""
    status, out, err = run(capsys, "check", "--base-axis", "tangent", "--samples", "5", "--strict")
    assert status == 0 and err == "", err
