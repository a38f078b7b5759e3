"""The sweep's compiled condition numbers are the library's actuation condition numbers."""

from __future__ import annotations

import numpy as np

from upu3.analysis.sweep_condition import leg_condition
from upu3.conditioning import actuation_condition


def test_leg_condition_is_actuation_condition_of_the_unit_legs():
    rng = np.random.default_rng(7)
    designs, samples = 6, 40
    position = rng.normal(size=(designs, samples, 3)) * 0.05 + [0.0, 0.0, 0.8]
    base_joints = rng.normal(size=(designs, 3, 3)) * 0.5
    offsets = rng.normal(size=(designs, 3, 3)) * 0.2
    # Design 2: all three legs through one point (A4 - A1 equal for every leg), singular.
    base_joints[2], offsets[2] = 0.0, 0.1
    got = leg_condition(position, base_joints, offsets)
    legs = position[:, :, None, :] + (offsets - base_joints)[:, None, :, :]  # (D, S, 3, 3)
    unit = legs / np.linalg.norm(legs, axis=3, keepdims=True)
    expected = actuation_condition(unit.reshape(-1, 3, 3)).reshape(designs, samples)
    assert got.shape == (designs, samples)
    finite = np.isfinite(expected)
    assert finite.sum() == (designs - 1) * samples
    np.testing.assert_allclose(got[finite], expected[finite], rtol=1e-12)
    assert np.all(np.isinf(got[2]))
