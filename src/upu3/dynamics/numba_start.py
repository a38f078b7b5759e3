"""numba made ready for upu3's compiled code, without SciPy's linear algebra.

The first compiled function a process runs (compiled anew or loaded from numba's cache)
makes numba load its CPU target's implementations, and one of them
(``numba.np.arraymath``) imports ``scipy.linalg.cython_blas`` only to learn whether a
BLAS is there: all of ``scipy.linalg``, 0.4 s of a process that starts in 2 s (a third of
``upu3 solve``'s fixed start-up, measured with ``python -X importtime``). None of upu3's
compiled code calls a BLAS. :func:`ready_numba` loads those implementations with
``scipy.linalg`` kept out, then sets the flag as numba would have found it (SciPy is a
dependency of upu3, so a BLAS is there): numba behaves as before, and ``scipy.linalg`` is
imported when something needs it (numba's own ``np.dot`` or ``np.linalg`` import it when
they are compiled).
"""

from __future__ import annotations

import importlib.util
import sys
import threading

_lock = threading.Lock()
_ready = False
_LINALG = "scipy.linalg"


def ready_numba() -> None:
    """Load numba's CPU target (once a process) without importing ``scipy.linalg``; call
    before the first compiled function runs (later calls return at once)."""
    global _ready
    if _ready:
        return
    with _lock:
        if not _ready:
            _load_target()
            _ready = True


def _load_target() -> None:
    if _LINALG in sys.modules:  # already imported: nothing to save, numba loads it
        return
    from numba.core.registry import cpu_target

    sys.modules[_LINALG] = None  # type: ignore[assignment]  # an import of it fails fast
    try:
        cpu_target.target_context.refresh()
    finally:
        if sys.modules.get(_LINALG, False) is None:
            del sys.modules[_LINALG]
    from numba.np import arraymath

    # What numba's check (``import scipy.linalg.cython_blas``) finds where SciPy is installed.
    arraymath._HAVE_BLAS = importlib.util.find_spec("scipy") is not None
