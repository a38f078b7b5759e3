"""The second round of hardening: reproduce's files for any base axes and a platform
that leaves the workspace in Fig. 8, check's verdict on singular poses, grouped free
axes, config and command-name suggestions, and force tables that are not CSV."""

from __future__ import annotations

import csv
import io

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.app.cli import main
from upu3.dynamics import solve_motion
from upu3.motion.base import uniform_times
from upu3.motion.cosine import paper_motion
from upu3.simulation.forces import ForceTable
from upu3.simulation.forward import SimulationError, simulate


def one_example(monkeypatch):
    """Only the paper's first example: half the work, the same files per example."""
    import upu3.app.reproduce

    monkeypatch.setattr(upu3.app.reproduce, "EXAMPLES", upu3.app.reproduce.EXAMPLES[:1])


def table(path):
    return list(csv.DictReader(io.StringIO(path.read_text())))


# --- item 1: reproduce's files name the axes they used ----------------------------------


def test_reproduce_with_tangent_axes_writes_the_vertical_axes_for_comparison(
    capsys, tmp_path, monkeypatch
):
    one_example(monkeypatch)
    status, _, err = run(
        capsys, "reproduce", "--base-axis", "tangent", "--out", str(tmp_path), "--samples", "11"
    )
    assert status == 0, err
    names = sorted(p.name for p in tmp_path.glob("*.csv"))
    assert names == ["summary.csv", "vertical.csv", "vertical_vertical.csv"]
    given, compared = table(tmp_path / "vertical.csv"), table(tmp_path / "vertical_vertical.csv")
    # Tangent axes hold the platform (no moment about z0 needed); vertical ones do not.
    assert max(abs(float(row["M_yaw"])) for row in given) == 0.0
    assert max(abs(float(row["M_yaw"])) for row in compared) > 1.0
    labels = [row["example"] for row in table(tmp_path / "summary.csv")]
    assert labels == ["vertical, tangent axes (given)"] * 3 + ["vertical, vertical axes"] * 3


def test_reproduce_default_summary_labels_the_axes(capsys, tmp_path, monkeypatch):
    one_example(monkeypatch)
    status, _, err = run(capsys, "reproduce", "--out", str(tmp_path), "--samples", "11")
    assert status == 0, err
    assert sorted(p.name for p in tmp_path.glob("*.csv")) == [
        "summary.csv",
        "tangent_vertical.csv",
        "vertical.csv",
    ]
    labels = [row["example"] for row in table(tmp_path / "summary.csv")]
    assert labels == ["vertical, vertical axes (given)"] * 3 + ["vertical, tangent axes"] * 3


def test_reproduce_with_axes_given_as_vectors_compares_with_both(capsys, tmp_path, monkeypatch):
    one_example(monkeypatch)
    config = tmp_path / "tilted.toml"
    config.write_text("[joints]\nbase_axis = [[0.05, 0, -1], [0.05, 0, -1], [0.05, 0, -1]]\n")
    out = tmp_path / "out"
    status, _, err = run(
        capsys, "reproduce", "--config", str(config), "--out", str(out), "--samples", "11"
    )
    assert status == 0, err
    assert sorted(p.name for p in out.glob("*.csv")) == [
        "summary.csv",
        "tangent_vertical.csv",
        "vertical.csv",
        "vertical_vertical.csv",
    ]
    labels = [row["example"] for row in table(out / "summary.csv")]
    assert labels == (
        ["vertical, given axes (given)"] * 3
        + ["vertical, vertical axes"] * 3
        + ["vertical, tangent axes"] * 3
    )


# --- item 2: a simulation that leaves the workspace is drawn up to there ----------------

WIDE = "[geometry]\nplatform_radius = 0.35\n"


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


def test_reproduce_of_a_platform_that_leaves_the_workspace_still_writes_everything(
    capsys, tmp_path, monkeypatch
):
    one_example(monkeypatch)
    config = tmp_path / "wide.toml"
    config.write_text(WIDE)
    out = tmp_path / "out"
    status, stdout, err = run(
        capsys, "reproduce", "--config", str(config), "--out", str(out), "--samples", "31"
    )
    assert status == 0, err
    assert (out / "fig8_simulated_motion.png").stat().st_size > 1000
    assert (out / "fig2_vertical_force.svg").stat().st_size > 1000
    line = next(line for line in stdout.splitlines() if line.startswith("vertical:"))
    assert "leaves the workspace at t = 1.1" in line and "leg A" in line
    assert "turn the platform by up to" in line


# --- item 3: check says a pose is singular where solve refuses it -----------------------

ALMOST_VERTICAL = "[joints]\nbase_axis = [[1e-11, 0, -1], [0, 0, -1], [0, 0, -1]]\n"


def test_check_calls_a_constraint_singularity_singular_and_strict_fails(capsys, tmp_path):
    config = tmp_path / "axe.toml"
    config.write_text(ALMOST_VERTICAL)
    status, _, err = run(capsys, "solve", "--config", str(config), "--samples", "3")
    one_line_error(status, "", err)
    assert "constraint singularity" in err
    status, out, err = run(capsys, "check", "--config", str(config), "--samples", "3")
    assert status == 0, err
    verdict = out.split("verdict:")[1]
    assert "singular pose at 3 of 3 samples, first at t = 0 s: constraint singularity" in verdict
    assert "beyond the error limit 1e+10" in verdict
    assert "hold the platform's orientation at every pose" not in verdict
    status, _, err = run(capsys, "check", "--config", str(config), "--samples", "3", "--strict")
    assert status == 1
    assert "the platform is at a singular pose at 3 of 3 samples" in err


def test_mobility_singular_mask_follows_the_three_condition_numbers(tmp_path):
    from upu3.analysis.mobility import CONDITION_KINDS, mobility

    config = tmp_path / "axe.toml"
    config.write_text(ALMOST_VERTICAL)
    m = upu3.Manipulator.from_toml(config)
    report = mobility(m, np.array([[0.0, 0.0, 0.8]]))
    kind = CONDITION_KINDS.index("constraint singularity")
    assert report.singular[0].tolist() == [k == kind for k in range(3)]
    # Hand calculation of the gimbal condition: 1 / sine of the angle between leg and
    # base axis; at the central pose of the paper's platform each leg is in the plane of
    # its (vertical) axis, tilted by atan(rho / h) from it.
    paper = upu3.Manipulator.paper()
    central = mobility(paper, paper.central_position[None])
    rho = np.linalg.norm((paper.platform_joint_offsets - paper.base_joints)[:, :2], axis=1)
    depth = paper.central_position[2] - paper.base_joints[:, 2]
    expected = np.max(np.hypot(rho, depth) / rho)
    np.testing.assert_allclose(central.condition[0, 0], expected, rtol=1e-12)
    assert not central.singular.any()


# --- item 4: parallel tilted axes give one free axis, round-off printed as 0 -------------


def test_check_prints_one_free_axis_for_parallel_tilted_axes(capsys, tmp_path):
    config = tmp_path / "tilted.toml"
    config.write_text("[joints]\nbase_axis = [[0.3, 0, -1], [0.3, 0, -1], [0.3, 0, -1]]\n")
    status, out, err = run(capsys, "check", "--config", str(config))
    assert status == 0, err
    line = next(line for line in out.splitlines() if "can rotate about" in line)
    assert "can rotate about (-0.2873, 0, 0.9578) at every pose" in line, line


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


def test_a_json_file_given_as_forces_is_called_json(tmp_path):
    path = tmp_path / "forces.json"
    path.write_text('{"columns": {"t": [0, 1], "f_A": [1, 2]}}\n')
    from upu3.io.forcetable import read_force_table

    with pytest.raises(upu3.MotionError, match=r"looks like JSON .*expected CSV with a header"):
        read_force_table(path)


@pytest.mark.parametrize(
    ("document", "expected"),
    [
        ({"geometry": {"cylinder": 1.0}}, "did you mean 'mass.cylinder' or 'inertia.cylinder'?"),
        (
            {"cylinder_mass": 1.0},
            "cylinder_mass = 1.0 is not in a section; did you mean 'mass.cylinder'?",
        ),
        ({"platform": 5.0}, "platform = 5.0 is not in a section; did you mean 'mass.platform' or"),
        (
            {"mass": {"inertia": 1.0}},
            "unknown key 'mass.inertia'; [inertia] is a section of its own",
        ),
        ({"mass": {"platform": True}}, "mass.platform = true: expected a number"),
        ({"foo": 1}, "foo = 1 is not in a section; the sections are [geometry], [mass]"),
    ],
)
def test_config_keys_out_of_place_get_a_hint_by_meaning(document, expected):
    with pytest.raises(upu3.ConfigError) as raised:
        upu3.Manipulator.from_mapping(document, "my.toml")
    assert expected in str(raised.value)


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
