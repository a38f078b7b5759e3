"""The control loop (issue 23, item 4): computed torque against the mechanism's forward
dynamics, a fraction of a second of simulated time each (20 ms at 1 kHz)."""

from __future__ import annotations

import json

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.errors import MotionError
from upu3.simulation.control import perturbed, simulate_control

SPAN = 0.02  # s


@pytest.fixture(scope="module")
def paper():
    m = upu3.Manipulator.paper()
    return m, upu3.paper_motion("combined", m)


def test_with_the_exact_model_computed_torque_tracks_to_the_integrators_tolerance(paper):
    m, motion = paper
    result = simulate_control(m, motion, duration=SPAN)
    assert result.peak_error < 1e-9  # m; the PD alone misses by millimetres
    assert result.peak_error_pd > 1e-4
    # The forces applied are the mechanism's own for the motion (to the midpoint rule's
    # hold: the feed-forward at the middle of each sampling interval).
    assert np.abs(result.force_error).max() < 1e-2
    assert len(result.times) == 21 and result.times[-1] == pytest.approx(SPAN)


def test_with_a_heavier_mechanism_computed_torque_beats_the_pd_alone(paper):
    m, motion = paper
    result = simulate_control(m, motion, duration=SPAN, model_error=0.2)
    assert result.rms_error < result.rms_error_pd
    assert result.rms_error > 1e-7  # the model error shows
    figures = result.to_dict()
    assert figures["call_us_median"] > 0.0
    assert figures["call_us_median"] <= figures["call_us_p99"] <= figures["call_us_max"]
    assert result.call_us.shape == result.times.shape


def test_a_perturbed_mechanism_weighs_more_by_its_error(paper):
    m, motion = paper
    at = motion.evaluate([0.0, 1.0])
    forces = [
        upu3.inverse_dynamics(mech, at.position, at.velocity, at.acceleration).force
        for mech in (m, perturbed(m, 0.2))
    ]
    np.testing.assert_allclose(forces[1], 1.2 * forces[0], rtol=1e-12)


@pytest.mark.parametrize(
    "options, words",
    [
        ({"rate": 0.0}, "rate = 0.0: must be a finite number > 0.0 Hz"),
        ({"model_error": -1.0}, "model_error = -1.0"),
        ({"noise": -1e-3}, "noise = -0.001: must be >= 0 m"),
        ({"duration": 4.0}, "duration = 4.0 s: must be > 0 and within"),
        ({"rate": 1.0, "duration": 0.5}, "less than one sample"),
    ],
)
def test_bad_control_options_are_refused(paper, options, words):
    m, motion = paper
    with pytest.raises(MotionError) as error:
        simulate_control(m, motion, **options)
    assert words in str(error.value)


def test_control_command_reports_the_issue_keys(capsys, tmp_path):
    out = tmp_path / "run.csv"
    argv = ["control", "--case", "vertical", "--span", "0.01", "--model-error", "20"]
    status, text, err = run(capsys, *argv, "--format", "json", "-o", str(out))
    assert status == 0, err
    figures = json.loads(text)
    assert set(figures) >= {
        "rms_error", "peak_error", "rms_error_pd", "peak_error_pd",
        "call_us_median", "call_us_p99", "call_us_max",
    }  # fmt: skip
    rows = out.read_text().splitlines()
    assert rows[0].startswith("t,ex,ey,ez") and len(rows) == 12
    status, text, err = run(capsys, *argv[:-2], "--span", "0.005")
    assert status == 0, err
    assert "a 1 kHz loop (1000 us a call)" in text and "a 10 kHz loop" in text
    status, text, err = run(capsys, "control", "--rate", "0", "--span", "0.01")
    one_line_error(status, text, err)
    assert "--rate" in err
