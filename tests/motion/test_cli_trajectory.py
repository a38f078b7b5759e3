"""``--trajectory FILE`` on the command line: every kind, TOML and CSV, the default
sample times, a model file with a [trajectory] beside it, and the one-line mistakes."""

from __future__ import annotations

import csv
import fractions
import io
import json
import os
import threading
import warnings

import numpy as np
import pytest
from conftest import DESIGNER_TOML, LIMITED_DESIGNER_TOML, one_line_error, run, write_file

import upu3

PAPER = upu3.Manipulator.paper()

WAYPOINTS = """[trajectory]
kind = "waypoints"
points = [[0.0, 0.0, 0.8], [0.05, 0.0, 0.75], [0.0, 0.05, 0.85]]
durations = [1.0, 1.5]
"""
HELIX = """[trajectory]
kind = "helix"
center = [0.0, 0.0, 0.8]
radius = 0.04
turns = 1
rise = -0.05
duration = 2.0
"""
COSINE = """[trajectory]
kind = "cosine"
case = "combined"
duration = 2.5
"""


def _columns(out: str) -> dict[str, np.ndarray]:
    rows = list(csv.reader(io.StringIO(out)))
    return {name: np.array([float(r[k]) for r in rows[1:]]) for k, name in enumerate(rows[0])}


def _forces(motion, times, manipulator=PAPER):
    return upu3.solve_motion(manipulator, motion, times, reactions=False).force


def _table_csv(times, with_derivatives):
    s = upu3.paper_motion("horizontal", PAPER).evaluate(times)
    header = "t,x,y,z" + (",vx,vy,vz,ax,ay,az" if with_derivatives else "")
    arrays = [s.position] + ([s.velocity, s.acceleration] if with_derivatives else [])
    values = np.column_stack([s.time, *arrays])
    return header + "\n" + "".join(",".join(map(repr, row.tolist())) + "\n" for row in values)


@pytest.mark.parametrize(
    ("text", "duration"), [(WAYPOINTS, 2.5), (HELIX, 2.0), (COSINE, 2.5)], ids=str
)
def test_toml_trajectory_solves_at_301_samples_by_default(capsys, tmp_path, text, duration):
    path = tmp_path / "motion.toml"
    path.write_text(text)
    status, out, err = run(
        capsys, "solve", "--trajectory", str(path), "--columns", "t,x,f_A,f_B,f_C"
    )
    assert status == 0 and err == ""
    columns = _columns(out)
    # linspace, but k * duration / 300 where it is a decimal: the double of that decimal
    # (0.3, not linspace's 0.30000000000000004)
    expected = np.linspace(0.0, duration, 301)
    for k in range(301):
        exact = fractions.Fraction(duration) * k / 300
        if 10**20 % exact.denominator == 0:
            expected[k] = float(exact)
    np.testing.assert_array_equal(columns["t"], expected)
    motion = upu3.load_trajectory(path, PAPER)
    forces = np.column_stack([columns[f"f_{leg}"] for leg in "ABC"])
    np.testing.assert_array_equal(forces, _forces(motion, columns["t"]))
    # --samples and --times are taken when given.
    status, out, _ = run(
        capsys, "solve", "--trajectory", str(path), "--samples", "4", "--columns", "t"
    )
    np.testing.assert_allclose(_columns(out)["t"], np.linspace(0.0, duration, 4))
    status, out, _ = run(
        capsys, "solve", "--trajectory", str(path), "--times", "0,1", "--columns", "t"
    )
    np.testing.assert_array_equal(_columns(out)["t"], [0.0, 1.0])


@pytest.mark.parametrize("with_derivatives", [True, False])
def test_csv_table_is_sampled_at_its_own_rows(capsys, tmp_path, with_derivatives):
    times = np.concatenate([np.linspace(0.0, 1.0, 11), np.linspace(1.25, 3.0, 8)])
    path = tmp_path / "motion.csv"
    path.write_text(_table_csv(times, with_derivatives))
    status, out, err = run(
        capsys, "solve", "--trajectory", str(path), "--columns", "t,x,vx,f_A,f_B,f_C"
    )
    assert status == 0 and err == ""
    columns = _columns(out)
    np.testing.assert_array_equal(columns["t"], times)
    cosine = upu3.paper_motion("horizontal", PAPER)
    forces = np.column_stack([columns[f"f_{leg}"] for leg in "ABC"])
    if with_derivatives:  # used as they are: the cosine motion's forces
        np.testing.assert_allclose(forces, _forces(cosine, times), rtol=0, atol=1e-9)
    else:  # the spline's derivatives on 19 uneven rows: the forces to 0.1 % of their size
        np.testing.assert_allclose(forces, _forces(cosine, times), rtol=0, atol=0.03)
    status, out, _ = run(
        capsys, "solve", "--trajectory", str(path), "--samples", "3", "--columns", "t"
    )
    np.testing.assert_array_equal(_columns(out)["t"], [0.0, 1.5, 3.0])


def test_table_named_in_a_toml_file_relative_to_it(capsys, tmp_path):
    folder = tmp_path / "runs"
    folder.mkdir()
    (folder / "rows.csv").write_text(_table_csv(np.linspace(0, 3, 7), True))
    (folder / "table.toml").write_text('[trajectory]\nkind = "table"\nfile = "rows.csv"\n')
    status, out, _ = run(
        capsys, "solve", "--trajectory", str(folder / "table.toml"), "--columns", "t"
    )
    assert status == 0
    np.testing.assert_array_equal(_columns(out)["t"], np.linspace(0, 3, 7))


def test_metadata_records_the_trajectory(capsys, tmp_path):
    path = tmp_path / "helix.toml"
    path.write_text(HELIX)
    status, out, _ = run(
        capsys,
        "solve",
        "--trajectory",
        str(path),
        "--samples",
        "3",
        "--format",
        "json",
        "--columns",
        "t",
    )
    meta = json.loads(out)["meta"]
    assert meta["case"] == "helix"
    assert meta["motion"] == upu3.load_trajectory(path).to_dict()
    assert meta["motion"] == {
        "kind": "helix",
        "center": [0.0, 0.0, 0.8],
        "radius": 0.04,
        "turns": 1.0,
        "rise": -0.05,
        "duration": 2.0,
    }
    status, out, _ = run(
        capsys, "solve", "--case", "vertical", "--samples", "2", "--format", "json"
    )
    assert json.loads(out)["meta"]["motion"]["kind"] == "cosine"


def test_model_file_with_a_trajectory_beside_it(capsys, tmp_path):
    path = tmp_path / "both.toml"
    path.write_text(
        "[geometry]\nheight = 0.85\n[mass]\nplatform = 6.0\n\n" + WAYPOINTS.replace("0.8]", "0.85]")
    )
    status, out, err = run(
        capsys,
        "solve",
        "--config",
        str(path),
        "--trajectory",
        str(path),
        "--columns",
        "t,f_A,f_B,f_C",
    )
    assert status == 0 and err == ""
    m = upu3.Manipulator.from_toml(path)
    assert m.height == 0.85 and m.platform_mass == 6.0
    columns = _columns(out)
    forces = np.column_stack([columns[f"f_{leg}"] for leg in "ABC"])
    np.testing.assert_array_equal(forces, _forces(upu3.load_trajectory(path, m), columns["t"], m))
    # The same file without --config would leave its model out: refused, not ignored.
    one_line_error(*run(capsys, "solve", "--trajectory", str(path)))
    status, out, err = run(capsys, "solve", "--trajectory", str(path))
    assert "holds the model's section(s) [geometry], [mass]; give --config" in err
    # `config` and `check` read the model file as usual.
    status, out, _ = run(capsys, "config", "--config", str(path))
    assert status == 0 and "height = 0.85" in out


def test_check_takes_a_trajectory(capsys, tmp_path):
    path = tmp_path / "motion.toml"
    path.write_text(WAYPOINTS)
    status, out, err = run(capsys, "check", "--trajectory", str(path))
    assert status == 0
    assert "motion: waypoints, 301 samples over [0, 2.5] s" in out


@pytest.mark.parametrize(
    ("argv", "expected"),
    [
        (["--duration", "2"], "--duration 2.0 with --trajectory"),
        (["--case", "vertical"], "argument --case: not allowed with argument --trajectory"),
        (["--amplitude", "0,0,0.1"], "not allowed with argument --trajectory"),
    ],
)
def test_usage_errors(capsys, tmp_path, argv, expected):
    path = tmp_path / "motion.toml"
    path.write_text(WAYPOINTS)
    status, out, err = run(capsys, "solve", "--trajectory", str(path), *argv)
    one_line_error(status, out, err)
    assert expected in err


@pytest.mark.parametrize(
    ("name", "text", "expected"),
    [
        (
            "bad.toml",
            WAYPOINTS.replace("[1.0, 1.5]", "[1.0, 0]"),
            "trajectory.durations[1] = 0: must",
        ),
        (
            "far.toml",
            WAYPOINTS.replace("0.85]]", "0.85], [0.5, -0.8, 1.0]]").replace("1.5]", "1.5, 1]"),
            "trajectory.points[3] = [0.5, -0.8, 1.0]: out of reach: leg B",
        ),
        ("kind.toml", '[trajectory]\nkind = "spiral"\n', "trajectory.kind = 'spiral': unknown"),
        ("none.toml", "[geometry]\n", "no [trajectory] table"),
        (
            "rows.csv",
            "t,x,y,z\n0,0,0,0.8\n0.2,0,0,0.8\n0.1,0,0,0.8\n0.3,0,0,0.8\n0.4,0,0,0.8\n0.5,0,0,0.8\n",
            "rows.csv: trajectory table row 3 (line 4): t = 0.1 s after 0.2 s: times must increase",
        ),
    ],
)
def test_bad_trajectory_files_are_one_line(capsys, tmp_path, name, text, expected):
    path = tmp_path / name
    path.write_text(text)
    status, out, err = run(capsys, "solve", "--trajectory", str(path))
    one_line_error(status, out, err)
    assert expected in err, err


def test_missing_or_empty_trajectory_file(capsys, tmp_path):
    status, out, err = run(capsys, "solve", "--trajectory", str(tmp_path / "nowhere.toml"))
    one_line_error(status, out, err)
    assert "--trajectory" in err and "no such file" in err
    status, out, err = run(capsys, "solve", "--trajectory", "")
    one_line_error(status, out, err)
    assert "--trajectory '': empty file name" in err


def test_a_helix_leaving_the_workspace_names_leg_and_time(capsys, tmp_path):
    path = tmp_path / "wide.toml"
    path.write_text(HELIX.replace("radius = 0.04", "radius = 1.0"))
    status, out, err = run(
        capsys, "solve", "--trajectory", str(path), "-o", str(tmp_path / "out.csv")
    )
    one_line_error(status, out, err)
    assert "at t = 0.34 s (sample 51): leg C cannot reach it" in err
    assert "--amplitude" not in err  # the amplitude hint is for eq. (4) only
    assert not (tmp_path / "out.csv").exists()


def test_a_csv_table_by_its_header_from_a_stream(capsys, tmp_path):
    """Not named *.csv (a FIFO of the shell's <(...), say): read as CSV when its first line
    is a header t,...; else as TOML."""
    times = np.linspace(0.0, 3.0, 7)
    fifo = tmp_path / "rows"
    os.mkfifo(fifo)
    writer = threading.Thread(target=fifo.write_text, args=(_table_csv(times, True),))
    writer.start()
    status, out, err = run(capsys, "solve", "--trajectory", str(fifo), "--columns", "t")
    writer.join()
    assert status == 0, err
    np.testing.assert_array_equal(_columns(out)["t"], times)
    named = tmp_path / "motion.cfg"
    named.write_text("# a helix\n" + HELIX)
    status, out, err = run(capsys, "solve", "--trajectory", str(named), "--samples", "2")
    assert status == 0, err


def test_a_solve_csv_fed_back_as_trajectory_gives_the_same_forces(capsys, tmp_path):
    """#18 item 12: every column of a `upu3 solve` CSV but t, x..az is ignored (one
    warning naming them); its positions, velocities and accelerations are the motion, so
    the forces at the same times are the same, to the bit."""
    first = tmp_path / "first.csv"
    status, _, err = run(capsys, "solve", "--samples", "31", "-o", str(first))
    assert status == 0, err
    status, out, err = run(
        capsys, "solve", "--trajectory", str(first), "--samples", "31", "--columns", "t,f_A,f_B,f_C"
    )
    assert status == 0, err
    warnings = [line for line in err.splitlines() if line.startswith("upu3: warning:")]
    assert len(warnings) == 1, err
    assert "columns ignored ('phi10_A'" in warnings[0] and "trajectory table uses" in warnings[0]
    before, after = _columns(first.read_text()), _columns(out)
    for name in ("t", "f_A", "f_B", "f_C"):
        np.testing.assert_array_equal(after[name], before[name])


def test_a_misspelt_trajectory_column_is_refused_with_a_suggestion(capsys, tmp_path):
    path = tmp_path / "m.csv"
    path.write_text(_table_csv(np.linspace(0, 3, 7), True).replace("vx,", "vx_,", 1))
    status, out, err = run(capsys, "solve", "--trajectory", str(path))
    one_line_error(status, out, err)
    assert "unknown column 'vx_'; did you mean 'vx'?" in err


@pytest.mark.slow
@pytest.mark.parametrize("command", ["solve", "check", "size", "plot", "animate"])
def test_a_cosine_file_that_does_not_fit_is_named_and_answered_as_amplitude_is(
    capsys, tmp_path, command
):
    """A kind = "cosine" file out of reach got the bare pose (position[122] = ...: leg A
    cannot reach it), where --amplitude and --case say what fits: now the same words,
    naming the file, in every command; the amplitude suggested, written into the file,
    runs."""
    import re

    config = write_file(tmp_path, "mine.toml", LIMITED_DESIGNER_TOML)
    path = write_file(
        tmp_path, "pick.toml", '[trajectory]\nkind = "cosine"\namplitude = [0.05, 0.05, 0.15]\n'
    )
    extra = {"plot": ["--out", str(tmp_path / "figs")], "animate": ["-o", str(tmp_path / "a.gif")]}
    argv = [command, "--config", config, *extra.get(command, [])]
    status, out, err = run(capsys, *argv, "--trajectory", path)
    one_line_error(status, out, err)
    assert (
        f'--trajectory {path} (kind = "cosine", x* = y* = 0.05 m, z* = 0.15 m) does not fit ' in err
    )
    assert "leg A cannot reach it" in err
    suggested = re.search(
        r"the manipulator follows amplitude = \[(.*)\] in its \[trajectory\]$", err.strip()
    )
    assert suggested, err
    status, out, given = run(capsys, *argv, "--amplitude", "0.05,0.05,0.15")
    one_line_error(status, out, given)
    # The same words, the same amplitude, for --amplitude.
    assert "(x* = y* = 0.05 m, z* = 0.15 m) does not fit this manipulator: " in given
    assert given.strip().endswith(
        f"the manipulator follows --amplitude {suggested.group(1).replace(', ', ',')}"
    )
    if command == "solve":
        write_file(
            tmp_path,
            "pick.toml",
            f'[trajectory]\nkind = "cosine"\namplitude = [{suggested.group(1)}]\n',
        )
        status, out, err = run(capsys, *argv, "--trajectory", path, "--samples", "3001")
        assert status == 0 and err == "", err
        # Beside the model in the --config file: named by --config.
        both = write_file(
            tmp_path,
            "both.toml",
            LIMITED_DESIGNER_TOML + '[trajectory]\nkind = "cosine"\ncase = "combined"\n',
        )
        status, out, err = run(capsys, "solve", "--config", both)
        assert status == 2 and out == ""
        assert f'upu3: error: --config {both} (kind = "cosine", x* = y* = 0.05 m' in err
        assert err.strip().endswith(
            f"the manipulator follows amplitude = [{suggested.group(1)}] in its [trajectory]"
        )


# --- the designer's trajectories: a file's [trajectory], entries out of reach -------------


# a helix the paper's manipulator follows (G about its central pose, 0.8 m below the base)
PAPER_HELIX = """[trajectory]
kind = "helix"
center = [0.0, 0.0, 0.8]
radius = 0.04
turns = 1
rise = 0.03
duration = 2.0
"""


def test_config_file_trajectory_is_not_silently_ignored(capsys, tmp_path):
    both = write_file(tmp_path, "both.toml", "[geometry]\nheight = 0.8\n" + PAPER_HELIX)
    status, out, err = run(capsys, "size", "--config", both)
    # QA finding 1: with no motion option the file's own [trajectory] is the motion, and
    # that is said; an explicit motion option overrides it.
    assert status == 0, err
    assert f"the motion is the [trajectory] of --config {both}" in err
    expected = run(capsys, "size", "--config", both, "--trajectory", both)
    assert expected[0] == 0, expected[2]
    assert out == expected[1]
    status, other, err = run(capsys, "size", "--config", both, "--case", "vertical")
    assert status == 0 and other != out and "[trajectory]" not in err


def test_config_file_trajectory_typo_is_reported(capsys, tmp_path):
    config = write_file(tmp_path, "typo.toml", '[trajectory]\nkind = "helx"\n')
    status, out, err = run(capsys, "size", "--config", config, "--amplitude", "0,0,0.01")
    one_line_error(status, out, err)
    assert "helx" in err


def test_far_waypoint_is_out_of_reach_in_one_line(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER_TOML)
    traj = write_file(
        tmp_path,
        "far.toml",
        '[trajectory]\nkind = "waypoints"\n'
        "points = [[0.0, 0.0, 0.6], [0.05, 0.0, 1e300]]\ndurations = [1.0]\n",
    )
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", traj)
    one_line_error(status, out, err)
    assert "trajectory.points[1]" in err and "out of reach" in err
    assert "gimbal" not in err


@pytest.mark.parametrize("key, value", [("turns", "1e300"), ("rise", "1e308")])
def test_helix_huge_entry_is_named(capsys, tmp_path, key, value):
    config = write_file(tmp_path, "designer.toml", DESIGNER_TOML)
    entries = {"center": "[0.0, 0.0, 0.6]", "radius": "0.05", "turns": "1", "rise": "0.0"}
    entries[key] = value
    body = "".join(f"{k} = {v}\n" for k, v in entries.items())
    traj = write_file(
        tmp_path, "helix.toml", f'[trajectory]\nkind = "helix"\n{body}duration = 2.0\n'
    )
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", traj)
    one_line_error(status, out, err)
    assert f"trajectory.{key}" in err


def test_short_waypoint_segment_is_named(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER_TOML)
    traj = write_file(
        tmp_path,
        "short.toml",
        '[trajectory]\nkind = "waypoints"\n'
        "points = [[0.0, 0.0, 0.6], [0.05, 0.0, 0.55], [0.0, 0.0, 0.6]]\n"
        "durations = [1.0, 1e-12]\n",
    )
    times = "0,0.5,1,1.0000000000005,1.000000000001"  # samples in the short segment
    status, out, err = run(
        capsys, "size", "--config", config, "--trajectory", traj, "--times", times
    )
    one_line_error(status, out, err)
    assert "trajectory.durations[1] = 1e-12 s is too short" in err
    assert "motion duration" not in err


def test_helix_too_fast_names_duration_and_turns(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER_TOML)
    traj = write_file(
        tmp_path,
        "fast.toml",
        '[trajectory]\nkind = "helix"\ncenter = [0.0, 0.0, 0.6]\nradius = 0.05\n'
        "turns = 1e10\nduration = 2.0\n",
    )
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", traj)
    one_line_error(status, out, err)
    assert "trajectory.duration = 2.0 s is too short for trajectory.turns = 10000000000.0" in err


@pytest.mark.parametrize("command", ["solve", "size"])
@pytest.mark.parametrize("derivatives", [False, True])
def test_table_too_close_in_time_names_the_rows(capsys, tmp_path, derivatives, command):
    config = write_file(tmp_path, "designer.toml", DESIGNER_TOML)
    if derivatives:
        text = "t,x,y,z,vx,vy,vz,ax,ay,az\n0,0,0,0.6,0,0,0,0,0,0\n1e-300,0,0,0.61,0,0,0,0,0,0\n"
    else:
        rows = "".join(f"{k}e-300,0,0,{0.61 if k == 1 else 0.6}\n" for k in range(1, 6))
        text = "t,x,y,z\n0,0,0,0.6\n" + rows
    table = write_file(tmp_path, "tiny.csv", text)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        status, out, err = run(capsys, command, "--config", config, "--trajectory", table)
    one_line_error(status, out, err)
    assert "tiny.csv: trajectory table" in err and "too close in time" in err
    assert "row 1 (line 2) to row 2 (line 3), 1e-300 s apart" in err


def test_table_too_fast_names_the_rows(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER_TOML)
    rows = "".join(f"{k},0,0,0.6\n" for k in range(1, 5))
    table = write_file(tmp_path, "fast.csv", "t,x,y,z\n0,0,0,0.6\n1e-9,0,0,0.61\n" + rows)
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", table)
    one_line_error(status, out, err)
    assert "the motion is too fast" in err
    assert "fast.csv: trajectory table row 1 (line 2) and row 2 (line 3), 1e-09 s apart" in err
