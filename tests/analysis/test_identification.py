"""Identification: from forces simulated with other parameters, the base parameters come
back (exactly without noise, within three standard deviations with it), the identified
model predicts a held-out run, and bad runs are refused in one line."""

from __future__ import annotations

import dataclasses
import json
import re
import tomllib

import numpy as np
import pytest
from conftest import one_line_error, run

import upu3
from upu3.analysis.identification import FitWarning, identify, validate

NOMINAL = upu3.Manipulator()
# The "real" machine: other masses, centres of mass, inertias, and friction.
TRUE = dataclasses.replace(
    NOMINAL, cylinder_mass=1.3, piston_mass=0.9, platform_mass=6.2, cylinder_com=0.45,
    piston_com=0.32, cylinder_inertia=(0.012, 0.36, 0.35), piston_inertia=(0.3, 0.31, 0.012),
    viscous_friction=(30.0, 25.0, 35.0), coulomb_friction=(2.0, 3.0, 1.5),
)  # fmt: skip


def _motion(t, phase=0.0):
    """Three sines of unrelated frequencies about the central pose (m, m/s, m/s^2)."""
    w = 2 * np.pi * np.array([0.7, 1.1, 0.9])
    amplitude = np.array([0.04, 0.04, 0.05])
    angle = w * t[:, None] + np.array([0.0, 1.0, 2.0]) + phase
    start = np.sin(np.array([0.0, 1.0, 2.0]) + phase)
    position = NOMINAL.central_position + amplitude * (np.sin(angle) - start)
    return position, amplitude * w * np.cos(angle), -amplitude * w**2 * np.sin(angle)


def _run(duration, rate, phase=0.0):
    """A run of TRUE: times, sliders, forces (and G's motion)."""
    t = np.arange(round(duration * rate)) / rate
    p, v, a = _motion(t, phase)
    result = upu3.inverse_dynamics(TRUE, p, v, a, reactions=False)
    return t, result.joint_position[:, :, 2], result.force, (p, v, a)


def _csv(path, t, sliders, forces):
    columns = ["t", "lambda32_A", "lambda32_B", "lambda32_C", "f_A", "f_B", "f_C"]
    rows = np.column_stack([t, sliders, forces])
    path.write_text(
        ",".join(columns) + "\n" + "\n".join(",".join(map(repr, r)) for r in rows.tolist()) + "\n"
    )
    return str(path)


@pytest.fixture(scope="module")
def noise_free():
    t, sliders, forces, _ = _run(3.0, 200.0)
    return t, sliders, forces, identify(NOMINAL, t, forces, sliders=sliders)


def test_noise_free_base_parameters_are_exact(noise_free):
    _, _, _, found = noise_free
    true_base = found.base.matrix @ upu3.parameters(TRUE)[0]
    np.testing.assert_allclose(found.base_values, true_base, rtol=1e-6)
    # What the data identify alone is the true value; the result is a physical machine.
    truth = upu3.parameters(TRUE)[0]
    np.testing.assert_allclose(found.values[found.identified], truth[found.identified], rtol=1e-6)
    assert found.left_out > 0 and found.samples + found.left_out == 600
    assert found.condition > 1.0 and np.all(found.rms_residual < 1e-5)


def test_identified_model_predicts_a_held_out_run(noise_free):
    _, _, _, found = noise_free
    t, sliders, forces, (p, v, a) = _run(2.0, 200.0, phase=0.7)
    check = validate(found.manipulator, t, forces, sliders=sliders)
    assert check["relative_all"] < 1e-6
    # The written file gives the same forces to every command.
    again = upu3.Manipulator.from_mapping(tomllib.loads(found.manipulator.to_toml()))
    np.testing.assert_allclose(
        upu3.inverse_dynamics(again, p, v, a).force, forces, rtol=0, atol=1e-6
    )
    # The nominal model does not: the identification mattered.
    assert validate(NOMINAL, t, forces, sliders=sliders)["relative_all"] > 0.05


@pytest.mark.parametrize(
    "duration", [4.0, pytest.param(20.0, marks=pytest.mark.slow)]
)  # s at 500 Hz: a short run, and the 20 s one of the issue that asked for identification
def test_with_noise_within_three_standard_deviations(duration):
    rng = np.random.default_rng(7)
    t, sliders, forces, _ = _run(duration, 500.0)
    sliders = sliders + rng.normal(0.0, 1e-6, sliders.shape)
    measured = forces + rng.normal(0.0, 0.2, forces.shape)
    found = identify(NOMINAL, t, measured, sliders=sliders)
    true_base = found.base.matrix @ upu3.parameters(TRUE)[0]
    assert np.all(np.abs(found.base_values - true_base) <= 3.0 * found.base_std)
    assert np.all(found.base_std > 0.0)
    np.testing.assert_allclose(found.rms_residual, 0.2, rtol=0.1)  # the forces' noise
    t, sliders, forces, _ = _run(2.0, 500.0, phase=0.7)
    noisy = sliders + rng.normal(0.0, 1e-6, sliders.shape)
    assert validate(found.manipulator, t, forces, sliders=noisy)["relative_all"] < 0.01


def test_cli_identify_writes_a_manipulator_and_validates(capsys, tmp_path):
    t, sliders, forces, _ = _run(3.0, 200.0)
    run_csv = _csv(tmp_path / "run.csv", t, sliders, forces)
    t2, sliders2, forces2, _ = _run(2.0, 200.0, phase=0.7)
    other = _csv(tmp_path / "other.csv", t2, sliders2, forces2)
    out = tmp_path / "identified.toml"
    status, text, err = run(capsys, "identify", "--measurements", run_csv, "-o", str(out),
                            "--validate", other)  # fmt: skip
    assert status == 0, err
    assert "condition number of the scaled regressor" in text and "validation on" in text
    assert "actuators.viscous[A]" in text and "RMS residual" in text
    written = upu3.Manipulator.from_toml(out)
    np.testing.assert_allclose(written.viscous_friction, (30.0, 25.0, 35.0), rtol=1e-6)
    # The file on standard output, the report then on standard error.
    status, text, err = run(
        capsys, "identify", "--measurements", run_csv, "--format", "json", "-o", "-"
    )
    assert status == 0, err
    assert tomllib.loads(text)["actuators"]["coulomb"] == pytest.approx([2.0, 3.0, 1.5])
    data = json.loads(err)
    names = [entry["name"] for entry in data["parameters"]]
    assert names == list(upu3.parameters(NOMINAL)[1]) and data["condition"] > 1.0


def test_forces_no_parameters_fit_are_said():
    t, sliders, forces, _ = _run(1.5, 200.0)
    swapped = forces[:, ::-1] * np.array([1.0, -1.0, 1.0])  # legs mixed up, a sign wrong
    with pytest.warns(FitWarning, match="no physical parameters"):
        found = identify(NOMINAL, t, swapped, sliders=sliders)
    # Still a physical machine: by least squares constrained to physical parameters.
    assert found.constrained
    assert found.manipulator.platform_mass > 0.0 and min(found.manipulator.piston_inertia) > 0.0


@pytest.mark.parametrize(
    ("edit", "words"),
    [
        (lambda t, s, f: (t[:15], s[:15], f[:15]), "at least 20"),
        (lambda t, s, f: (t[:150], s[:150], f[:150]), "leaves out"),
        (lambda t, s, f: (t[::-1], s, f), "must increase"),
        (lambda t, s, f: (t, np.where(np.arange(len(t))[:, None] == 9, np.nan, s), f),
         "not finite"),
        (lambda t, s, f: (t, s, f), "excites too little"),
    ],
)  # fmt: skip
def test_bad_runs_refused_in_one_line(capsys, tmp_path, noise_free, edit, words):
    t, sliders, forces, _ = noise_free
    if words == "excites too little":  # at rest at the central pose
        sliders = np.broadcast_to(sliders[0], sliders.shape)
        forces = np.broadcast_to(forces[0], forces.shape)
    t, sliders, forces = edit(t, sliders, forces)
    path = tmp_path / "bad.csv"
    _csv(path, t, sliders, forces)
    if words == "not finite":
        path.write_text(path.read_text().replace("nan", "nan"))
    status, out, err = run(capsys, "identify", "--measurements", str(path))
    one_line_error(status, out, err)
    assert words in err, err
    if words == "excites too little":  # the rank, and as many combinations as it lacks
        rank, count = map(int, re.search(r"rank (\d+) for (\d+) base", err).groups())
        assert rank < count and f"({count - rank} in all)" in err, err


@pytest.mark.parametrize(
    ("header", "words"),
    [
        ("t,lambda32_A,lambda32_B,lambda32_C,f_A,f_B", "missing column(s) f_C"),
        ("t,lambda32_A,lambda32_B,lambda32_C,f_A,f_B,F_c", "did you mean 'f_C'"),
        ("t,lambda32_A,lambda32_b,lambda32_C,f_A,f_B,f_C", "did you mean 'lambda32_B'"),
    ],
)
def test_missing_or_misspelt_columns(capsys, tmp_path, header, words):
    path = tmp_path / "bad.csv"
    path.write_text(header + "\n" + "\n".join(",".join(["0.1"] * len(header.split(",")))
                                               for _ in range(30)) + "\n")  # fmt: skip
    status, out, err = run(capsys, "identify", "--measurements", str(path))
    one_line_error(status, out, err)
    assert words in err, err


@pytest.mark.parametrize(
    ("keywords", "words"),
    [
        ({"forces": np.full((400, 3), np.nan)}, r"forces\[0\] = \[nan, nan, nan\]: not finite"),
        ({"forces": np.zeros((400, 2))}, r"forces: shape \(400, 2\)"),
        ({"positions": np.zeros((400, 3)), "sliders": None}, "velocities and accelerations"),
        ({"cutoff": 150.0}, r"cutoff = 150.0: must be > 0 and below half the sampling rate"),
        ({"times": np.r_[0.0, np.cumsum(np.full(399, 0.005)) * 1.01 ** np.arange(399)]},
         "uniform sampling"),
    ],
)  # fmt: skip
def test_library_refuses_bad_arrays(keywords, words):
    arguments = {"times": np.arange(400) / 200.0, "forces": np.zeros((400, 3)),
                 "sliders": np.full((400, 3), 0.3)} | keywords  # fmt: skip
    if "positions" in keywords:
        arguments["velocities"] = np.zeros((400, 3))
    from upu3.errors import MotionError

    with pytest.raises(MotionError, match=words):
        identify(NOMINAL, **arguments)


def test_given_derivatives_need_no_uniform_sampling():
    """G's velocities and accelerations given: no filter, so any increasing times do."""
    t = np.sort(np.random.default_rng(3).uniform(0.0, 2.5, 200))
    p, v, a = _motion(t)
    forces = upu3.inverse_dynamics(TRUE, p, v, a, reactions=False).force
    found = identify(NOMINAL, t, forces, positions=p, velocities=v, accelerations=a)
    assert found.cutoff is None and found.left_out == 0
    np.testing.assert_allclose(
        found.base_values, found.base.matrix @ upu3.parameters(TRUE)[0], rtol=1e-9
    )
