"""Paths (issue 23, item 1): every trajectory kind's geometry by arc length.

Each path's tangent and curvature are checked against central differences of its own
positions and tangents, and the arc-length property ``|dp/ds| = 1`` (with ``s`` measured,
not assumed: the chord sums of a fine sampling converge to ``length``)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import upu3
from upu3.errors import MotionError
from upu3.motion.path import ChainPath, HelixPath, LinePath, segments_path
from upu3.motion.path_curve import CurvePath, path_from
from upu3.motion.table import TableMotion

CORNERS = [[0.0, 0.0, 1.0], [0.1, 0.0, 1.0], [0.1, 0.08, 1.05], [0.0, 0.1, 1.05]]


def kinds():
    m = upu3.Manipulator.paper()
    cosine = upu3.paper_motion("combined", m)
    waypoints = upu3.WaypointMotion(CORNERS, [0.5, 0.5, 0.5])
    helix = upu3.HelixMotion((0.0, 0.0, 1.0), 0.05, 1.25, 0.04, 2.0)
    times = np.linspace(0.0, 3.0, 31)
    table = TableMotion(
        times, cosine.evaluate(times).position + [0, 0.02, 0] * np.sin(times)[:, None]
    )
    return {
        "cosine": path_from(cosine),
        "segments": path_from(waypoints),
        "blended": path_from(waypoints, blend_radius=0.02),
        "spline": path_from(waypoints, shape="spline"),
        "helix": path_from(helix),
        "table": path_from(table),
    }


PATHS = kinds()


@pytest.mark.parametrize("name", sorted(PATHS))
def test_derivatives_against_central_differences(name):
    path = PATHS[name]
    L = path.length
    h = 1e-5 * L
    # Away from the joints of a chain, where the curvature jumps (line to arc).
    s = np.linspace(0.013 * L, 0.987 * L, 37)
    if isinstance(path, ChainPath):
        s = s[np.min(np.abs(s[:, None] - path.knots[None, :]), axis=1) > 2 * h]
    here, ahead, behind = path.evaluate(s), path.evaluate(s + h), path.evaluate(s - h)
    slope = (ahead.position - behind.position) / (2 * h)
    bend = (ahead.tangent - behind.tangent) / (2 * h)
    scale = 1.0 + np.max(np.abs(here.curvature))
    assert np.abs(slope - here.tangent).max() < 1e-7
    assert np.abs(bend - here.curvature).max() < 1e-5 * scale
    assert np.abs(np.linalg.norm(here.tangent, axis=1) - 1.0).max() < 1e-12
    # The curvature vector is normal to the tangent.
    assert np.abs(np.sum(here.tangent * here.curvature, axis=1)).max() < 1e-9 * scale


@pytest.mark.parametrize("name", sorted(PATHS))
def test_length_is_the_arc_length(name):
    path = PATHS[name]
    s = np.linspace(0.0, path.length, 20001)
    if isinstance(path, ChainPath):  # the corners themselves, where chords would cut
        s = np.union1d(s, path.knots[:-1])
    chords = np.linalg.norm(np.diff(path.evaluate(s).position, axis=0), axis=1).sum()
    assert chords == pytest.approx(path.length, rel=1e-7)
    ends = path.evaluate([0.0, path.length]).position
    assert np.linalg.norm(ends[0] - ends[1]) > 0.0


def test_paths_start_and_end_where_the_motions_do():
    m = upu3.Manipulator.paper()
    for motion in (
        upu3.paper_motion("vertical", m),
        upu3.WaypointMotion(CORNERS, [0.5, 0.5, 0.5]),
        upu3.HelixMotion((0.0, 0.0, 1.0), 0.05, 1.25, 0.04, 2.0),
    ):
        path = path_from(motion)
        ends = motion.evaluate([0.0, motion.duration]).position
        np.testing.assert_allclose(path.evaluate([0.0, path.length]).position, ends, atol=1e-12)


def test_helix_length_by_hand():
    # One turn of radius 0.05 m rising 0.04 m: sqrt((2 pi 0.05)^2 + 0.04^2).
    assert HelixPath((0, 0, 1), 0.05, 1.0, 0.04).length == pytest.approx(
        math.sqrt((2 * math.pi * 0.05) ** 2 + 0.04**2), rel=1e-15
    )


def test_sharp_corners_split_the_path_and_blends_round_them():
    sharp = segments_path(CORNERS)
    assert [piece.length for piece in sharp.pieces()] == pytest.approx([0.1, 0.0943398, 0.1019804])
    blended = segments_path(CORNERS, 0.02)
    assert len(blended.pieces()) == 1
    assert blended.length < sharp.length  # an arc cuts each corner
    # A right angle blended with radius r: the corner loses 2 r - pi r / 2 of length.
    right = segments_path([[0, 0, 1], [0.1, 0, 1], [0.1, 0.1, 1]], 0.02)
    assert right.length == pytest.approx(0.2 - 0.04 + math.pi * 0.02 / 2, rel=1e-14)
    # Points in a straight line make no corner.
    assert len(segments_path([[0, 0, 1], [0.05, 0, 1], [0.1, 0, 1]]).pieces()) == 1


@pytest.mark.parametrize(
    "make, words",
    [
        (lambda: segments_path(CORNERS, 0.5), "blend_radius = 0.5 m: the blend at points[1] needs"),
        (lambda: segments_path(CORNERS, -1.0), "blend_radius = -1.0: must be"),
        (
            lambda: segments_path([[0, 0, 1], [0, 0, 1]]),
            "points[0] = [0.0, 0.0, 1.0] and points[1]",
        ),
        (lambda: segments_path([[0, 0, 1], [0.1, 0, 1], [0, 0, 1]], 0.01), "turns back"),
        (lambda: CurvePath([[0, 0, 1]]), "at least 2 points"),
        (
            lambda: path_from(
                TableMotion([0.0, 1.0], [[0, 0, 1]] * 2, [[0] * 3] * 2, [[0] * 3] * 2)
            ),
            "a path of one point",
        ),
        (lambda: path_from(upu3.paper_motion("vertical"), blend_radius=0.1), "waypoint"),
        (lambda: LinePath((0, 0, 1), (0, 0, 1.1)).evaluate([0.2]), "arc_length[0] = 0.2 m"),
    ],
)
def test_bad_paths_are_refused_in_words(make, words):
    with pytest.raises(MotionError) as error:
        make()
    assert words in str(error.value)
