"""The workspace (issue #12, item 4): the reachable region of G under the joint limits and
away from singularities, its volume (converging, against a second method and a
closed-form bound), the dexterity map, and ``upu3 workspace``."""

from __future__ import annotations

import io
import json
import math
import warnings

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.analysis.workspace import reach_bounds, reachable_poses, workspace
from upu3.app.commands import workspace as workspace_command

PAPER = upu3.Manipulator.paper()
LOOSE = upu3.ConditionLimits(warning=1e10, error=1e10)
SHELL = upu3.Manipulator(limits={"stroke": (0.2, 0.7)})


def hand_sliders(m: upu3.Manipulator, points: np.ndarray) -> np.ndarray:
    """lambda32 = |A1A4| - l3 of each leg, (N, 3), from the geometry of
    docs/theory.md#frames-and-geometry alone."""
    nu = math.radians(m.twist_deg)
    sliders = []
    for leg in range(3):
        alpha = 2.0 * math.pi / 3.0 * (0, 1, -1)[leg]
        centre = np.array(
            [
                m.base_radius * math.cos(alpha) - m.platform_radius * math.cos(alpha + nu),
                m.base_radius * math.sin(alpha) - m.platform_radius * math.sin(alpha + nu),
                0.0,
            ]
        )  # A1 - (A4 - G): G at distance lambda32 + l3 from it
        sliders.append(np.linalg.norm(points - centre, axis=1) - m.piston_length)
    return np.stack(sliders, -1)


def test_volume_converges_as_the_resolution_grows():
    volumes = [workspace(PAPER, m).volume for m in (10, 20, 40)]
    steps = np.abs(np.diff(volumes))
    assert steps[1] < 0.5 * steps[0], volumes
    assert steps[1] < 0.005 * volumes[-1]


def test_volume_agrees_with_an_independent_monte_carlo_and_a_closed_form_bound():
    # With a condition limit of 1e10 only the strokes shape the region (the singular
    # neighbourhoods are thinner than 1e-9 m): the points within [0.2, 0.7] + l3 of each
    # leg's centre, below the base. Counted by hand on random points of the same box.
    bounds = reach_bounds(SHELL)
    rng = np.random.default_rng(12)
    n = 2_000_000
    points = rng.uniform(bounds[:, 0], bounds[:, 1], (n, 3))
    sliders = hand_sliders(SHELL, points)
    inside = np.all((sliders >= 0.2) & (sliders <= 0.7), axis=1)
    box = float(np.prod(bounds[:, 1] - bounds[:, 0]))
    expected = box * inside.mean()
    sigma = box * math.sqrt(inside.mean() * (1.0 - inside.mean()) / n)
    volumes = [workspace(SHELL, m, condition_limits=LOOSE).volume for m in (10, 20, 40)]
    errors = [abs(v - expected) for v in volumes]
    assert errors[2] < errors[0] and errors[2] < 4 * sigma + 2e-3 * expected, (volumes, expected)
    # Closed form: inside one leg's half shell, (2/3) pi (R^3 - r^3).
    outer, inner = 0.7 + SHELL.piston_length, 0.2 + SHELL.piston_length
    assert volumes[2] < 2.0 / 3.0 * math.pi * (outer**3 - inner**3)
    # Tighter limits, smaller region.
    assert volumes[2] < workspace(PAPER, 40, condition_limits=LOOSE).volume


def test_grid_bounds_hold_everything_reachable():
    bounds = reach_bounds(PAPER)
    reach = PAPER.cylinder_length + PAPER.piston_length
    assert bounds[2].tolist() == [0.0, reach]  # below the base, as deep as a whole leg
    rng = np.random.default_rng(3)
    # Points just outside the box, on every side: none is reachable (by hand too).
    points = rng.uniform(bounds[:, 0] - 0.3, bounds[:, 1] + 0.3, (200_000, 3))
    outside = np.any((points < bounds[:, 0]) | (points > bounds[:, 1]), axis=1)
    points = points[outside & (points[:, 2] > 0.0)]
    reachable, _ = reachable_poses(PAPER, points, condition_limits=LOOSE)
    assert not np.any(reachable)
    sliders = hand_sliders(PAPER, points)
    assert not np.any(np.all((sliders >= 0.0) & (sliders <= PAPER.cylinder_length), axis=1))


@pytest.mark.parametrize(
    "manipulator",
    [
        PAPER,
        upu3.Manipulator(
            base_axis="tangent",
            limits={"stroke": (0.1, 0.8), "phi10_deg": (-25, 25), "phi21_deg": (-30, 20)},
        ),
    ],  # fmt: skip
    ids=["paper", "tangent-with-angle-limits"],
)
def test_reachable_points_solve_and_unreachable_ones_are_refused(manipulator):
    condition = 300.0
    space = workspace(
        manipulator, 12, condition_limits=upu3.ConditionLimits(warning=condition, error=condition)
    )
    limits = upu3.ConditionLimits(warning=condition, error=condition)
    points = space.points()
    assert 40 < points.shape[0] < space.resolution**3
    zero = np.zeros_like(points)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # reachable: not even near a limit
        result = upu3.inverse_dynamics(manipulator, points, zero, zero, condition_limits=limits)
    assert np.all(np.isfinite(result.force))
    grid = np.stack(np.meshgrid(*space.axes, indexing="ij"), -1)
    refused = grid[~space.reachable]
    kinds = set()
    for point in refused:
        with pytest.raises(upu3.Upu3Error) as caught:
            upu3.inverse_dynamics(
                manipulator, point, np.zeros(3), np.zeros(3), condition_limits=limits
            )
        kinds.add(type(caught.value).__name__)
    assert "UnreachablePoseError" in kinds, kinds
    if manipulator is not PAPER:
        assert "LimitError" in kinds, kinds


def test_dexterity_is_the_condition_of_the_finite_difference_jacobian():
    space = workspace(PAPER, 12)
    points = space.points()[::37]
    reported = space.condition[space.reachable][::37]
    step = 1e-6
    for point, value in zip(points, reported, strict=True):
        jacobian = np.empty((3, 3))  # d lambda_i / d G_k by central differences, by hand
        for k in range(3):
            shift = np.zeros(3)
            shift[k] = step
            up = hand_sliders(PAPER, (point + shift)[None])[0]
            down = hand_sliders(PAPER, (point - shift)[None])[0]
            jacobian[:, k] = (up - down) / (2.0 * step)
        # The library's one condition number: Frobenius, ||J||_F ||J^-1||_F.
        frobenius = np.linalg.norm(jacobian) * np.linalg.norm(np.linalg.inv(jacobian))
        assert value == pytest.approx(frobenius, rel=1e-6)
    assert np.all(reported >= 3.0 * (1.0 - 1e-12))  # 3 for orthogonal legs


@pytest.mark.parametrize("worst", [True, False])
def test_check_prints_the_condition_number_workspace_prints_for_the_same_pose(
    capsys, tmp_path, worst
):
    """One quantity, one name (#18, item 10): the actuation condition number ``check``
    prints at a pose is the dexterity ``workspace`` reports there (its worst and its best
    pose of the grid, from the CLI's own JSON)."""
    status, out, _ = run(capsys, "workspace", "--resolution", "6", "--format", "json", "--quiet")
    assert status == 0
    summary = json.loads(out)
    space = workspace(PAPER, 6)
    values = space.condition[space.reachable]
    pick = np.argmax(values) if worst else np.argmin(values)
    point = space.points()[pick]
    expected = summary["condition_max"] if worst else summary["condition_min"]
    assert values[pick] == pytest.approx(expected, rel=1e-12)
    x, y, z = (float(value) for value in point)
    rows = "".join(f"{t},{x!r},{y!r},{z!r}\n" for t in range(6))
    table = tmp_path / "pose.csv"
    table.write_text("t,x,y,z\n" + rows)
    status, out, err = run(capsys, "check", "--trajectory", str(table), "--times", "0,5")
    assert status == 0, err
    line = next(x for x in out.splitlines() if x.startswith("largest actuation condition number:"))
    assert float(line.split(":")[1]) == pytest.approx(expected, rel=5e-3)  # printed to 3 digits
    assert "conditioning" not in out
    assert f"actuation condition number <= {expected:.3g}" in out  # the verdict's, the same


def test_bad_arguments_are_refused():
    with pytest.raises(upu3.MotionError, match=r"resolution = 1: must be an integer from 2"):
        workspace(PAPER, 1)
    with pytest.raises(upu3.MotionError, match=r"resolution = 2.5: must be an integer"):
        workspace(PAPER, 2.5)
    with pytest.raises(upu3.MotionError, match=r"condition_limits = 1000.0: expected a upu3"):
        workspace(PAPER, 4, condition_limits=1e3)


# ------------------------------------------------------------------ the command line
def test_json_summary(capsys):
    status, out, err = run(capsys, "workspace", "--format", "json", "--resolution", "12")
    assert status == 0 and err == ""
    summary = json.loads(out)
    keys = ("volume", "bounds", "reachable_bounds", "resolution", "cell_count",
            "reachable_count", "cell_size", "condition_min", "condition_max", "files")  # fmt: skip
    for key in keys:
        assert key in summary, key
    assert summary["resolution"] == 12 and summary["cell_count"] == 12**3
    assert summary["volume"] == pytest.approx(workspace(PAPER, 12).volume, rel=1e-15)
    assert summary["files"] == []


@pytest.mark.slow
def test_figures_are_written_all_or_nothing(tmp_path, capsys):
    out = tmp_path / "ws"
    status, text, err = run(capsys, "workspace", "--resolution", "8", "--out", str(out))
    assert status == 0 and err == ""
    names = sorted(p.name for p in out.iterdir())
    assert names == ["workspace_3d.png", "workspace_3d.svg", "workspace_slices.png",
                     "workspace_slices.svg"]  # fmt: skip
    assert text.startswith("volume: ") and f"wrote 4 files to {out}" in text
    # Into an existing folder: the other files stay, the figures are replaced.
    (out / "notes.txt").write_text("mine")
    status, _, _ = run(capsys, "workspace", "--resolution", "6", "--out", str(out))
    assert status == 0 and (out / "notes.txt").read_text() == "mine"
    # Into a file: refused in one line, nothing written beside it.
    blocker = tmp_path / "file"
    blocker.write_text("x")
    before = sorted(p.name for p in tmp_path.iterdir())
    one_line_error(*run(capsys, "workspace", "--resolution", "6", "--out", str(blocker)))
    assert sorted(p.name for p in tmp_path.iterdir()) == before


@pytest.mark.parametrize("value", ["1", "401", "ten", "4.5", "-3"])
def test_bad_resolution_is_one_line(capsys, value):
    status, out, err = run(capsys, "workspace", "--resolution", value)
    one_line_error(status, out, err)
    assert "--resolution" in err


def test_progress_bar_only_on_a_terminal(monkeypatch):
    class Terminal(io.StringIO):
        def isatty(self):
            return True

    monkeypatch.setattr("sys.stderr", io.StringIO())
    assert workspace_command._progress_bar(10**6, quiet=False) is None  # not a terminal
    terminal = Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert workspace_command._progress_bar(10**6, quiet=True) is None
    assert workspace_command._progress_bar(100, quiet=False) is None  # too quick to show
    bar = workspace_command._progress_bar(10**6, quiet=False)
    assert bar is not None
    bar.close()


def test_limits_shrink_the_workspace_on_the_command_line(tmp_path, capsys):
    config = tmp_path / "limited.toml"
    config.write_text("[limits]\nstroke = [0.2, 0.7]\nphi10_deg = [-20, 20]\n")
    status, out, _ = run(capsys, "workspace", "--config", str(config), "--format", "json",
                         "--resolution", "12")  # fmt: skip
    limited = json.loads(out)["volume"]
    status, out, _ = run(capsys, "workspace", "--format", "json", "--resolution", "12")
    assert status == 0 and 0.0 < limited < json.loads(out)["volume"]


def test_slices_figure_labels_stay_clear_and_the_colour_bar_reads_plain_numbers():
    """#18 item 19: no axis label or tick label of a slice reaches into another panel
    (the y0 labels of the middle and right columns did), and the logarithmic colour bar
    is labelled with plain numbers (it read 3x10^0, 4x10^0 over a range within a decade)."""
    import re

    from upu3.app.workspace_plots import slices_figure

    designer = upu3.Manipulator(
        base_radius=0.35, platform_radius=0.12, height=0.5, twist_deg=20.0,
        cylinder_length=0.55, piston_length=0.45, base_axis="tangent",
        limits={"stroke": [0.02, 0.53], "phi10_deg": [-40, 40], "phi21_deg": [-40, 40]},
    )  # fmt: skip
    space = workspace(designer, 14)
    values = space.condition[space.reachable]
    assert values.max() / values.min() < 10.0  # within a decade: only minor log ticks
    figure = slices_figure(space, "slices")
    figure.canvas.draw()
    renderer = figure.canvas.get_renderer()
    panels = [
        axes for axes in figure.axes if axes.get_visible() and axes.get_label() != "<colorbar>"
    ]
    bar = next(axes for axes in figure.axes if axes.get_label() == "<colorbar>")
    assert len(panels) >= 4
    for axes in panels:
        texts = [axes.yaxis.label, axes.xaxis.label]
        texts += [t for t in axes.get_yticklabels() + axes.get_xticklabels() if t.get_text()]
        for text in texts:
            if not text.get_visible() or not text.get_text():
                continue
            box = text.get_window_extent(renderer)
            for other in panels:
                if other is not axes:
                    assert not box.overlaps(other.get_window_extent(renderer)), text.get_text()
    labels = [
        t.get_text() for t in bar.get_yticklabels(minor=False) + bar.get_yticklabels(minor=True)
    ]
    labels = [label for label in labels if label]
    assert len(labels) >= 2, labels
    for label in labels:
        assert re.fullmatch(r"\d+(\.\d+)?", label), labels  # no 3x10^0, no mathtext
    assert "3: isotropic" in bar.get_ylabel()
    import matplotlib.pyplot as plt

    plt.close(figure)
