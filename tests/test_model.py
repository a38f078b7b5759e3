"""The manipulator model and its TOML description."""

from __future__ import annotations

import numpy as np
import pytest

import upu3

FULL = """
[geometry]
base_radius = 0.6
platform_radius = 0.2
height = 0.8
twist_deg = 30.0
cylinder_length = 1.0
piston_length = 0.6
[mass]
cylinder = 1.0
piston = 0.75
platform = 5.0
cylinder_com = 0.5
piston_com = 0.3
[inertia]
reference = "joint"
cylinder = [0.01, 0.325, 0.325]
piston = [0.325, 0.325, 0.01]
[environment]
gravity = 9.81
"""


def test_issue_layout_gives_the_paper(tmp_path):
    path = tmp_path / "m.toml"
    path.write_text(FULL)
    assert upu3.Manipulator.from_toml(path) == upu3.Manipulator.paper()
    empty = tmp_path / "empty.toml"
    empty.write_text("")
    assert upu3.Manipulator.from_toml(empty) == upu3.Manipulator.paper()


def test_inertia_about_centre_of_mass_is_shifted_to_the_joints(tmp_path):
    # Parallel-axis theorem by hand: cylinder 0.075 + 1.0 * 0.5^2 = 0.325,
    # piston 0.2575 + 0.75 * 0.3^2 = 0.325; the moments about the leg axis do not change.
    path = tmp_path / "com.toml"
    path.write_text(
        '[inertia]\nreference = "com"\ncylinder = [0.01, 0.075, 0.075]\n'
        "piston = [0.2575, 0.2575, 0.01]\n"
    )
    m = upu3.Manipulator.from_toml(path)
    np.testing.assert_allclose(m.cylinder_inertia, (0.01, 0.325, 0.325), rtol=1e-14)
    np.testing.assert_allclose(m.piston_inertia, (0.325, 0.325, 0.01), rtol=1e-14)
    np.testing.assert_allclose(m.cylinder_inertia_com, (0.01, 0.075, 0.075), rtol=1e-13)


def test_centres_of_mass_default_to_mid_length():
    m = upu3.Manipulator.from_mapping({"geometry": {"cylinder_length": 0.9, "piston_length": 0.5}})
    assert m.cylinder_com == 0.45 and m.piston_com == 0.25


def test_constants_of_eq1_are_derived():
    m = upu3.Manipulator(height=0.9, twist_deg=20.0)
    nu = np.radians(20.0)
    assert np.tan(m.delta) * (0.6 - 0.2 * np.cos(nu)) == pytest.approx(0.2 * np.sin(nu))
    assert 0.2 * np.sin(nu) * np.tan(m.beta) == pytest.approx(0.9 * np.sin(m.delta))
    assert m.initial_slider == pytest.approx(0.9 / np.sin(m.beta) - 0.6)


@pytest.mark.parametrize(
    ("data", "needle"),
    [
        ({"geometri": {}}, "did you mean 'geometry'"),
        ({"mass": {"platfrom": 5}}, "did you mean 'platform'"),
        ({"mass": {"platform": 0}}, "mass.platform = 0.0: must be > 0"),
        ({"mass": {"platform": True}}, "expected a number"),
        ({"environment": {"gravity": float("inf")}}, "must be finite"),
        ({"inertia": {"reference": "centre"}}, "reference"),
        ({"inertia": {"piston": [0.325, 0.1, 0.01]}}, "triangle"),
        ({"inertia": {"cylinder": [0.01, 0.1, 0.1]}}, "must be > 0"),
        ({"mass": {"piston_com": 0.9}}, "piston_com"),
        ({"geometry": {"height": 2.0}}, "cannot be assembled"),
        ({"geometry": {"base_radius": 0.2, "twist_deg": 0.0}}, "vertical"),
    ],
)
def test_bad_descriptions_name_key_value_and_rule(data, needle):
    with pytest.raises(upu3.ConfigError, match=needle.replace("(", r"\(").replace(".", r"\.")):
        upu3.Manipulator.from_mapping(data)


def test_manipulator_is_immutable():
    m = upu3.Manipulator.paper()
    with pytest.raises(AttributeError):
        m.height = 1.0  # type: ignore[misc]


def test_base_axis_along_a_leg_is_refused():
    leg_a = upu3.Manipulator.paper().central_leg_vectors[0]
    axes = (tuple(leg_a), (0.0, 0.0, 1.0), (0.0, 0.0, 1.0))
    with pytest.raises(upu3.ConfigError, match="leg A lies along the first axis"):
        upu3.Manipulator(base_axis=axes)


def test_the_constant_model_is_built_once_and_every_method_takes_it():
    """Pinocchio's Model/Data split: the manipulator's constants are one frozen object,
    built with the manipulator; a method given that object computes exactly what it
    computes from the manipulator."""
    import dataclasses

    m = upu3.Manipulator.paper()
    assert m.model is m.model
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.model.height = 1.0
    motion = upu3.paper_motion("combined", m)
    for method in upu3.METHODS:
        a = upu3.solve_motion(m, motion, [0.0, 1.0, 2.5], method=method)
        b = upu3.solve_motion(m.model, motion, [0.0, 1.0, 2.5], method=method)
        np.testing.assert_array_equal(a.force, b.force)
        np.testing.assert_array_equal(a.holding_moment, b.holding_moment)


def test_lagrange_constants_are_named_in_the_generated_order():
    """The constants of the generated Lagrange equations are named fields whose order the
    generated module states (no positional tuple to keep in step by hand)."""
    from upu3.dynamics import _lagrange_generated as generated
    from upu3.model.constants import LegConstants

    assert LegConstants._fields == generated.LEG_CONSTANTS
    m = upu3.Manipulator(piston_mass=0.8, piston_com=0.2)
    leg = m.model.lagrange_constants[1]
    assert (leg.m3, leg.c3, leg.l3, leg.g) == (0.8, 0.2, m.piston_length, m.gravity)
    assert leg.beta == m.model.cylinder_offsets[1]
