"""upu3 plot: the figures of the user's own motion, each quantity, PNG and SVG, all or
nothing, the same bytes from run to run."""

from __future__ import annotations

import subprocess
import sys

import matplotlib
import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.app import plotting
from upu3.app.commands import plot as plot_command

matplotlib.use("Agg")

ALL = ["angles.png", "angles.svg", "force.png", "force.svg", "power.png", "power.svg"]
ALL += ["slider.png", "slider.svg"]


def test_plot_writes_every_quantity_and_prints_the_files(capsys, tmp_path):
    out = tmp_path / "figs"
    status, stdout, err = run(
        capsys, "plot", "--case", "horizontal", "--samples", "31", "--out", str(out)
    )
    assert status == 0, err
    assert sorted(p.name for p in out.iterdir()) == sorted(ALL)
    assert stdout.splitlines() == [
        f"wrote {out / q}.{kind}"
        for q in ("force", "power", "slider", "angles")
        for kind in ("png", "svg")
    ]
    for path in out.iterdir():
        data = path.read_bytes()
        assert data.startswith(b"\x89PNG") if path.suffix == ".png" else b"<svg" in data[:400]


@pytest.mark.slow
def test_plot_bytes_are_the_same_from_run_to_run(capsys, tmp_path):
    for folder in ("one", "two"):
        status, _, err = run(
            capsys,
            "plot",
            "--amplitude",
            "0.02,-0.03,0.05",
            "--samples",
            "21",
            "--quantities",
            "slider,power",
            "--out",
            str(tmp_path / folder),
        )
        assert status == 0, err
    names = sorted(p.name for p in (tmp_path / "one").iterdir())
    assert names == ["power.png", "power.svg", "slider.png", "slider.svg"]
    for name in names:
        assert (tmp_path / "one" / name).read_bytes() == (tmp_path / "two" / name).read_bytes()


@pytest.fixture(scope="module")
def result():
    m = upu3.Manipulator.paper()
    return upu3.solve_motion(m, upu3.paper_motion("combined", m), upu3.uniform_times(3.0, 25))


def _curves(figure):
    """The (x, y) data of the legs' curves of each panel (the zero line left out)."""
    panels = []
    for axes in figure.axes:
        lines = [line for line in axes.get_lines() if line.get_label().startswith(("leg", "$"))]
        panels.append([(line.get_xdata(), line.get_ydata()) for line in lines])
    return panels


@pytest.mark.parametrize(
    "quantity, arrays",
    [
        ("force", lambda r: [r.force]),
        ("power", lambda r: [r.force * r.joint_velocity[..., 2]]),
        (
            "slider",
            lambda r: [
                r.joint_position[..., 2],
                r.joint_velocity[..., 2],
                r.joint_acceleration[..., 2],
            ],
        ),
        (
            "angles",
            lambda r: [np.degrees(r.joint_position[..., 0]), np.degrees(r.joint_position[..., 1])],
        ),
    ],
)
def test_each_quantity_draws_the_result_arrays(result, quantity, arrays):
    figure = plot_command.figure_of(result, quantity, "combined motion")
    try:
        panels = _curves(figure)
        expected = arrays(result)
        assert len(panels) == len(expected)
        for curves, values in zip(panels, expected, strict=True):
            assert len(curves) == 3
            for leg, (x, y) in enumerate(curves):
                np.testing.assert_array_equal(x, result.time)
                np.testing.assert_allclose(y, values[:, leg], rtol=1e-15, atol=0)
        assert "combined motion" in (
            figure._suptitle.get_text() if figure._suptitle else figure.axes[0].get_title()
        )
    finally:
        matplotlib.pyplot.close(figure)


@pytest.mark.parametrize(
    "given, hint",
    [
        ("force,powr", "--quantities powr: no such quantity; did you mean 'power'?"),
        ("Slider", "--quantities Slider: no such quantity; did you mean 'slider'?"),
        (
            "xyz",
            "--quantities xyz: no such quantity; known: force, power, slider, angles, envelope",
        ),
        ("force,force", "--quantities force: given twice"),
        ("force,", "--quantities force,: an empty name"),
    ],
)
def test_bad_quantity_names(capsys, tmp_path, given, hint):
    out = tmp_path / "figs"
    status, stdout, err = run(capsys, "plot", "--quantities", given, "--out", str(out))
    one_line_error(status, stdout, err)
    assert hint in err
    assert not out.exists()


def test_no_partial_output_on_failure(capsys, tmp_path, monkeypatch):
    """A failure after the first figure leaves no folder, and an existing folder as it
    was (its files' bytes), with no staging folder left behind."""
    saved = plotting.save_figure
    calls = []

    def failing(figure, stem):
        calls.append(stem.name)
        if len(calls) == 2:
            raise OSError(28, "No space left on device")
        return saved(figure, stem)

    monkeypatch.setattr(plotting, "save_figure", failing)
    out = tmp_path / "figs"
    status, stdout, err = run(capsys, "plot", "--samples", "11", "--out", str(out))
    one_line_error(status, stdout, err)
    assert f"--out {str(out)!r}: cannot write (No space left on device)" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == []
    out.mkdir()
    (out / "force.png").write_bytes(b"old figure")
    (out / "notes.txt").write_text("mine")
    calls.clear()
    status, stdout, err = run(capsys, "plot", "--samples", "11", "--out", str(out))
    one_line_error(status, stdout, err)
    assert sorted(p.name for p in out.iterdir()) == ["force.png", "notes.txt"]
    assert (out / "force.png").read_bytes() == b"old figure"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figs"]


def test_a_file_that_cannot_be_replaced_changes_nothing(capsys, tmp_path):
    out = tmp_path / "figs"
    out.mkdir()
    (out / "force.png").write_bytes(b"old figure")
    (out / "power.svg").mkdir()  # a folder where a figure goes
    # Two of the figures (those the folder holds): the others would be drawn to be dropped.
    argv = ("plot", "--samples", "11", "--quantities", "force,power", "--out", str(out))
    status, stdout, err = run(capsys, *argv)
    one_line_error(status, stdout, err)
    assert "power.svg" in err
    assert sorted(p.name for p in out.iterdir()) == ["force.png", "power.svg"]
    assert (out / "force.png").read_bytes() == b"old figure"


def test_out_is_checked_before_the_work(capsys, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    status, stdout, err = run(capsys, "plot", "--out", str(blocker))
    one_line_error(status, stdout, err)
    assert "exists and is not a folder" in err
    status, stdout, err = run(capsys, "plot", "--out", "-")
    one_line_error(status, stdout, err)
    assert "cannot be standard output" in err


def test_plot_refuses_a_single_sample_and_an_unreachable_amplitude(capsys, tmp_path):
    status, stdout, err = run(capsys, "plot", "--times", "1", "--out", str(tmp_path / "f"))
    one_line_error(status, stdout, err)
    assert "--times 1: 1 sample; plot needs at least 2" in err
    status, stdout, err = run(
        capsys, "plot", "--amplitude", "0,0,0.6", "--out", str(tmp_path / "f")
    )
    one_line_error(status, stdout, err)
    assert "the manipulator follows --amplitude" in err
    assert not (tmp_path / "f").exists()


def test_plot_with_stdout_closed_fails_before_writing(tmp_path):
    """The files written are said on stdout: a closed stdout is refused before any work."""
    done = subprocess.run(
        ["bash", "-c", f"{sys.executable} -m upu3 plot --samples 3 --out figs >&-"],
        capture_output=True,
        timeout=300,
        cwd=tmp_path,
    )
    assert done.returncode == 2
    assert done.stderr == b"upu3: error: cannot write to standard output (closed)\n"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("quantities", ["", "force,"])
def test_an_empty_quantity_lists_the_quantities(capsys, tmp_path, quantities):
    out_dir = tmp_path / "plots"
    status, out, err = run(
        capsys, "plot", "--samples", "3", "--out", str(out_dir), "--quantities", quantities
    )
    one_line_error(status, out, err)
    assert "CSV header" not in err
    assert "of force, power, slider, angles, envelope" in err
    assert not out_dir.exists()
