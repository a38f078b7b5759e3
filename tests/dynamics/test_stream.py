"""Chunked, streamed batch work: the pieces of a run are the whole run, bit for bit; errors
and warnings name the run's samples; `upu3 solve` picks columns, writes npz and -o files,
and its memory does not grow with the number of samples."""

from __future__ import annotations

import csv
import dataclasses
import io
import json
import os
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import assert_same_reaction, one_line_error, run

import upu3
from upu3.app.cli import main
from upu3.dynamics import FORCE_LIMIT
from upu3.io.output import umask
from upu3.io.tables import csv_rows, result_columns, result_table

SRC = Path(__file__).resolve().parents[2] / "src"


def _arrays(result: upu3.InverseDynamicsResult) -> dict[str, np.ndarray]:
    """Every array of a result (the joint reactions' too), by field name."""
    out = {}
    for item in dataclasses.fields(result):
        value = getattr(result, item.name)
        if isinstance(value, np.ndarray):
            out[item.name] = value
        elif isinstance(value, upu3.JointReactions):  # (not the result's model)
            for part in dataclasses.fields(value):
                out[f"{item.name}.{part.name}"] = getattr(value, part.name)
    return out


def _assert_identical(a: upu3.InverseDynamicsResult, b: upu3.InverseDynamicsResult) -> None:
    left, right = _arrays(a), _arrays(b)
    assert left.keys() == right.keys()
    assert a.method == b.method
    for name in left:
        assert left[name].shape == right[name].shape, name
        if name.startswith("reactions."):
            assert_same_reaction(left[name], right[name], name, a.method)
        else:
            assert left[name].tobytes() == right[name].tobytes(), name  # bit for bit


@pytest.mark.parametrize("method", list(upu3.METHODS))
@pytest.mark.parametrize("reactions", [True, False])
def test_chunked_solve_is_the_one_shot_solve_bit_for_bit(method, reactions):
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    t = np.linspace(0.0, 3.0, 203)
    whole = upu3.solve_motion(m, motion, t, method=method, reactions=reactions, chunk=len(t))
    for chunk in (1, 10, 64, 202):
        _assert_identical(
            upu3.solve_motion(m, motion, t, method=method, reactions=reactions, chunk=chunk), whole
        )
    pieces = list(
        upu3.solve_motion_chunks(m, motion, t, method=method, reactions=reactions, chunk=64)
    )
    assert [len(p) for p in pieces] == [64, 64, 64, 11]
    for k, piece in enumerate(pieces):
        np.testing.assert_array_equal(piece.time, t[64 * k : 64 * (k + 1)])
        np.testing.assert_array_equal(piece.force, whole.force[64 * k : 64 * (k + 1)])


@pytest.mark.parametrize("method", list(upu3.METHODS))
@pytest.mark.parametrize("with_time", [True, False])
def test_chunked_inverse_dynamics_is_the_one_shot_call_bit_for_bit(method, with_time):
    m = upu3.Manipulator.paper()
    samples = upu3.paper_motion("horizontal", m).evaluate(np.linspace(0.0, 3.0, 50))
    args = (m, samples.position, samples.velocity, samples.acceleration)
    time = samples.time if with_time else None
    whole = upu3.inverse_dynamics(*args, method=method, times=time, chunk=50)
    _assert_identical(upu3.inverse_dynamics(*args, method=method, times=time, chunk=7), whole)
    pieces = list(upu3.inverse_dynamics_chunks(*args, method=method, times=time, chunk=7))
    np.testing.assert_array_equal(np.concatenate([p.force for p in pieces]), whole.force)


def _message(call):
    with pytest.raises(upu3.Upu3Error) as caught:
        call()
    return str(caught.value)


@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_a_refused_sample_is_named_by_its_index_in_the_whole_run(engine):
    m = upu3.Manipulator.paper()
    samples = upu3.paper_motion("combined", m).evaluate(np.linspace(0.0, 3.0, 50))
    position = samples.position.copy()
    position[37] = [0.0, 0.0, 5.0]  # 4.2 m below the central configuration: out of reach
    for time in (samples.time, None):
        messages = {
            chunk: _message(
                lambda chunk=chunk, time=time: upu3.inverse_dynamics(
                    m,
                    position,
                    samples.velocity,
                    samples.acceleration,
                    times=time,
                    chunk=chunk,
                    engine=engine,
                )
            )
            for chunk in (50, 8)
        }
        assert messages[8] == messages[50]
        assert "position[37] = [0.0, 0.0, 5.0]" in messages[8]
        assert "(sample 37)" in messages[8] if time is not None else "at sample 37" in messages[8]


@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_a_force_beyond_the_limit_names_the_sample_of_the_whole_run(engine):
    m = upu3.Manipulator.paper()
    samples = upu3.paper_motion("vertical", m).evaluate(np.linspace(0.0, 3.0, 40))
    acceleration = samples.acceleration.copy()
    acceleration[29] = [0.0, 0.0, 10 * FORCE_LIMIT]  # m/s^2: no actuator pushes 5 kg so
    messages = [
        _message(
            lambda chunk=chunk: upu3.inverse_dynamics(
                m, samples.position, samples.velocity, acceleration, chunk=chunk, engine=engine
            )
        )
        for chunk in (40, 6)
    ]
    assert messages[0] == messages[1]
    assert "at sample 29" in messages[0]


def _warnings(call) -> list[str]:
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    return [_said(w.message) for w in caught if issubclass(w.category, upu3.NearSingularWarning)]


@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_near_singular_warnings_come_once_counted_over_the_whole_run(engine):
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    # Backwards in time, so that a check's first sample beyond the limit falls in a later
    # chunk of 7 than another's (gimbal lock passes 2.05 only near t = 0, at the end).
    # (solve_motion takes increasing times only: the samples go to inverse_dynamics.)
    s = motion.evaluate(np.linspace(3.0, 0.0, 60))
    limits = upu3.ConditionLimits(warning=2.05)

    def solve(chunk):
        return upu3.inverse_dynamics(
            m,
            s.position,
            s.velocity,
            s.acceleration,
            times=s.time,
            condition_limits=limits,
            chunk=chunk,
            engine=engine,
        )

    whole = _warnings(lambda: solve(60))
    pieces = _warnings(
        lambda: list(
            upu3.inverse_dynamics_chunks(
                m,
                s.position,
                s.velocity,
                s.acceleration,
                times=s.time,
                condition_limits=limits,
                chunk=7,
                engine=engine,
            )
        )
    )
    # The condition numbers of every sample (gimbal lock, actuation, constraint), from the
    # mobility report: the first sample beyond the limit and how many are, per check.
    condition = upu3.mobility(m, s.position, s.time).condition
    beyond = condition > limits.warning
    expected = [
        (word, int(np.flatnonzero(beyond[:, k])[0]), int(np.count_nonzero(beyond[:, k])))
        for k, word in enumerate(("gimbal lock", "directions are nearly coplanar", "couples"))
        if beyond[:, k].any()
    ]
    assert len(expected) >= 2 and expected[0][1] > 7  # two checks, one first in a later chunk
    assert len(whole) == len(expected)  # one warning per check, in the order they run
    for message, (word, first, count) in zip(whole, expected, strict=True):
        assert word in message and f"(sample {first})" in message
        assert f"; {count} sample(s) beyond the limit)" in message
    assert pieces == whole
    assert _warnings(lambda: solve(7)) == whole


@pytest.mark.parametrize("engine", upu3.ENGINES)
def test_a_singular_pose_in_a_later_chunk_is_refused_as_the_one_shot_call_refuses_it(engine):
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    s = motion.evaluate(np.linspace(3.0, 0.0, 60))
    limits = upu3.ConditionLimits(warning=2.0, error=4.0)
    # The actuation matrix's condition number grows backwards in time past 4 (the mobility
    # report's numbers): its first sample beyond lies in a later chunk of 7.
    condition = upu3.mobility(m, s.position, s.time).condition
    first = int(np.flatnonzero(np.any(condition > limits.error, axis=1))[0])
    assert first > 7 and np.all(condition[:, [0, 2]] <= limits.error)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        messages = [
            _message(
                lambda c=c: upu3.inverse_dynamics(
                    m,
                    s.position,
                    s.velocity,
                    s.acceleration,
                    times=s.time,
                    condition_limits=limits,
                    chunk=c,
                    engine=engine,
                )
            )
            for c in (60, 7)
        ]
    assert messages[0] == messages[1]
    assert "coplanar" in messages[0] and f"(sample {first})" in messages[0]


@pytest.mark.parametrize("chunk", [0, -3, 2.5, True])
def test_chunk_must_be_a_positive_integer(chunk):
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("vertical", m)
    with pytest.raises(upu3.MotionError, match=r"^chunk = .*: must be an integer >= 1"):
        upu3.solve_motion(m, motion, [0.0, 1.0], chunk=chunk)
    with pytest.raises(upu3.MotionError, match=r"^chunk = "):
        upu3.solve_motion_chunks(m, motion, [0.0, 1.0], chunk=chunk)


def test_csv_rows_are_the_bytes_of_csv_writer_with_repr():
    values = np.array(
        [0.0, -0.0, 1.0, 0.1, 1e16, 1e-5, 1e-4, 5e-324, -1.7976931348623157e308, np.inf, np.nan]
    )
    columns = [values, values[::-1].copy(), np.arange(values.size) / 7.0]
    reference = io.StringIO()
    csv.writer(reference, lineterminator="\n").writerows(
        [repr(float(v)) for v in row] for row in np.column_stack(columns)
    )
    assert csv_rows(columns) == reference.getvalue()


def _solve(capsys, *args: str) -> tuple[int, str, str]:
    status = main(["solve", *args])
    out, err = capsys.readouterr()
    return status, out, err


def test_columns_pick_and_order_the_csv_columns(capsys):
    _, full, _ = _solve(capsys, "--case", "combined", "--samples", "9")
    rows = list(csv.reader(io.StringIO(full)))
    status, picked, err = _solve(
        capsys, "--case", "combined", "--samples", "9", "--columns", "f_B,t,M_yaw,lambda32_C"
    )
    assert status == 0 and err == ""
    index = [rows[0].index(name) for name in ("f_B", "t", "M_yaw", "lambda32_C")]
    expected = "".join(",".join(row[k] for k in index) + "\n" for row in rows)
    assert picked == expected


def test_columns_with_json_and_the_forces_alone(capsys):
    status, out, _ = _solve(capsys, "--samples", "5", "--columns", "t,f_A", "--format", "json")
    document = json.loads(out)
    assert status == 0
    assert list(document["columns"]) == ["t", "f_A"]
    assert document["units"] == {"t": "s", "f_A": "N"}
    assert document["meta"]["case"] == "vertical"
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("vertical", m), np.linspace(0, 3, 5))
    assert document["columns"]["f_A"] == result.force[:, 0].tolist()


@pytest.mark.parametrize(
    ("columns", "expected"),
    [
        ("t,f_a", "--columns 'f_a': no such column; nearest: f_A"),
        ("t,F1X_A", "--columns 'F1X_A': no such column; nearest: F1x_A"),
        ("lambda_A", "--columns 'lambda_A': no such column; nearest: lambda32_A"),
        ("t,,x", "--columns t,,x: an empty name"),
        ("t,x,t", "--columns 't': given twice"),
        ("mu_1", "--columns 'mu_1': the Lagrange multipliers come with method 'lagrange' only"),
    ],
)
def test_a_wrong_column_is_one_line_naming_the_nearest(capsys, columns, expected):
    status, out, err = _solve(capsys, "--columns", columns)
    assert status == 2 and out == ""
    assert err.startswith(f"upu3: error: {expected}")
    assert err.count("\n") == 1


def test_an_unlike_column_lists_the_known_ones(capsys):
    _, _, err = _solve(capsys, "--columns", "qqqqqqq")
    assert "known: t, x, y, z, vx" in err and "C_C" in err and err.count("\n") == 1


def test_multipliers_with_the_lagrange_method(capsys):
    status, out, _ = _solve(capsys, "--method", "lagrange", "--samples", "3", "--columns", "mu_9,t")
    assert status == 0 and out.splitlines()[0] == "mu_9,t"


def test_npz_round_trip(tmp_path, capsys):
    target = tmp_path / "run.npz"
    status, out, err = _solve(
        capsys, "--case", "horizontal", "--samples", "11", "--format", "npz", "-o", str(target)
    )
    assert status == 0 and out == "" and err == ""
    _, text, _ = _solve(capsys, "--case", "horizontal", "--samples", "11")
    rows = list(csv.reader(io.StringIO(text)))
    with np.load(target) as data:
        assert data.files == [*rows[0], "units", "meta"]
        for k, name in enumerate(rows[0]):
            assert data[name].dtype == np.float64
            assert data[name].tolist() == [float(row[k]) for row in rows[1:]], name
        units = json.loads(data["units"].item())
        meta = json.loads(data["meta"].item())
    assert units["t"] == "s" and units["f_A"] == "N" and units["M_yaw"] == "N m"
    assert list(units) == rows[0]
    assert meta["case"] == "horizontal" and meta["method"] == "recursive"
    assert meta["manipulator"] == json.loads(json.dumps(upu3.Manipulator.paper().to_dict()))


def test_npz_columns_on_standard_output(capsysbinary):
    from upu3.app.cli import main

    assert main(["solve", "--format", "npz", "--columns", "t,f_C"]) == 0
    out, err = capsysbinary.readouterr()
    assert err == b""
    with np.load(io.BytesIO(out)) as data:
        assert data.files == ["t", "f_C", "units", "meta"]
        assert data["t"].shape == (31,)


def test_output_file_holds_the_bytes_of_standard_output(tmp_path, capsys):
    target = tmp_path / "run.csv"
    status, out, err = _solve(capsys, "--case", "combined", "-o", str(target))
    assert (status, out, err) == (0, "", "")
    assert target.read_bytes() == _solve(capsys, "--case", "combined")[1].encode()
    assert oct(target.stat().st_mode & 0o777) == oct(0o666 & ~umask())


def test_a_run_refused_in_a_later_chunk_leaves_no_output_file(tmp_path, capsys):
    target = tmp_path / "run.csv"
    target.write_text("the user's old file\n")
    # Down by 2 z* = 1.6 m: the sliders leave their cylinders after about 2 s, in a
    # chunk after the first (4096 samples a chunk).
    status, out, err = _solve(
        capsys, "--amplitude", "0,0,-0.8", "--samples", "10000", "-o", str(target)
    )
    assert status == 2 and out == ""
    assert "cannot reach it" in err and "(sample " in err
    sample = int(err.split("(sample ")[1].split(")")[0])
    assert sample > 4096
    assert target.read_text() == "the user's old file\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run.csv"]


def _peak_memory(samples: int) -> int:
    """Peak resident memory, kB, of `upu3 solve --samples N --columns t,f_A` to /dev/null."""
    code = (
        "import resource, sys\n"
        "from upu3.app.cli import main\n"
        f"status = main(['solve', '--samples', '{samples}', '--columns', 't,f_A'])\n"
        "sys.stdout.flush()\n"
        "print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss, file=sys.stderr)\n"
        "sys.exit(status)\n"
    )
    run = subprocess.run(
        [sys.executable, "-c", code],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        check=True,
    )
    return int(run.stderr.split()[-1])


def test_memory_does_not_grow_with_the_samples():
    # One shot, 80000 samples took about 400 MB more than 20000; in chunks the peak
    # stays at NumPy's and one chunk's (the times and the motion are 8 bytes a value).
    small, large = _peak_memory(20_000), _peak_memory(80_000)
    assert large < 1.3 * small, (small, large)


def test_result_table_picks_columns_in_order():
    m = upu3.Manipulator.paper()
    result = upu3.solve_motion(m, upu3.paper_motion("vertical", m), [0.0, 1.0, 2.0])
    table = result_table(result, result_columns(["P_B", "t"]))
    assert list(table.columns) == ["P_B", "t"]
    np.testing.assert_array_equal(table.columns["P_B"], result.power[:, 1])


def test_npz_is_refused_on_a_terminal():
    leader, follower = os.openpty()
    try:
        run = subprocess.run(
            [sys.executable, "-m", "upu3", "solve", "--format", "npz"],
            stdout=follower,
            stderr=subprocess.PIPE,
            text=True,
            env={**os.environ, "PYTHONPATH": str(SRC)},
        )
    finally:
        os.close(follower)
        os.close(leader)
    assert run.returncode == 2
    assert run.stderr == (
        "upu3: error: --format npz: standard output is a terminal; redirect it "
        "(> FILE.npz) or give -o FILE.npz\n"
    )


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


def test_solve_empty_column_still_points_to_the_header(capsys):
    status, out, err = run(capsys, "solve", "--samples", "3", "--columns", "t,")
    one_line_error(status, out, err)
    assert "as in the CSV header" in err


def _said(warning: Warning) -> str:
    """A warning's full sentence: a near-singular pose's detail, else its message."""
    return getattr(warning, "detail", None) or str(warning)
