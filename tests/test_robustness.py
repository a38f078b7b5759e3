"""Bad input never crashes, never lies, never leaves a half-written file."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings

import numpy as np
import pytest
from conftest import heavy_model
from physics import energy_rate

import upu3
from upu3.analysis.sampling import random_manipulator, random_workspace_motion
from upu3.app.cli import main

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


def test_reproduce_out_is_a_file(tmp_path, capsys):
    target = tmp_path / "results"
    target.write_text("keep me")
    assert main(["reproduce", "--out", str(target)]) == 2
    assert "is not a folder" in capsys.readouterr().err
    assert target.read_text() == "keep me"


def test_interrupted_reproduce_leaves_the_folder_as_it_was(tmp_path, capsys, monkeypatch):
    import upu3.app.plotting

    out_dir = tmp_path / "results"
    out_dir.mkdir()
    (out_dir / "fig2_vertical_force.png").write_bytes(b"old figure")
    (out_dir / "notes.txt").write_text("mine")
    real_save = upu3.app.plotting.save_figure
    calls = []

    def interrupted(figure, stem):
        calls.append(stem)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real_save(figure, stem)

    monkeypatch.setattr(upu3.app.plotting, "save_figure", interrupted)
    assert main(["reproduce", "--out", str(out_dir), "--samples", "11"]) == 130
    assert "interrupted" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]  # no staging left
    assert sorted(p.name for p in out_dir.iterdir()) == ["fig2_vertical_force.png", "notes.txt"]
    assert (out_dir / "fig2_vertical_force.png").read_bytes() == b"old figure"


def test_failure_while_writing_leaves_no_partial_file(tmp_path):
    from upu3.io.output import open_output

    target = tmp_path / "table.csv"
    target.write_text("previous")
    with pytest.raises(RuntimeError), open_output(target) as stream:
        stream.write("half a ta")
        raise RuntimeError("disk full")
    assert target.read_text() == "previous"
    assert os.listdir(tmp_path) == ["table.csv"]


def _near_singular_manipulator():
    # Short pistons let the platform rise to the base plane, where the legs are coplanar.
    return upu3.Manipulator(
        base_axis="tangent", piston_length=0.2, piston_com=0.1, piston_inertia=(0.02, 0.02, 0.001)
    )


def test_near_singular_pose_warns_with_condition_number_and_time():
    m = _near_singular_manipulator()
    pose = np.array([[0.0, 0.0, 0.8], [0.0, 0.0, 1e-4]])
    with pytest.warns(upu3.NearSingularWarning, match=r"t = 2\.0 s.*coplanar.*condition number"):
        upu3.inverse_dynamics(m, pose, np.zeros((2, 3)), np.zeros((2, 3)), time=[0.0, 2.0])
    # The threshold is the user's: a stricter one warns at the central pose already.
    with pytest.warns(upu3.NearSingularWarning, match="sample 0"):
        upu3.inverse_dynamics(
            m, pose[:1], np.zeros(3), np.zeros(3), limits=upu3.ConditionLimits(warning=2.0)
        )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        upu3.inverse_dynamics(m, pose[:1], np.zeros(3), np.zeros(3))  # no warning


def test_singular_pose_is_an_error_naming_the_time():
    m = _near_singular_manipulator()
    pose = np.array([[0.0, 0.0, 0.8], [0.0, 0.0, 0.0]])
    for method in upu3.METHODS:
        with pytest.raises(upu3.SingularPoseError, match=r"t = 1\.5 s.*parallel singularity"):
            upu3.inverse_dynamics(
                m, pose, np.zeros((2, 3)), np.zeros((2, 3)), method=method, time=[0.0, 1.5]
            )


def test_gimbal_lock_is_an_error_naming_the_leg():
    m = upu3.Manipulator.paper()
    # Put G so that A4 of leg A is straight below A1: the leg along its vertical base axis.
    pose = m.base_joints[0] - m.platform_joint_offsets[0] + np.array([0.0, 0.0, 0.8])
    with pytest.raises(upu3.SingularPoseError, match="leg A lies along the first axis"):
        upu3.inverse_dynamics(m, pose, np.zeros(3), np.zeros(3))


def test_overflowing_forces_are_refused():
    heavy = {"platform_mass": 1e9, "cylinder_mass": 1e9, "piston_mass": 1e9}
    inertia = {"cylinder_inertia": (1e9, 1e9, 1e9), "piston_inertia": (1e9, 1e9, 1e9)}
    m = heavy_model({**heavy, **inertia})
    motion = upu3.CosineMotion(
        start=tuple(m.central_position), amplitude=(0.0, 0.0, 0.1), duration=1e-150
    )
    with pytest.raises(upu3.MotionError, match="overflows floating point"):
        upu3.solve_motion(m, motion, [0.0])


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


@pytest.mark.parametrize("axis", ["vertical", "tangent", "random"])
def test_accuracy_across_the_workspace(axis):
    """Energy balance and two-method agreement on motions anywhere in the regular workspace."""
    rng = np.random.default_rng(4242)
    worst_energy = worst_agreement = 0.0
    for _ in range(15):
        m = random_manipulator(rng, axis)
        motion = random_workspace_motion(rng, m)
        t = np.linspace(0.0, motion.duration, 9)
        a = upu3.solve_motion(m, motion, t, method="recursive", reactions=False)
        b = upu3.solve_motion(m, motion, t, method="lagrange", reactions=False)
        scale = max(1.0, np.max(np.abs(a.power)))
        worst_energy = max(
            worst_energy, np.max(np.abs(a.power.sum(1) - energy_rate(m, motion, t))) / scale
        )
        worst_agreement = max(
            worst_agreement, np.max(np.abs(a.force - b.force)) / np.max(np.abs(a.force))
        )
    assert worst_energy < 1e-7  # W per W of actuator power
    assert worst_agreement < 1e-8


def test_forces_that_overflow_stop_the_simulation_with_one_line(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "f.csv").write_text("t,f_A,f_B,f_C\n0,1e300,1e300,1e300\n3,1e300,1e300,1e300\n")
    assert main(["simulate", "--forces", "f.csv"]) == 2
    out, err = capsys.readouterr()
    assert out == "" and len(err.strip().splitlines()) == 1, err
    # Refused up front, naming the table's line and column (not a breakdown of the
    # integration the huge forces would cause).
    assert "f.csv: line 2, column f_A: the forces are too large" in err, err
    assert "beyond 1e+13 N" in err and "Traceback" not in err
    assert os.listdir(tmp_path) == ["f.csv"]
