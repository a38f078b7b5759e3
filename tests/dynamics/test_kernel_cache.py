"""numba's cache of the compiled kernel is keyed on the kernel's sources: a changed
per-sample function (called by the entry points, in another file) is compiled anew,
and no file of the package is touched to make it so."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

import upu3
from upu3.dynamics import kernel
from upu3.dynamics.kernel import loops

PACKAGE = Path(upu3.__file__).resolve().parent

# numba's key of an entry point's cache entry (its bytecode and closure), without compiling.
_KEY = """
import numba
from upu3.dynamics import kernel
from upu3.dynamics.kernel import loops

entry = loops.entry_points(kernel.source_key())["recursive_batch"]
dispatcher = numba.njit(cache=True)(entry)
print(dispatcher._cache._index_key(("sig",), dispatcher.targetctx.codegen())[2])
"""


def _cache_key(source: Path, cache: Path) -> str:
    env = {"PYTHONPATH": str(source), "NUMBA_CACHE_DIR": str(cache), "PATH": "/usr/bin:/bin"}
    done = subprocess.run(
        [sys.executable, "-c", _KEY], env=env, capture_output=True, text=True, check=True
    )
    return done.stdout.strip()


def test_the_entry_points_hold_the_source_key():
    key = kernel.source_key()
    assert key == kernel.source_key() and 0 < key < 2**60
    for name, entry in loops.entry_points(key).items():
        assert [cell.cell_contents for cell in entry.__closure__] == [key], name


def test_a_changed_per_sample_function_changes_numbas_cache_key(tmp_path):
    for name in ("same", "changed"):
        shutil.copytree(
            PACKAGE, tmp_path / name / "upu3", ignore=shutil.ignore_patterns("__pycache__")
        )
    algebra = tmp_path / "changed" / "upu3" / "dynamics" / "kernel" / "algebra.py"
    text = algebra.read_text()
    dot = "def _dot(a, b):\n    return "
    assert dot in text
    algebra.write_text(text.replace(dot, dot + "0.0 + "))  # a per-sample function, changed
    stamps = {path: path.stat().st_mtime_ns for path in (tmp_path / "same").rglob("*.py")}
    keys = {name: _cache_key(tmp_path / name, tmp_path / "cache") for name in ("same", "changed")}
    assert keys["same"] == _cache_key(PACKAGE.parent, tmp_path / "cache")  # the cache serves it
    assert keys["changed"] != keys["same"]  # compiled anew
    # The entry points' file is the same in both: the key alone tells them apart.
    assert (tmp_path / "same/upu3/dynamics/kernel/loops.py").read_text() == (
        tmp_path / "changed/upu3/dynamics/kernel/loops.py"
    ).read_text()
    assert stamps == {path: path.stat().st_mtime_ns for path in stamps}  # no file touched


def _read_only(array):
    view = array.view()
    view.flags.writeable = False
    return view


def test_an_entry_point_is_compiled_once_for_read_only_and_writeable_arrays(paper_manipulator):
    # One signature (read-only inputs) serves both: a writeable array converts to it.
    m = paper_manipulator
    s = upu3.paper_motion("combined", m).evaluate(np.linspace(0.0, 3.0, 4))
    p, v, a = (np.ascontiguousarray(x) for x in (s.position, s.velocity, s.acceleration))
    packed = kernel.PackedModel.from_model(m.model).array
    forces = []
    for kind in (np.array, _read_only):  # writeable, then read-only (as a result's arrays)
        for model in (packed, packed.copy()):  # read-only (cached) and writeable (a sweep's)
            forces.append(upu3.inverse_dynamics(m, kind(p), kind(v), kind(a)).force)
            one = np.empty(3)
            kernel.compiled()["recursive_one"](
                model, kind(p[1]), kind(v[1]), kind(a[1]), one, kernel.new_report()
            )
            assert one.tobytes() == forces[-1][1].tobytes()
    assert all(f.tobytes() == forces[0].tobytes() for f in forces)
    for name in ("recursive", "recursive_one"):
        assert len(kernel.compiled()[name].overloads) == 1, name
