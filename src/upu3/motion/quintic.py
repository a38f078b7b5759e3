"""The rest-to-rest quintic time law shared by the waypoint and helix motions.

``s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5`` on ``0 <= tau <= 1`` (docs/theory.md, "Other
trajectories"): ``s(0) = 0``, ``s(1) = 1``, and its first and second derivatives vanish
at both ends, so a motion made of such pieces starts and stops at rest with zero
acceleration.
"""

from __future__ import annotations

import numpy as np


def quintic(
    tau: np.ndarray, rest: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The quintic law and its derivatives with respect to ``tau``.

    Parameters
    ----------
    tau : ndarray, shape (N,)
        Normalised time, dimensionless; clipped to ``[0, 1]`` (before the start and
        after the end the law is at rest, continuous with its value, slope and
        curvature there).
    rest : ndarray, shape (N,), optional
        ``1 - tau`` computed by the caller from the end of the piece (``(t_end - t) / d``),
        so that at ``t = t_end`` the derivatives are exactly zero; default ``1 - tau``.

    Returns
    -------
    s, ds, dds : ndarray, shape (N,)
        ``s(tau)``, ``ds/dtau = 30 tau^2 (1 - tau)^2`` and
        ``d2s/dtau2 = 60 tau (1 - tau) (1 - 2 tau)``, dimensionless.
    """
    tau = np.clip(np.asarray(tau, dtype=float), 0.0, 1.0)
    rest = 1.0 - tau if rest is None else np.clip(np.asarray(rest, dtype=float), 0.0, 1.0)
    s = tau**3 * (10.0 + tau * (-15.0 + 6.0 * tau))
    ds = 30.0 * tau**2 * rest**2
    dds = 60.0 * tau * rest * (rest - tau)
    return s, ds + 0.0, dds + 0.0
