"""The project's own build: the floor run installs exactly the lowest versions
pyproject.toml declares, and CI runs it after ``make test``."""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _declared_floors() -> dict[str, str]:
    """``name -> lower bound`` of every requirement in pyproject.toml with a ``>=``."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    requirements = list(project["dependencies"])
    for extra in project["optional-dependencies"].values():
        requirements += extra
    floors = {}
    for requirement in requirements:
        match = re.fullmatch(r"([A-Za-z0-9_.-]+)\s*>=\s*([0-9.]+)\s*(,.*)?", requirement)
        if match:
            floors[match.group(1).lower()] = match.group(2)
    return floors


def _floor_pins() -> dict[str, str]:
    pins = {}
    for line in (ROOT / ".ci" / "floor.txt").read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            name, version = line.split("==")
            pins[name.strip().lower()] = version.strip()
    return pins


def _release(version: str) -> tuple[int, ...]:
    numbers = [int(part) for part in version.split(".")]
    return tuple(numbers + [0] * (3 - len(numbers)))


def test_the_floor_run_installs_exactly_the_declared_floors():
    floors, pins = _declared_floors(), _floor_pins()
    for name in ("numpy", "scipy", "matplotlib", "pytest", "hypothesis"):
        assert name in pins, f"{name} is not installed at its floor by make test-floor"
    for name, version in pins.items():
        assert name in floors, f".ci/floor.txt pins {name}, which pyproject.toml does not declare"
        assert _release(version) == _release(floors[name]), (name, version, floors[name])


def test_ci_runs_the_suite_at_the_floors_after_make_test():
    run = (ROOT / ".ci" / "run").read_text()
    assert "make test\n" in run or "make test " in run
    assert run.index("make test-floor") > run.index("make test")
    assert "set -e" not in run or "status" in run  # both runs must report
    makefile = (ROOT / "Makefile").read_text()
    assert re.search(r"^test-floor:", makefile, re.M)
    assert "-r .ci/floor.txt" in makefile and "-c .ci/floor.txt -e ." in makefile


def test_test_files_are_importable_by_their_names_from_every_folder():
    """tests/<stage>/ are plain folders, not packages: pytest imports each test file by
    its name (and conftest.py, physics.py, strategies.py by theirs, from tests/), so a
    name may be used once in the whole tree, and no folder may hold an __init__.py or a
    conftest.py of its own."""
    tests = ROOT / "tests"
    names = [path.name for path in tests.rglob("*.py")]
    assert len(names) == len(set(names)), sorted(n for n in names if names.count(n) > 1)
    assert not list(tests.rglob("__init__.py"))
    assert [path.relative_to(tests) for path in tests.rglob("conftest.py")] == [Path("conftest.py")]
    stages = sorted(p.name for p in tests.iterdir() if p.is_dir() and p.name != "__pycache__")
    assert stages == [
        "analysis", "cli", "docs", "dynamics", "io", "kinematics", "model", "motion",
        "report", "simulation", "sweep",
    ]  # fmt: skip
