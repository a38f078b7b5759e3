"""QA findings from using upu3 as the machine designer of issues #12 and #13 would.

The designer's manipulator: base 0.4 m, platform 0.15 m, height 0.6 m, cylinder 0.7 m,
piston 0.5 m (written with ``upu3 config`` and edited). Each test is one finding, marked
``xfail(strict=True)``: it fails today for the reason given and passes once the finding
is fixed (then the mark must go).
"""

from __future__ import annotations

import re

import pytest
from conftest import DESIGNER_TOML as DESIGNER
from conftest import one_line_error, run, write_file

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


def test_default_case_that_does_not_fit_names_the_case(capsys, tmp_path):
    """QA finding 3. With no motion option the paper's vertical example runs scaled to
    what the designer's geometry reaches, and says so; an explicit ``--case vertical``
    that does not fit names the case and the amplitude that fits, as ``--amplitude``
    does; neither names the fit's own check samples (``position[578]``)."""
    config = write_file(tmp_path, "designer.toml", DESIGNER)
    status, out, err = run(capsys, "solve", "--config", config, "--samples", "3")
    assert status == 0, err
    assert "vertical example scaled by" in err and "position[" not in err
    assert "(sample " not in err
    status, out, err = run(capsys, "solve", "--config", config, "--case", "vertical")
    one_line_error(status, out, err)
    assert "--case vertical (" in err and "does not fit this manipulator" in err
    assert "follows --amplitude 0,0," in err and "leave --case vertical out" in err
    suggested = err.split("follows --amplitude ", 1)[1].split(" ", 1)[0]
    status, _, err = run(
        capsys, "solve", "--config", config, "--amplitude", suggested, "--samples", "31"
    )
    assert status == 0, err  # the amplitude it suggests does fit


def test_huge_amplitude_does_not_deny_a_fitting_one(capsys):
    assert run(capsys, "solve", "--amplitude", "0.5,0,0", "--samples", "3")[0] == 0
    status, out, err = run(capsys, "solve", "--amplitude", "1e20,0,0", "--samples", "3")
    one_line_error(status, out, err)
    assert "no smaller amplitude" not in err
    assert "follows --amplitude" in err


def test_far_waypoint_is_out_of_reach_in_one_line(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER)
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
    config = write_file(tmp_path, "designer.toml", DESIGNER)
    entries = {"center": "[0.0, 0.0, 0.6]", "radius": "0.05", "turns": "1", "rise": "0.0"}
    entries[key] = value
    body = "".join(f"{k} = {v}\n" for k, v in entries.items())
    traj = write_file(
        tmp_path, "helix.toml", f'[trajectory]\nkind = "helix"\n{body}duration = 2.0\n'
    )
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", traj)
    one_line_error(status, out, err)
    assert f"trajectory.{key}" in err


def test_table_with_tiny_time_steps_is_one_named_line(capsys, tmp_path):
    config = write_file(tmp_path, "designer.toml", DESIGNER)
    rows = "".join(f"{k}e-300,0,0,{0.61 if k == 1 else 0.6}\n" for k in range(1, 6))
    table = write_file(tmp_path, "tiny.csv", "t,x,y,z\n0,0,0,0.6\n" + rows)
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", table)
    one_line_error(status, out, err)
    assert "tiny.csv" in err


def test_animate_to_a_folder_says_folder(capsys, tmp_path):
    status, out, err = run(capsys, "animate", "--samples", "3", "-o", str(tmp_path))
    one_line_error(status, out, err)
    assert "is a folder" in err


def test_plot_empty_quantity_lists_the_quantities(capsys, tmp_path):
    out_dir = str(tmp_path / "plots")
    status, out, err = run(capsys, "plot", "--samples", "3", "--out", out_dir, "--quantities", "")
    one_line_error(status, out, err)
    assert "CSV header" not in err
    assert all(name in err for name in ("force", "power", "slider", "angles"))


def test_fk_names_sliders_beyond_the_stroke_limit(capsys, tmp_path):
    config = write_file(tmp_path, "lim.toml", DESIGNER + "[limits]\nstroke = [0.12, 0.6]\n")
    status, out, err = run(capsys, "fk", "--config", config, "--sliders", "0.05,0.05,0.05")
    assert "limits.stroke" in err


def test_size_shows_margin_to_stroke_limits(capsys, tmp_path):
    config = write_file(tmp_path, "lim.toml", DESIGNER + "[limits]\nstroke = [0.05, 0.6]\n")
    traj = write_file(
        tmp_path,
        "wp.toml",
        '[trajectory]\nkind = "waypoints"\n'
        "points = [[0.0, 0.0, 0.6], [0.05, 0.0, 0.55]]\ndurations = [1.0]\n",
    )
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", traj)
    assert status == 0, err
    assert "margin" in out.lower()


def test_report_limits_are_plain_text(capsys, tmp_path):
    pytest.importorskip("plotly")
    config = write_file(tmp_path, "lim.toml", DESIGNER + "[limits]\nstroke = [0.05, 0.6]\n")
    traj = write_file(
        tmp_path,
        "wp.toml",
        '[trajectory]\nkind = "waypoints"\n'
        "points = [[0.0, 0.0, 0.6], [0.05, 0.0, 0.55]]\ndurations = [1.0]\n",
    )
    html_path = tmp_path / "r.html"
    status, out, err = run(
        capsys,
        "report",
        "--config",
        config,
        "--trajectory",
        traj,
        "--samples",
        "5",
        "-o",
        str(html_path),
    )
    assert status == 0, err
    html = html_path.read_text()
    page = re.sub(r"<script.*?</script>", "", html, flags=re.S)
    assert "None" not in page
    assert "&#x27;stroke&#x27;" not in page and "'stroke'" not in page
    assert "<td>limits.stroke</td><td>0.05 to 0.6</td><td>m</td>" in page
    assert "<td>limits.phi10_deg</td><td>unlimited</td>" in page
