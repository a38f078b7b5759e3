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


def test_api_doc_lists_every_public_name():
    """docs/api.md names every public name of upu3 (as `name` in its text)."""
    api = (Path(__file__).resolve().parents[1] / "docs" / "api.md").read_text()
    missing = [name for name in upu3.__all__ if f"`{name}" not in api]
    assert not missing, f"docs/api.md does not name {missing}"


def test_readme_tree_names_every_module():
    """The README's tree of the code names every module of src/upu3."""
    package = Path(upu3.__file__).parent
    section = README.split("## How the code is organised", 1)[1]
    missing = [
        str(path.relative_to(package))
        for path in package.rglob("*.py")
        if path.name not in ("__init__.py", "__main__.py", "_version.py")
        and path.name not in section
    ]
    assert not missing, f"README's tree does not name {missing}"
