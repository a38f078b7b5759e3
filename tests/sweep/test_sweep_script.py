"""``upu3.sweep`` at a script's top level, without ``if __name__ == "__main__":`` (issue 25,
item 9): each worker process imports the script and would call it again; the call fails
in one line saying so, not in the workers' multiprocessing tracebacks."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import upu3

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

SRC = str(Path(upu3.__file__).resolve().parents[1])

SCRIPT = """\
import upu3

spec = {"sweep": {"trajectory": "combined", "samples": 5,
                  "grid": {"geometry.base_radius": [0.5, 0.6]}}}
upu3.sweep(spec, workers=1)
print("swept")
"""


@pytest.mark.slow
def test_a_sweep_at_a_scripts_top_level_fails_in_one_line(tmp_path):
    script = tmp_path / "unguarded.py"
    script.write_text(SCRIPT)
    env = {**os.environ, "PYTHONPATH": SRC}
    done = subprocess.run(
        [sys.executable, str(script)], capture_output=True, text=True, env=env, timeout=300,
        cwd=tmp_path,
    )  # fmt: skip
    assert done.returncode == 1 and "swept" not in done.stdout
    errors = [x for x in done.stderr.splitlines() if re.match(r"[\w.]+(Error|Exception): ", x)]
    assert errors == [errors[-1]], done.stderr  # one error, the parent's, no worker's
    assert errors[-1].startswith("upu3.errors.Upu3Error: upu3.sweep: ")
    assert 'under `if __name__ == "__main__":`' in errors[-1]
    assert done.stderr.count("Traceback") == 1, done.stderr  # not one per worker
