"""``upu3 reproduce`` and ``upu3 verify``: the files and the summary of the paper's
examples, for any base axes, labelled by the architecture each row is."""

from __future__ import annotations

import csv
import io

import pytest
from conftest import run

# --- reproduce's files name the axes they used --------------------------------------------


def one_example(monkeypatch):
    """Only the paper's first example: half the work, the same files per example."""
    import upu3.app.reproduce

    monkeypatch.setattr(upu3.app.reproduce, "EXAMPLES", upu3.app.reproduce.EXAMPLES[:1])


def table(path):
    return list(csv.DictReader(io.StringIO(path.read_text())))


@pytest.mark.slow
def test_reproduce_with_tangent_axes_writes_and_labels_the_vertical_axes_for_comparison(
    capsys, tmp_path, monkeypatch
):
    one_example(monkeypatch)
    status, out, err = run(
        capsys, "reproduce", "--base-axis", "tangent", "--out", str(tmp_path), "--samples", "31"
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
    # The printed summary: each row the label, the actuator, peak |f|, peak |P|, work,
    # peak |M_yaw|, and the stroke's two margins to the limits.
    rows = [line.split() for line in out.splitlines()[1:7]]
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


@pytest.mark.slow
def test_reproduce_default_summary_labels_the_axes_and_two_samples_are_too_coarse(
    capsys, tmp_path, monkeypatch
):
    one_example(monkeypatch)
    status, out, err = run(capsys, "reproduce", "--out", str(tmp_path), "--samples", "2")
    assert status == 0, err
    assert sorted(p.name for p in tmp_path.glob("*.csv")) == [
        "summary.csv",
        "tangent_vertical.csv",
        "vertical.csv",
    ]
    labels = [row["example"] for row in table(tmp_path / "summary.csv")]
    assert labels == ["vertical, vertical axes (given)"] * 3 + ["vertical, tangent axes"] * 3
    # With two samples the error of the simulation is the sampling's, and says so.
    vertical_line = next(line for line in out.splitlines() if line.startswith("vertical:"))
    assert "forces sampled every 3 s" in vertical_line
    assert "2 samples are too coarse for this comparison" in vertical_line
    # The summary's peaks and work (zero power at both ends) are flagged as coarse too.
    assert "peaks and work over only 2 samples: too coarse to trust" in out


@pytest.mark.slow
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


WIDE = "[geometry]\nplatform_radius = 0.35\n"


@pytest.mark.slow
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
