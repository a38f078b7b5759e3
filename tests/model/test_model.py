"""The manipulator model and its TOML description."""

from __future__ import annotations

import dataclasses
import json
import math
import re
from pathlib import Path

import numpy as np
import pytest
from conftest import one_line_error, run
from hypothesis import given, settings
from hypothesis import strategies as st
from strategies import FUZZ, manipulators

import upu3
from upu3.model.declaration import SECTIONS as DECLARED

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


# --------------------------------------------- gravity's sign and numbers in the wrong unit
LENGTH_KEYS = {  # TOML key -> (attribute, a value in millimetres by mistake)
    "geometry.base_radius": ("base_radius", 350.0),
    "geometry.platform_radius": ("platform_radius", 120.0),
    "geometry.height": ("height", 500.0),
    "geometry.cylinder_length": ("cylinder_length", 550.0),
    "geometry.piston_length": ("piston_length", 450.0),
    "mass.cylinder_com": ("cylinder_com", 275.0),
    "mass.piston_com": ("piston_com", 225.0),
}
MASS_KEYS = {  # in grams by mistake
    "mass.cylinder": ("cylinder_mass", 1.5e6),
    "mass.piston": ("piston_mass", 2e5),
    "mass.platform": ("platform_mass", 3e6),
}


def _toml(key: str, value) -> str:
    section, name = key.split(".")
    return f"[{section}]\n{name} = {value}\n"


@pytest.mark.parametrize("key", [*LENGTH_KEYS, *MASS_KEYS])
def test_a_length_or_mass_in_the_wrong_unit_is_named_by_its_own_key(key, tmp_path):
    """base_radius = 350 (millimetres) was blamed on geometry.height; every length over
    100 m and mass over 1e5 kg is refused by its own key, the unit check first."""
    attribute, value = {**LENGTH_KEYS, **MASS_KEYS}[key]
    unit, smaller = ("metres", "millimetres") if key in LENGTH_KEYS else ("kilograms", "grams")
    expected = f"{key} = {value!r}: over " + ("100 m" if key in LENGTH_KEYS else "100000 kg")
    expected += f"; values are in {unit}, and {value:.12g} looks like {smaller}"
    path = tmp_path / "m.toml"
    path.write_text(_toml(key, value))
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator.from_toml(path)
    assert expected in str(caught.value)
    with pytest.raises(upu3.ConfigError) as caught:  # the Python API
        upu3.Manipulator(**{attribute: value})
    assert str(caught.value).startswith(expected.replace(key, attribute))
    with pytest.raises(upu3.ConfigError, match="looks like"):  # beyond the old 1e4 bound too
        upu3.Manipulator(**{attribute: value * 100})


def test_the_unit_check_allows_every_real_machine_and_names_the_stroke(tmp_path):
    m = upu3.Manipulator(
        base_radius=100.0,
        platform_radius=40.0,
        height=100.0,
        cylinder_length=100.0,
        piston_length=80.0,
        cylinder_inertia=(1.0, 5000.0, 5000.0),
        piston_inertia=(4000.0, 4000.0, 1.0),
    )
    assert m.base_radius == m.height == m.cylinder_length == 100.0  # at the bound: allowed
    assert upu3.Manipulator(platform_mass=1e5).platform_mass == 1e5
    for limits, where in (({"stroke": (20.0, 530.0)}, "limits.stroke[1] = 530.0"),):
        with pytest.raises(upu3.ConfigError, match=rf"^{re.escape(where)}: over 100 m.*"
                           "looks like millimetres"):  # fmt: skip
            upu3.Manipulator(limits=limits)
    path = tmp_path / "m.toml"
    path.write_text("[limits]\nstroke = [20, 530]\n")
    with pytest.raises(upu3.ConfigError, match=r"limits.stroke\[1\] = 530.0: over 100 m"):
        upu3.Manipulator.from_toml(path)
    with pytest.raises(
        upu3.ConfigError, match=r"= 1000000000000.0: over 100000 kg; values are in kilograms$"
    ):
        upu3.Manipulator(piston_mass=1e12)  # no smaller unit makes it a machine's


def test_a_sweep_of_lengths_in_millimetres_is_named_by_its_key():
    from upu3.analysis.sweep import parse_sweep_spec

    spec = {"sweep": {"grid": {"geometry.base_radius": [0.35, 350]}}}
    with pytest.raises(upu3.ConfigError, match="geometry.base_radius = 350.0: over 100 m"):
        parse_sweep_spec(spec, "spec.toml")
    spec = {"sweep": {"random": {"mass.platform": [5.0, 5000000], "count": 3}}}
    with pytest.raises(upu3.ConfigError, match="looks like grams"):
        parse_sweep_spec(spec, "spec.toml")
    spec = {"sweep": {"random": {"environment.gravity": [-9.81, 9.81], "count": 3}}}
    with pytest.raises(upu3.ConfigError, match="environment.gravity = -9.81: must be >= 0"):
        parse_sweep_spec(spec, "spec.toml")


def test_a_negative_gravity_is_refused_naming_the_key(tmp_path, capsys):
    """gravity = -9.81, as a z-up user writes it, gave the forces of an upward gravity."""
    from conftest import one_line_error, run

    path = tmp_path / "m.toml"
    path.write_text("[environment]\ngravity = -9.81\n")
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator.from_toml(path)
    text = str(caught.value)
    assert "environment.gravity = -9.81: must be >= 0" in text
    assert "magnitude" in text and "+z0" in text and "points down" in text
    with pytest.raises(upu3.ConfigError, match=r"^gravity = -9.81: must be >= 0"):
        upu3.Manipulator(gravity=-9.81)
    status, out, err = run(capsys, "solve", "--config", str(path))
    one_line_error(status, out, err)
    assert "environment.gravity = -9.81" in err
    assert upu3.Manipulator(gravity=0.0).gravity == 0.0  # no gravity: allowed
    path.write_text("[environment]\ngravity = 0\n")
    assert upu3.Manipulator.from_toml(path).gravity == 0.0


def _significant_digits(number: str) -> int:
    mantissa = number.lower().split("e")[0]
    return len(mantissa.replace("-", "").replace(".", "").lstrip("0").rstrip("0") or "0")


def test_config_writes_derived_numbers_to_15_digits_and_reads_back_the_same(tmp_path, capsys):
    """upu3 config wrote derived values as float reprs (platform = [0.05000000000000001,
    ...]); they are rounded to 15 significant digits, and the file read back is the same
    manipulator to that precision (a value given is written exactly, as given)."""
    from conftest import run

    path = tmp_path / "m.toml"
    path.write_text(
        "[geometry]\nbase_radius = 0.35\nplatform_radius = 0.12\nheight = 0.5\n"
        "twist_deg = 20\ncylinder_length = 0.55\npiston_length = 0.45\n"
        "[mass]\nplatform = 3.3\n"
        "[inertia]\ncylinder = [0.001, 0.1, 0.1]\npiston = [0.06, 0.06, 0.0007]\n"
        "[joints]\nbase_axis = [[0.1, 0.7, 0.3], [-0.8660254037844386, -0.5, 0.0], "
        "[0.7, -0.3, 0.1]]\n"
        "[limits]\nstroke = [0.02, 0.53]\nphi10_deg = [-40, 40]\n"
    )
    status, text, err = run(capsys, "config", "--config", str(path))
    assert status == 0, err
    numbers = re.findall(r"(?<![\w.])-?\d+\.\d+(?:e[-+]?\d+)?", text)
    assert "0.00330000000000000" not in text and len(numbers) > 20
    long = [n for n in numbers if _significant_digits(n) > 15]
    assert long == ["-0.8660254037844386"], long  # given: written as given
    assert "platform = [0.01188, 0.01188, 0.02376]" in text  # 3.3 * 0.12^2 / 4, derived
    given = upu3.Manipulator.from_toml(path)
    written = tmp_path / "written.toml"
    written.write_text(text)
    back = upu3.Manipulator.from_toml(written)
    for name in ("base_radius", "height", "cylinder_com", "piston_com", "platform_mass"):
        assert getattr(back, name) == pytest.approx(getattr(given, name), rel=1e-15)
    np.testing.assert_allclose(back.platform_inertia, given.platform_inertia, rtol=1e-15)
    for name in ("cylinder_inertia", "piston_inertia", "base_axis"):  # given: exactly
        assert getattr(back, name) == getattr(given, name)
    assert back.limits.stroke == given.limits.stroke
    np.testing.assert_allclose(back.model.base_joint_frames, given.model.base_joint_frames,
                               rtol=0, atol=1e-14)  # fmt: skip
    pose, zero = given.central_position + [0.01, 0.0, 0.02], np.zeros(3)
    np.testing.assert_allclose(
        upu3.inverse_dynamics(back, pose, zero, [0.1, 0.2, 0.3], reactions=False).force,
        upu3.inverse_dynamics(given, pose, zero, [0.1, 0.2, 0.3], reactions=False).force,
        rtol=1e-13,
    )


# --- a misplaced key of the file is suggested by meaning ----------------------------------


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("[mass]\ncylinder_mass = 2.0\n", "did you mean 'mass.cylinder'?"),
        ("[geometry]\ncylinder_mass = 2.0\n", "did you mean 'mass.cylinder'?"),
        ("[mass]\ncylinder_length = 0.5\n", "did you mean 'geometry.cylinder_length'?"),
        ("[geometry]\ngravity = 9.81\n", "did you mean 'environment.gravity'?"),
        ("[mass]\nplatform_mass = 9.0\n", "did you mean 'mass.platform'?"),
        ("[inertia]\ncylinder_inertia = [1, 1, 1]\n", "did you mean 'inertia.cylinder'?"),
        ("[mass]\nbase_axis = 'tangent'\n", "did you mean 'joints.base_axis'?"),
        ("[mass]\ncylinder_mas = 2.0\n", "did you mean 'mass.cylinder'?"),
        ("[geometry]\nbase_radus = 0.6\n", "did you mean 'base_radius'?"),
    ],
)
def test_config_keys_are_suggested_by_meaning(capsys, tmp_path, text, needle):
    path = tmp_path / "m.toml"
    path.write_text(text)
    status, out, err = run(capsys, "solve", "--config", str(path))
    one_line_error(status, out, err)
    assert needle in err, err


@pytest.mark.parametrize(
    ("document", "expected"),
    [
        ({"geometry": {"cylinder": 1.0}}, "did you mean 'mass.cylinder' or 'inertia.cylinder'?"),
        (
            {"cylinder_mass": 1.0},
            "cylinder_mass = 1.0 is not in a section; did you mean 'mass.cylinder'?",
        ),
        ({"platform": 5.0}, "platform = 5.0 is not in a section; did you mean 'mass.platform' or"),
        (
            {"mass": {"inertia": 1.0}},
            "unknown key 'mass.inertia'; [inertia] is a section of its own",
        ),
        ({"mass": {"platform": True}}, "mass.platform = true: expected a number"),
        ({"foo": 1}, "foo = 1 is not in a section; the sections are [geometry], [mass]"),
    ],
)
def test_config_keys_out_of_place_get_a_hint_by_meaning(document, expected):
    with pytest.raises(upu3.ConfigError) as raised:
        upu3.Manipulator.from_mapping(document, "my.toml")
    assert expected in str(raised.value)


# --- derived defaults: the centres of mass and the disc's inertia -------------------------


def _disc(mass: float, radius: float) -> tuple[float, float, float]:
    moment = mass * radius**2
    return (moment / 4.0, moment / 4.0, moment / 2.0)


def _read_toml(tmp_path: Path, text: str) -> upu3.Manipulator:
    path = tmp_path / "m.toml"
    path.write_text(text)
    return upu3.Manipulator.from_toml(path)


def test_centres_of_mass_follow_the_lengths_however_built(tmp_path):
    built = upu3.Manipulator(cylinder_length=1.1, piston_length=0.5)
    read = _read_toml(tmp_path, "[geometry]\ncylinder_length = 1.1\npiston_length = 0.5\n")
    replaced = dataclasses.replace(upu3.Manipulator(), cylinder_length=1.1, piston_length=0.5)
    for m in (built, read, replaced):
        assert (m.cylinder_com, m.piston_com) == (0.55, 0.25)
    again = dataclasses.replace(read, cylinder_length=1.05)
    assert again.cylinder_com == 0.525 and again.piston_com == 0.25


def test_the_disc_inertia_follows_radius_and_mass_however_built(tmp_path):
    read = _read_toml(tmp_path, "[geometry]\nplatform_radius = 0.3\n")
    for m in (
        upu3.Manipulator(platform_radius=0.3),
        read,
        dataclasses.replace(upu3.Manipulator(), platform_radius=0.3),
    ):
        assert m.platform_inertia == _disc(5.0, 0.3)
    heavier = dataclasses.replace(read, platform_mass=8.0)
    assert heavier.platform_inertia == _disc(8.0, 0.3)


def test_given_values_are_kept_when_another_field_is_replaced(tmp_path):
    m = upu3.Manipulator(cylinder_com=0.4, piston_com=0.2, platform_inertia=(0.1, 0.1, 0.15))
    changed = dataclasses.replace(m, cylinder_length=1.1, piston_length=0.5, platform_radius=0.3)
    assert changed.cylinder_com == 0.4 and changed.piston_com == 0.2
    assert changed.platform_inertia == (0.1, 0.1, 0.15)
    read = _read_toml(
        tmp_path, "[mass]\ncylinder_com = 0.45\n[inertia]\nplatform = [0.1, 0.1, 0.15]\n"
    )
    changed = dataclasses.replace(read, cylinder_length=1.1, platform_mass=8.0)
    assert changed.cylinder_com == 0.45 and changed.platform_inertia == (0.1, 0.1, 0.15)
    # A derived default replaced by a given number is that number from then on.
    fixed = dataclasses.replace(upu3.Manipulator(), cylinder_com=0.5)
    assert dataclasses.replace(fixed, cylinder_length=1.1).cylinder_com == 0.5


def test_com_reference_shifts_by_the_derived_centre_of_mass(tmp_path):
    """Inertia given about the centre of mass is shifted to A2 by the default l2/2."""
    m = _read_toml(
        tmp_path,
        '[geometry]\ncylinder_length = 1.2\n[inertia]\nreference = "com"\n'
        "cylinder = [0.01, 0.2, 0.2]\n",
    )
    assert m.cylinder_com == 0.6
    np.testing.assert_allclose(m.cylinder_inertia, (0.01, 0.2 + 1.0 * 0.36, 0.2 + 0.36))


def test_derived_defaults_are_written_as_numbers_and_compare_as_numbers(tmp_path):
    m = dataclasses.replace(upu3.Manipulator(), cylinder_length=1.1, platform_radius=0.3)
    document = m.to_dict()
    assert type(document["mass"]["cylinder_com"]) is float
    assert document["mass"]["cylinder_com"] == 0.55
    assert type(document["inertia"]["platform"]) is tuple
    assert all(type(v) is float for v in document["inertia"]["platform"])
    assert upu3.Manipulator.from_mapping(document) == m
    read = _read_toml(tmp_path, m.to_toml())
    assert read == m and hash(read) == hash(m)
    assert read.cylinder_com == 0.55 and read.platform_inertia == _disc(5.0, 0.3)
    spelled = upu3.Manipulator(
        cylinder_length=1.1, platform_radius=0.3, cylinder_com=0.55, piston_com=0.3,
        platform_inertia=_disc(5.0, 0.3),
    )  # fmt: skip
    assert spelled == m and hash(spelled) == hash(m)
    # The physics reads the effective numbers: the same forces as the spelled-out machine.
    motion = upu3.CosineMotion(tuple(m.central_position), (0.02, 0.01, 0.03))
    t = np.linspace(0.0, 3.0, 5)
    np.testing.assert_array_equal(
        upu3.solve_motion(m, motion, t).force, upu3.solve_motion(spelled, motion, t).force
    )


# --- derived defaults in the file upu3 config writes --------------------------------------


def _edit(text: str, key: str, value: str) -> str:
    edited, count = re.subn(rf"(?m)^{key} = [^ ]+", f"{key} = {value}", text)
    assert count == 1, key
    return edited


def test_edited_dump_derives_the_defaults_again(tmp_path):
    text = upu3.Manipulator.paper().to_toml()
    text = _edit(text, "platform_radius", "0.3")
    text = _edit(text, "cylinder_length", "1.1")
    # The paper's cylinder inertia about A2 does not fit a longer cylinder's centre of mass:
    # give one that does (a uniform rod of 1 kg and 1.1 m about its end, thin: J_x small).
    text = re.sub(r"(?m)^cylinder = \[.*?\]", "cylinder = [0.01, 0.41, 0.41]", text)
    path = tmp_path / "my.toml"
    path.write_text(text)
    m = upu3.Manipulator.from_toml(path)
    assert m.cylinder_com == 1.1 / 2
    disc = 5.0 * 0.3**2  # mp r^2 of the uniform disc
    assert m.platform_inertia == pytest.approx((disc / 4, disc / 4, disc / 2), rel=1e-15)
    assert m.piston_com == 0.6 / 2


def test_dump_says_which_values_are_derived_and_how():
    text = upu3.Manipulator.paper().to_toml()
    assert re.search(r"(?m)^# cylinder_com = 0\.5 .*derived: cylinder_length / 2", text)
    assert re.search(r"(?m)^# platform = \[.*derived: uniform disc", text)
    assert "(default: uniform disc)" not in text


def test_given_values_survive_the_round_trip(tmp_path):
    given = upu3.Manipulator(cylinder_com=0.45, platform_inertia=(0.06, 0.06, 0.1))
    path = tmp_path / "given.toml"
    path.write_text(given.to_toml())
    text = _edit(path.read_text(), "cylinder_length", "0.95")
    path.write_text(text)
    back = upu3.Manipulator.from_toml(path)
    assert back.cylinder_com == 0.45
    assert back.platform_inertia == (0.06, 0.06, 0.1)


@pytest.mark.parametrize(
    "manipulator",
    [
        upu3.Manipulator.paper(),
        upu3.Manipulator(cylinder_com=0.45, piston_mass=0.8),
        upu3.Manipulator(platform_radius=0.25, platform_inertia=(0.1, 0.1, 0.15)),
        upu3.Manipulator(base_axis="tangent"),
    ],
)
def test_from_toml_of_the_dump_equals_the_original(tmp_path, manipulator):
    path = tmp_path / "m.toml"
    path.write_text(manipulator.to_toml())
    back = upu3.Manipulator.from_toml(path)
    assert back == manipulator
    # ... and a derived default stays derived: replacing a length moves it.
    assert dataclasses.replace(back, piston_length=0.5).piston_com == (
        0.25 if manipulator.piston_com == 0.3 else manipulator.piston_com
    )


# --- an inertia the user never set is named as such ---------------------------------------


def test_longer_cylinder_in_a_file_names_the_key_and_the_remedy():
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator.from_mapping({"geometry": {"cylinder_length": 1.2}}, "my.toml")
    message = str(caught.value)
    assert message.startswith("my.toml: inertia.cylinder = [0.01, 0.325, 0.325]")
    assert "about A2 (the paper's default)" in message
    assert "geometry.cylinder_length = 1.2 m" in message
    assert "mass.cylinder_com = 0.6 m (derived" in message
    assert "[0.01, -0.035, -0.035]" in message
    assert "give [inertia] cylinder" in message and 'reference = "com"' in message
    assert "cylinder_inertia" not in message


def test_heavier_cylinder_by_replace_names_the_python_names():
    with pytest.raises(upu3.ConfigError) as caught:
        dataclasses.replace(upu3.Manipulator.paper(), cylinder_mass=3.0)
    message = str(caught.value)
    assert message.startswith("cylinder_inertia = [0.01, 0.325, 0.325] kg m^2 about A2")
    assert "(the paper's default)" in message and "cylinder_mass = 3.0 kg" in message
    assert "give cylinder_inertia" in message


def test_heavier_piston_is_blamed_on_the_piston_inertia():
    with pytest.raises(upu3.ConfigError, match=r"^config: inertia\.piston = .* about A3 "):
        upu3.Manipulator.from_mapping({"mass": {"piston": 4.0}})


def test_a_given_inertia_is_not_called_the_paper_default():
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator(cylinder_inertia=(0.01, 0.2, 0.2))
    assert "paper's default" not in str(caught.value)
    assert "would be [0.01, -0.05, -0.05]" in str(caught.value)


@pytest.mark.parametrize(
    ("data", "needle"),
    [
        ({"mass": {"cylinder_com": 1.5}}, "config: mass.cylinder_com = 1.5: must lie on the"),
        ({"mass": {"piston_com": 0.9}}, "geometry.piston_length = 0.6 m"),
        ({"inertia": {"platform": [1.0, 1.0, 5.0]}}, "config: inertia.platform (about G) = "),
        ({"geometry": {"height": 2.0}}, "config: geometry.height = 2.0: the central"),
        (  # a disc inertia beyond 1e12 kg m^2 needs a mass or radius in the wrong unit
            {"mass": {"platform": 1e9}, "geometry": {"platform_radius": 1000.0}},
            "config: mass.platform = 1000000000.0: over 100000 kg; values are in kilograms",
        ),
    ],
)
def test_messages_from_a_file_name_toml_keys(data, needle):
    with pytest.raises(upu3.ConfigError) as caught:
        upu3.Manipulator.from_mapping(data)
    assert needle in str(caught.value)
    python_name = r"(?<![\w.])(cylinder_com|piston_com|platform_inertia|height) ="
    assert not re.search(python_name, str(caught.value))


def test_constructor_messages_keep_python_names_after_a_file_failed():
    with pytest.raises(upu3.ConfigError):
        upu3.Manipulator.from_mapping({"mass": {"cylinder_com": 1.5}})
    with pytest.raises(upu3.ConfigError, match=r"^cylinder_com = 1\.5: must lie"):
        upu3.Manipulator(cylinder_com=1.5)


# --- NumPy 0-d arrays and scalars are numbers ---------------------------------------------


@pytest.mark.parametrize("value", [np.array(5.0), np.float32(5.0), np.array(5), np.int64(5)])
def test_numpy_numbers_are_numbers(value):
    m = upu3.Manipulator(platform_mass=value)
    assert m.platform_mass == 5.0 and type(m.platform_mass) is float


def test_numpy_booleans_and_arrays_are_not_numbers():
    for value in (np.array(True), np.bool_(True), np.array([5.0])):
        with pytest.raises(upu3.ConfigError, match="platform_mass = .*: expected a number"):
            upu3.Manipulator(platform_mass=value)


# --- fuzzing the manipulator file: any input gives a model or one clean line --------------


SECTIONS = list(DECLARED)


KEYS = sorted({key for table in DECLARED.values() for key in table})


values = st.recursive(
    st.one_of(
        st.none(),
        st.booleans(),
        st.integers(min_value=-(10**400), max_value=10**400),
        st.floats(allow_nan=True, allow_infinity=True),
        st.text(max_size=12),
        st.sampled_from(["joint", "com", "vertical", "tangent"]),
    ),
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=6), children, max_size=3)
    ),
    max_leaves=12,
)


tables = st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=8), values, max_size=6)


documents = st.dictionaries(
    st.sampled_from(SECTIONS) | st.text(max_size=8), tables | values, max_size=5
)


@pytest.mark.slow  # fuzzing: 300 examples
@FUZZ
@given(documents)
def test_structured_descriptions_give_a_model_or_a_config_error(document):
    try:
        model = upu3.Manipulator.from_mapping(document)
    except upu3.ConfigError as error:
        assert "\n" not in str(error)
    else:
        assert math.isfinite(model.initial_slider)


@pytest.mark.slow  # fuzzing: 300 examples
@FUZZ
@given(st.binary(max_size=400))
def test_any_bytes_give_a_model_or_a_config_error(tmp_path_factory, raw):
    path = tmp_path_factory.mktemp("toml") / "fuzz.toml"
    path.write_bytes(raw)
    try:
        upu3.Manipulator.from_toml(path)
    except upu3.ConfigError as error:
        assert "\n" not in str(error)


toml_lines = st.lists(
    st.one_of(
        st.sampled_from([f"[{s}]" for s in SECTIONS] + ["[geometry", "[[mass]]", ""]),
        st.builds(
            lambda k, v: f"{k} = {v}",
            st.sampled_from(KEYS),
            st.sampled_from(
                [
                    "0.5",
                    "-1",
                    "nan",
                    "inf",
                    "1e400",
                    '"x"',
                    "[1, 2, 3]",
                    "true",
                    "[0.1, 0.2]",
                    "{a = 1}",
                    "0x10",
                    "1_000",
                    '"com"',
                    "[[0,0,1]]",
                ]
            ),
        ),
    ),
    max_size=12,
)


@pytest.mark.slow  # fuzzing: 300 examples
@FUZZ
@given(toml_lines)
def test_toml_like_text_gives_a_model_or_a_config_error(tmp_path_factory, lines):
    path = tmp_path_factory.mktemp("toml") / "fuzz.toml"
    path.write_text("\n".join(lines))
    try:
        upu3.Manipulator.from_toml(path)
    except upu3.ConfigError as error:
        assert "\n" not in str(error)


@settings(max_examples=25, deadline=None)
@given(manipulators(), st.sampled_from([None, {"stroke": [0.05, 0.7], "phi21_deg": [-30, 40]}]))
def test_to_dict_and_from_mapping_are_one_nested_form(m, limits):
    # The file's sections, both ways, for every manipulator the tests build (with joint
    # limits and base axes as vectors too); and the same through JSON (lists for
    # tuples), as a result file's metadata holds it.
    m = dataclasses.replace(m, limits=limits)
    vectors = dataclasses.replace(m, base_axis=[[0.1, 0.0, 1.0], [0.0, 0.1, 1.0], [0, 0, 1.0]])
    for item in (m, vectors):
        document = item.to_dict()
        assert set(document) <= set(DECLARED)
        assert upu3.Manipulator.from_mapping(document) == item
        assert upu3.Manipulator.from_mapping(json.loads(json.dumps(document))) == item
