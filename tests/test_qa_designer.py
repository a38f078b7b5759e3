"""QA findings from using upu3 as the machine designer of issues #12 and #13 would.

The designer's manipulator: base 0.4 m, platform 0.15 m, height 0.6 m, cylinder 0.7 m,
piston 0.5 m (written with ``upu3 config`` and edited). Each test is one finding, marked
``xfail(strict=True)``: it fails today for the reason given and passes once the finding
is fixed (then the mark must go).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from conftest import one_line_error, run

DESIGNER = """[geometry]
base_radius = 0.4
platform_radius = 0.15
height = 0.6
cylinder_length = 0.7
piston_length = 0.5
"""

# a helix the paper's manipulator follows (G about its central pose, 0.8 m below the base)
PAPER_HELIX = """[trajectory]
kind = "helix"
center = [0.0, 0.0, 0.8]
radius = 0.04
turns = 1
rise = 0.03
duration = 2.0
"""


def _write(tmp_path: Path, name: str, text: str) -> str:
    path = tmp_path / name
    path.write_text(text)
    return str(path)


@pytest.mark.xfail(
    strict=True,
    reason="QA: `upu3 size --config FILE` with a [trajectory] table in FILE silently "
    "ignores it and runs the default --case vertical; it should use the file's "
    "trajectory or refuse in one line naming [trajectory]/--trajectory (as a "
    "--trajectory file holding model sections is refused)",
)
def test_config_file_trajectory_is_not_silently_ignored(capsys, tmp_path):
    both = _write(tmp_path, "both.toml", "[geometry]\nheight = 0.8\n" + PAPER_HELIX)
    status, out, err = run(capsys, "size", "--config", both)
    if status == 0:
        expected = run(capsys, "size", "--config", both, "--trajectory", both)
        assert expected[0] == 0, expected[2]
        assert out == expected[1]
    else:
        one_line_error(status, out, err)
        assert "trajectory" in err


@pytest.mark.xfail(
    strict=True,
    reason="QA: a typo in the [trajectory] table of a --config file (kind = 'helx') is "
    "never checked: `upu3 size --config FILE --amplitude ...` runs as if it were not "
    "there; a mistake in a file read must be a one-line error naming trajectory.kind",
)
def test_config_file_trajectory_typo_is_reported(capsys, tmp_path):
    config = _write(tmp_path, "typo.toml", '[trajectory]\nkind = "helx"\n')
    status, out, err = run(capsys, "size", "--config", config, "--amplitude", "0,0,0.01")
    one_line_error(status, out, err)
    assert "helx" in err


@pytest.mark.xfail(
    strict=True,
    reason="QA: `upu3 solve --config designer.toml` (no motion option: the default "
    "--case vertical) fails with 'position[1] = [0.0, 0.0, 0.3] ... leg A cannot reach "
    "it' without saying that the paper's vertical case was used or what fits; "
    "--amplitude says 'does not fit this manipulator ... follows --amplitude ...', "
    "--case (given or default) should say the same",
)
def test_default_case_that_does_not_fit_names_the_case(capsys, tmp_path):
    config = _write(tmp_path, "designer.toml", DESIGNER)
    status, out, err = run(capsys, "solve", "--config", config)
    one_line_error(status, out, err)
    assert "vertical" in err and "fit" in err


def test_huge_amplitude_does_not_deny_a_fitting_one(capsys):
    assert run(capsys, "solve", "--amplitude", "0.5,0,0", "--samples", "3")[0] == 0
    status, out, err = run(capsys, "solve", "--amplitude", "1e20,0,0", "--samples", "3")
    one_line_error(status, out, err)
    assert "no smaller amplitude" not in err
    assert "follows --amplitude" in err


def test_far_waypoint_is_out_of_reach_in_one_line(capsys, tmp_path):
    config = _write(tmp_path, "designer.toml", DESIGNER)
    traj = _write(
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
    config = _write(tmp_path, "designer.toml", DESIGNER)
    entries = {"center": "[0.0, 0.0, 0.6]", "radius": "0.05", "turns": "1", "rise": "0.0"}
    entries[key] = value
    body = "".join(f"{k} = {v}\n" for k, v in entries.items())
    traj = _write(tmp_path, "helix.toml", f'[trajectory]\nkind = "helix"\n{body}duration = 2.0\n')
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", traj)
    one_line_error(status, out, err)
    assert f"trajectory.{key}" in err


def test_table_with_tiny_time_steps_is_one_named_line(capsys, tmp_path):
    config = _write(tmp_path, "designer.toml", DESIGNER)
    rows = "".join(f"{k}e-300,0,0,{0.61 if k == 1 else 0.6}\n" for k in range(1, 6))
    table = _write(tmp_path, "tiny.csv", "t,x,y,z\n0,0,0,0.6\n" + rows)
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


@pytest.mark.xfail(
    strict=True,
    reason="QA: `upu3 fk --sliders 0.05,0.05,0.05` with [limits] stroke = [0.12, 0.6] "
    "prints G with no word that the sliders are beyond the stroke limit; it should "
    "refuse (or warn) naming limits.stroke, as every solve does",
)
def test_fk_names_sliders_beyond_the_stroke_limit(capsys, tmp_path):
    config = _write(tmp_path, "lim.toml", DESIGNER + "[limits]\nstroke = [0.12, 0.6]\n")
    status, out, err = run(capsys, "fk", "--config", config, "--sliders", "0.05,0.05,0.05")
    assert "limits.stroke" in err


@pytest.mark.xfail(
    strict=True,
    reason="QA: issue #12 item 5 asks for 'the stroke used and its margin to the "
    "limits'; `upu3 size` prints stroke min/max but no margin to [limits] stroke "
    "(with stroke = [0.05, 0.6] the designer must subtract by hand)",
)
def test_size_shows_margin_to_stroke_limits(capsys, tmp_path):
    config = _write(tmp_path, "lim.toml", DESIGNER + "[limits]\nstroke = [0.05, 0.6]\n")
    traj = _write(
        tmp_path,
        "wp.toml",
        '[trajectory]\nkind = "waypoints"\n'
        "points = [[0.0, 0.0, 0.6], [0.05, 0.0, 0.55]]\ndurations = [1.0]\n",
    )
    status, out, err = run(capsys, "size", "--config", config, "--trajectory", traj)
    assert status == 0, err
    assert "margin" in out.lower()


@pytest.mark.xfail(
    strict=True,
    reason="QA: the report's manipulator table shows the limits as a Python repr, "
    "\"{'stroke': (0.12, 0.6), 'phi10_deg': None, 'phi21_deg': None}\"; it should be "
    "plain rows (stroke 0.12 to 0.6 m, phi10_deg unlimited)",
)
def test_report_limits_are_plain_text(capsys, tmp_path):
    pytest.importorskip("plotly")
    config = _write(tmp_path, "lim.toml", DESIGNER + "[limits]\nstroke = [0.05, 0.6]\n")
    traj = _write(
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
