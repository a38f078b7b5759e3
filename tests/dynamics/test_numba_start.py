"""numba's CPU target loaded without importing ``scipy.linalg`` (issue 24: a third of
``upu3 solve``'s fixed start-up), numba left as it would be: its BLAS flag as it finds
it, ``scipy.linalg`` importable and numba's own linear algebra able to load it."""

from __future__ import annotations

import subprocess
import sys

# A fresh process: scipy.linalg is imported in this one already (the tests use it).
_CHECK = """
import sys
from upu3.dynamics.numba_start import ready_numba
ready_numba()
from numba.core.registry import cpu_target
from numba.np import arraymath
loaded = "numba.np.linalg" in sys.modules  # the target's implementations, there
print(loaded, "scipy.linalg" in sys.modules, arraymath._HAVE_BLAS)
ready_numba()  # once only: a second call does nothing
from numba.np.linalg import ensure_blas
ensure_blas()  # numba's own linear algebra still finds SciPy's BLAS
print("scipy.linalg" in sys.modules)
"""


def _run(code: str) -> list[str]:
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return done.stdout.split()


def test_numbas_target_is_loaded_without_scipy_linalg_and_numba_sees_a_blas():
    assert _run(_CHECK) == ["True", "False", "True", "True"]
