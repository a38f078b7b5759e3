"""Types that check (issue 25, item 8): mypy --strict accepts every public function used
as the documentation shows it (tests/typed_use.py) and refuses the misuses of
tests/typed_misuse.py, each line marked ``# refused`` (so that the first check
cannot pass because mypy saw no types at all)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

import upu3

TESTS = Path(__file__).parent
SRC = str(Path(upu3.__file__).resolve().parents[1])


@pytest.mark.slow
def test_mypy_strict_accepts_the_documented_uses_and_refuses_misuses(monkeypatch):
    api = pytest.importorskip("mypy.api")
    monkeypatch.setenv("MYPYPATH", SRC)
    use, misuse = TESTS / "typed_use.py", TESTS / "typed_misuse.py"
    out, err, status = api.run(
        [
            "--strict",
            "--follow-imports=silent",  # upu3's own modules are read, their errors not shown
            "--no-incremental",
            "--cache-dir=" + os.devnull,
            "--python-version=3.11",
            "--no-error-summary",
            str(use),
            str(misuse),
        ]
    )
    errors = [line for line in out.splitlines() if ": error:" in line]
    assert not [line for line in errors if _file(line) == use.name], out + err
    refused = {
        number
        for number, text in enumerate(misuse.read_text().splitlines(), 1)
        if text.endswith("# refused")
    }
    found = {int(line.split(":")[1]) for line in errors if _file(line) == misuse.name}
    assert found == refused, out + err


def _file(line: str) -> str:
    return Path(line.split(":")[0]).name
