"""The command line's hardening: negative values, empty and mistyped options, check's
warnings and --strict, force tables read as CSV (quoted, streamed, from stdin), the
initial state of simulate, and the reports of reproduce and verify."""

from __future__ import annotations

import csv
import io
import json
import sys
import tracemalloc

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.app.arguments import STRICT_FAILURE
from upu3.app.cli import main
from upu3.io.forcetable import parse_force_table, read_force_table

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
    options = ("--amplitude", "0.1,0,0", "--times", "0,1.5", "--condition-limit", "2.01")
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


# --- items 3 (reader), 8 (stdin) and 21: force tables ----------------------------------


def stdin_of(monkeypatch, data: bytes) -> None:
    monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(data), encoding="utf-8"))


def test_force_table_written_by_the_csv_module_is_read(tmp_path):
    path = tmp_path / "quoted.csv"
    with open(path, "w", newline="") as stream:
        writer = csv.writer(stream, quoting=csv.QUOTE_ALL)
        writer.writerow(["t", "f_A", "f_B", "f_C", "note"])
        writer.writerow([0.0, 1.0, 2.0, 3.0, "a, quoted, cell"])
        writer.writerow([0.5, 4.0, 5.0, 6.0, 'with "quotes"\nand a newline'])
    table = read_force_table(path)
    np.testing.assert_array_equal(table.time, [0.0, 0.5])
    np.testing.assert_array_equal(table.force, [[1, 2, 3], [4, 5, 6]])
    assert table.initial_state is None
    # The default dialect too: a quoted header cell and CRLF line ends.
    table = parse_force_table('"t",f_A,"f_B",f_C\r\n0,1,2,3\r\n1,"4",5,6\r\n')
    np.testing.assert_array_equal(table.force[1], [4, 5, 6])


def test_force_table_errors_still_name_line_and_column():
    with pytest.raises(upu3.MotionError, match=r"line 3, column f_B: 'x' is not a number"):
        parse_force_table('t,f_A,f_B,f_C\n0,1,2,3\n1,4,"x",6\n')
    with pytest.raises(upu3.MotionError, match=r"line 3, column t: 0.0 s does not increase"):
        parse_force_table("t,f_A,f_B,f_C\n0,1,2,3\n0,4,5,6\n")
    with pytest.raises(upu3.MotionError, match=r"line 2: not CSV \(field larger than"):
        parse_force_table('t,f_A,f_B,f_C,x\n0,1,2,3,"' + "9" * 200_000 + '"\n1,1,1,1,1\n')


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


class _LongRows(io.RawIOBase):
    """A CSV stream made on the fly: rows of 100 kB, most of it an ignored column."""

    def __init__(self, rows: int, pad: int) -> None:
        self._chunks = self._make(rows, pad)
        self._chunk = memoryview(b"")
        self._at = 0
        self.size = 0

    @staticmethod
    def _make(rows: int, pad: int):
        yield b"t,f_A,f_B,f_C,pad\n"
        filler = b"x" * pad
        for k in range(rows):
            yield b"%d,1,2,3,%s\n" % (k, filler)

    def readable(self) -> bool:
        return True

    def readinto(self, buffer) -> int:
        while self._at >= len(self._chunk):
            chunk = next(self._chunks, None)
            if chunk is None:
                return 0
            self._chunk, self._at = memoryview(chunk), 0
        count = min(len(buffer), len(self._chunk) - self._at)
        buffer[:count] = self._chunk[self._at : self._at + count]
        self._at += count
        self.size += count
        return count


def test_force_tables_are_streamed_without_a_size_cap(monkeypatch):
    """210 MB (beyond the former 200 MB cap) read with a few MB of memory."""
    raw = _LongRows(2100, 100_000)
    monkeypatch.setattr(
        sys, "stdin", io.TextIOWrapper(io.BufferedReader(raw, 1 << 20), encoding="utf-8")
    )
    tracemalloc.start()
    try:
        table = read_force_table("-")
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert raw.size > 200_000_000
    assert table.time.shape == (2100,) and table.time[-1] == 2099.0
    assert peak < 20_000_000, peak


# --- item 22: a manipulator that cannot do the paper's examples (scaled: issue 12) -------


def _lowest_vertical_reach(m: upu3.Manipulator) -> float:
    """Hand calculation: on the vertical line x = y = 0 each leg's horizontal reach
    rho = |A4 - A1| in plan is fixed, and the slider hits 0 when |A1A4| = l3, at depth
    z = sqrt(l3^2 - rho^2); so eq. (4) with z* = (h - z) / 2 is the largest that fits."""
    rho = np.linalg.norm((m.platform_joint_offsets - m.base_joints)[:, :2], axis=1)
    return float(np.max(np.sqrt(m.piston_length**2 - rho**2)))


@pytest.mark.parametrize("command", ["reproduce", "verify"])
def test_an_example_that_does_not_fit_runs_scaled_to_the_amplitude_that_fits(
    capsys, tmp_path, command
):
    """Issue 12, item 7: the example runs scaled down (it failed with the amplitude named
    before), and says so with the largest amplitude that fits, by hand calculation."""
    config = tmp_path / "long_piston.toml"
    config.write_text("[geometry]\npiston_length = 0.7\n")
    m = upu3.Manipulator.from_toml(config)
    extra = ["--out", str(tmp_path / "out")] if command == "reproduce" else ["--random", "0"]
    argv = ("-v", command, "--config", str(config), "--samples", "11", *extra)
    status, out, err = run(capsys, *argv)  # -v: the reason in full
    assert status == 0, err
    note = next(line for line in err.splitlines() if "vertical example scaled by" in line)
    assert "the paper's z* = 0.15 m does not fit" in note and "leg A cannot reach it" in note
    # The summary (reproduce) or the table (verify) names the scaled run, once.
    assert note.startswith(f"upu3: {command}: ") and "vertical x0." in out
    assert "does not fit" not in out
    used = float(note.split("to z* = ")[1].split(" m")[0])
    largest = (m.height - _lowest_vertical_reach(m)) / 2
    assert largest * (1 - 1e-2) <= used <= largest, (used, largest)
    amplitude = f"0,0,{used:g}"
    status, _, err = run(capsys, "solve", "--config", str(config), "--amplitude", amplitude)
    assert status == 0, err
    too_far = f"0,0,{largest * 1.001!r}"
    status, _, err = run(capsys, "solve", "--config", str(config), "--amplitude", too_far)
    assert status == 2 and "leg A cannot reach it" in err
    assert (tmp_path / "out").exists() == (command == "reproduce")


def test_the_horizontal_example_is_scaled_too(capsys, tmp_path):
    config = tmp_path / "short_cylinder.toml"
    config.write_text("[geometry]\ncylinder_length = 0.33\n")
    status, out, err = run(capsys, "-v", "verify", "--config", str(config), "--random", "0")
    assert status == 0, err
    note = next(line for line in err.splitlines() if "horizontal example scaled by" in line)
    assert "the paper's x* = y* = 0.05 m does not fit" in note and "above cylinder_length" in note
    used = float(note.split("to x* = y* = ")[1].split(" m")[0])
    assert 0 < used < 0.05
    status, _, err = run(
        capsys, "solve", "--config", str(config), "--amplitude", f"{used},{used},0"
    )
    assert status == 0, err


# --- item 24: reproduce says which architecture each row is ---------------------------


def test_reproduce_with_tangent_axes_labels_rows_and_simulations(capsys, tmp_path):
    status, out, err = run(
        capsys, "reproduce", "--base-axis", "tangent", "--out", str(tmp_path), "--samples", "31"
    )
    assert status == 0, err
    rows = [line.split() for line in out.splitlines()[1:13]]
    # Each row: the label, the actuator, peak |f|, peak |P|, work, peak |M_yaw|, and the
    # stroke's two margins to the limits.
    labels = [" ".join(row[:-7]) for row in rows]
    assert labels[:3] == ["vertical, tangent axes (given)"] * 3
    assert labels[3:6] == ["vertical, vertical axes"] * 3
    # The two architectures' rows differ where they should: M_yaw only with vertical axes.
    assert float(rows[0][-3]) == 0.0 and float(rows[3][-3]) > 1.0
    assert "the paper's platform" not in out
    vertical_line = next(line for line in out.splitlines() if line.startswith("vertical:"))
    assert "with tangent base axes (the manipulator given) the platform cannot turn" in (
        vertical_line
    )
    assert "too coarse" not in out


def test_reproduce_with_two_samples_says_the_error_is_the_sampling(capsys, tmp_path):
    status, out, err = run(capsys, "reproduce", "--out", str(tmp_path), "--samples", "2")
    assert status == 0, err
    vertical_line = next(line for line in out.splitlines() if line.startswith("vertical:"))
    assert "forces sampled every 3 s" in vertical_line
    assert "2 samples are too coarse for this comparison" in vertical_line
    # The summary's peaks and work (zero power at both ends) are flagged as coarse too.
    assert "peaks and work over only 2 samples: too coarse to trust" in out


def test_amplitude_help_says_half_the_travel(capsys):
    with pytest.raises(SystemExit):
        main(["solve", "--help"])
    out = " ".join(capsys.readouterr().out.split())
    assert "the amplitude is half the travel" in out
