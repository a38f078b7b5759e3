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


def test_designers_session_runs_as_written(capsys, tmp_path, monkeypatch):
    """Every command of "A designer's session" runs in a fresh folder as the README gives
    it, on the edited geometry and the README's own pick.toml, and writes what it says."""
    import importlib.util
    import shlex

    from conftest import DESIGNER, run

    section = README.split("## A designer's session", 1)[1].split("\n## ", 1)[0]
    (commands,) = re.findall(r"```sh\n(.*?)```", section, flags=re.S)
    (pick,) = re.findall(r"```toml trajectory\n(.*?)```", section, flags=re.S)
    monkeypatch.chdir(tmp_path)
    (tmp_path / "pick.toml").write_text(pick)
    lines = [line.split("#", 1)[0].strip() for line in commands.splitlines()]
    lines = [line for line in lines if line]
    assert lines[0] == "upu3 config > mine.toml"
    status, out, err = run(capsys, "config")
    assert status == 0, err
    for key, value in DESIGNER.items():  # the README's edits: the designer
        out, count = re.subn(rf"(?m)^{key} = .*$", f"{key} = {value}", out)
        assert count == 1, key
    (tmp_path / "mine.toml").write_text(out)
    assert upu3.Manipulator.from_toml(tmp_path / "mine.toml").height == 0.6
    for line in lines[1:]:
        words = shlex.split(line)
        assert words[0] == "upu3", line
        if words[1] == "report" and importlib.util.find_spec("plotly") is None:
            continue  # the report extra is not installed here (make test installs it)
        status, out, err = run(capsys, *words[1:])
        assert status == 0, f"{line}: {err}"
        if "--out" in words:
            assert any((tmp_path / words[words.index("--out") + 1]).iterdir()), line
        if "-o" in words:
            assert (tmp_path / words[words.index("-o") + 1]).stat().st_size > 0, line
        if words[1] == "size":
            assert "margin to min [m]" in out.splitlines()[0]
