"""Fuzzing the TOML and CSV loaders: any input gives a model (table) or a clean error."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import upu3
from upu3.io.forcetable import FORCE_COLUMNS, parse_force_table, read_force_table
from upu3.model.declaration import SECTIONS as DECLARED
from upu3.simulation.forces import ForceTable

FUZZ = settings(
    max_examples=300,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)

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


@pytest.mark.slow  # fuzzing: 300 examples
@FUZZ
@given(st.text(max_size=300))
def test_any_text_gives_a_force_table_or_a_motion_error(text):
    try:
        table = parse_force_table(text)
    except upu3.MotionError as error:
        assert "\n" not in str(error)
    else:
        assert isinstance(table, ForceTable)


cells = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.sampled_from(["", " ", "1e999", "-0", "0x1", "1,5", "abc", "1e-400", "+3"]),
)


@pytest.mark.slow  # fuzzing: 300 examples
@FUZZ
@given(
    st.permutations([*FORCE_COLUMNS, "extra"]).map(lambda names: names[: 3 + len(names) % 3]),
    st.lists(st.lists(cells, min_size=3, max_size=6), max_size=6),
)
def test_csv_like_tables_give_a_force_table_or_a_motion_error(header, rows):
    text = "\n".join([",".join(header), *(",".join(row) for row in rows)])
    try:
        table = parse_force_table(text)
    except upu3.MotionError as error:
        assert "\n" not in str(error)
    else:
        assert np.all(np.diff(table.time) > 0) and np.all(np.isfinite(table.force))


def test_a_good_table_is_read(tmp_path):
    path = tmp_path / "forces.csv"
    path.write_text("t,f_A,f_B,f_C,P_A\n0,1,2,3,9\n0.5,4,5,6,9\n")
    table = read_force_table(path)
    np.testing.assert_array_equal(table.time, [0.0, 0.5])
    np.testing.assert_array_equal(table.force, [[1, 2, 3], [4, 5, 6]])
