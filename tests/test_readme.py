"""The README's Python example runs as written, and its TOML block is a valid description."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import upu3

README = (Path(__file__).resolve().parents[1] / "README.md").read_text()


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def test_python_example_runs():
    (code,) = _blocks("python")
    namespace: dict = {}
    exec(compile(code, "README.md", "exec"), namespace)  # noqa: S102 - our own README
    assert namespace["result"].force.shape == (3, 3)


def test_toml_example_is_a_valid_manipulator():
    (text,) = _blocks("toml")
    m = upu3.Manipulator.from_mapping(tomllib.loads(text))
    assert m.platform_inertia == (0.05, 0.05, 0.1)
    assert m.cylinder_inertia == upu3.Manipulator.paper().cylinder_inertia
