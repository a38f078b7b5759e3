"""The compiled stiffness and natural frequencies: one loop over the samples (numba).

The numbers of the NumPy reference (:mod:`upu3.analysis.structure`), computed sample by
sample without temporary arrays, beside the forces of the inverse-dynamics kernel that
preload the springs. Per sample and leg: the leg's unit vector ``u`` and length ``L``,
``K = sum k u u^T - sum f (I - u u^T) / L``, the deflection ``-J^-1 (f / k)`` (rows of J
the ``u``), the mass matrix from each body's velocity Jacobian, and the eigen-pairs of K
and of ``(K, M_x)`` by cyclic Jacobi rotations (G. H. Golub and C. F. Van Loan, *Matrix
Computations*, 4th ed., 2013, sec. 8.5) rather than LAPACK, since a 3x3 matrix needs a
handful of rotations.

The legs' angular velocity here comes from the geometry, not from the connectivity
matrix the reference inverts: ``w = u x v / L + s u`` with the spin ``s`` that keeps
``w`` in the plane of the base joint's two axes (normal to ``c = z1 (z1.u) - u``). The
two derivations meet in the tests.

Not one of :data:`upu3.dynamics.kernel.MODULES`: compiled on its own (its own cache
entry), so that a change here does not recompile the forces' kernel.
"""

from __future__ import annotations

import math
import threading

import numpy as np

__all__ = ["structure_batch", "structure_kernel"]

_compiled: dict[str, object] = {}
_lock = threading.Lock()
JACOBI_SWEEPS = 12  # each sweep squares the off-diagonal's size: 5 reach round-off


def _rotate(a, vectors, p, q):
    """One Jacobi rotation zeroing ``a[p, q]`` (``a <- G^T a G``, ``vectors <- vectors G``)."""
    apq = a[p, q]
    if apq == 0.0:
        return
    theta = (a[q, q] - a[p, p]) / (2.0 * apq)
    t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
    c = 1.0 / math.sqrt(t * t + 1.0)
    s = t * c
    for k in range(3):  # a <- a G (columns p, q)
        akp, akq = a[k, p], a[k, q]
        a[k, p] = c * akp - s * akq
        a[k, q] = s * akp + c * akq
    for k in range(3):  # a <- G^T a (rows p, q)
        apk, aqk = a[p, k], a[q, k]
        a[p, k] = c * apk - s * aqk
        a[q, k] = s * apk + c * aqk
    a[p, q] = 0.0
    a[q, p] = 0.0
    for k in range(3):
        vkp, vkq = vectors[k, p], vectors[k, q]
        vectors[k, p] = c * vkp - s * vkq
        vectors[k, q] = s * vkp + c * vkq


def _jacobi(a, vectors, values, scratch):
    """Eigenvalues of the symmetric 3x3 ``a`` (overwritten) into ``values``, ascending, and
    unit eigenvectors into the columns of ``vectors``, each column's largest component
    positive; ``scratch`` a 3x3 work array."""
    for i in range(3):
        for j in range(3):
            scratch[i, j] = 1.0 if i == j else 0.0
    for _ in range(JACOBI_SWEEPS):
        off = a[0, 1] ** 2 + a[0, 2] ** 2 + a[1, 2] ** 2
        scale = a[0, 0] ** 2 + a[1, 1] ** 2 + a[2, 2] ** 2
        if off <= 1e-32 * scale:  # off-diagonal below 1e-16 of the diagonal: round-off
            break
        _rotate(a, scratch, 0, 1)
        _rotate(a, scratch, 0, 2)
        _rotate(a, scratch, 1, 2)
    # Ascending order of the diagonal, by comparisons.
    i0, i1, i2 = 0, 1, 2
    if a[i1, i1] < a[i0, i0]:
        i0, i1 = i1, i0
    if a[i2, i2] < a[i1, i1]:
        i1, i2 = i2, i1
    if a[i1, i1] < a[i0, i0]:
        i0, i1 = i1, i0
    values[0], values[1], values[2] = a[i0, i0], a[i1, i1], a[i2, i2]
    for r in range(3):
        vectors[r, 0], vectors[r, 1], vectors[r, 2] = scratch[r, i0], scratch[r, i1], scratch[r, i2]
    for j in range(3):
        _orient(vectors, j)


def _orient(vectors, j):
    """Column ``j`` of ``vectors`` scaled to unit length, its largest component > 0."""
    norm = math.sqrt(vectors[0, j] ** 2 + vectors[1, j] ** 2 + vectors[2, j] ** 2)
    big = 0
    for i in range(1, 3):
        if abs(vectors[i, j]) > abs(vectors[big, j]):
            big = i
    sign = 1.0 if vectors[big, j] > 0.0 else -1.0
    for i in range(3):
        vectors[i, j] = sign * vectors[i, j] / norm


def _inverse(m, out):
    """``out = m^-1`` (3x3, by cofactors); returns the determinant."""
    c00 = m[1, 1] * m[2, 2] - m[1, 2] * m[2, 1]
    c01 = m[1, 2] * m[2, 0] - m[1, 0] * m[2, 2]
    c02 = m[1, 0] * m[2, 1] - m[1, 1] * m[2, 0]
    det = m[0, 0] * c00 + m[0, 1] * c01 + m[0, 2] * c02
    out[0, 0] = c00 / det
    out[1, 0] = c01 / det
    out[2, 0] = c02 / det
    out[0, 1] = (m[0, 2] * m[2, 1] - m[0, 1] * m[2, 2]) / det
    out[1, 1] = (m[0, 0] * m[2, 2] - m[0, 2] * m[2, 0]) / det
    out[2, 1] = (m[0, 1] * m[2, 0] - m[0, 0] * m[2, 1]) / det
    out[0, 2] = (m[0, 1] * m[1, 2] - m[0, 2] * m[1, 1]) / det
    out[1, 2] = (m[0, 2] * m[1, 0] - m[0, 0] * m[1, 2]) / det
    out[2, 2] = (m[0, 0] * m[1, 1] - m[0, 1] * m[1, 0]) / det
    return det


def _skew_times(u, j, out):
    """``out = [u]x j`` for a 3x3 ``j``."""
    for col in range(3):
        x, y, z = j[0, col], j[1, col], j[2, col]
        out[0, col] = u[1] * z - u[2] * y
        out[1, col] = u[2] * x - u[0] * z
        out[2, col] = u[0] * y - u[1] * x


def structure_batch(
    position, force, load, base, offsets, axes, springs, masses, coms, cylinder_moments,
    piston_moments, piston_length, stiffness, eigenvalues, eigenvectors, compliance,
    deflection, mass_matrix, frequencies, modes, preload,
):  # fmt: skip
    """Fill the outputs for every sample (see :func:`structure_kernel`)."""
    n = position.shape[0]
    u = np.empty((3, 3))
    length = np.empty(3)
    tmp = np.empty((3, 3))
    inverse = np.empty((3, 3))
    a = np.empty((3, 3))
    vectors = np.empty((3, 3))
    jt = np.empty((3, 3))
    f = np.empty(3)
    values = np.empty(3)
    scratch = np.empty((3, 3))
    m2, m3, mp = masses[0], masses[1], masses[2]
    for s in range(n):
        for i in range(3):
            d0 = position[s, 0] + offsets[i, 0] - base[i, 0]
            d1 = position[s, 1] + offsets[i, 1] - base[i, 1]
            d2 = position[s, 2] + offsets[i, 2] - base[i, 2]
            length[i] = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            u[i, 0], u[i, 1], u[i, 2] = d0 / length[i], d1 / length[i], d2 / length[i]
        # The load: J^T df = -F (virtual work), J's rows the u_i.
        for i in range(3):
            for j in range(3):
                jt[i, j] = u[j, i]
        _inverse(jt, inverse)
        for i in range(3):
            f[i] = force[s, i] - (
                inverse[i, 0] * load[s, 0] + inverse[i, 1] * load[s, 1] + inverse[i, 2] * load[s, 2]
            )
            preload[s, i] = f[i]
        for p in range(3):
            for q in range(3):
                total = 0.0
                for i in range(3):
                    along = u[i, p] * u[i, q]
                    across = (1.0 if p == q else 0.0) - along
                    total += springs[i] * along - f[i] / length[i] * across
                stiffness[s, p, q] = total
        # Deflection -J^-1 (f / k), J^-1 the transpose of (J^T)^-1.
        for p in range(3):
            total = 0.0
            for i in range(3):
                total += inverse[i, p] * f[i] / springs[i]
            deflection[s, p] = -total
        # The mass matrix: the platform, then each leg's cylinder and piston. In the leg's
        # frame (u, y2, z2) the angular velocity per unit velocity of G is
        # Jw^T y2 = -z2 / L, Jw^T z2 = y2 / L, Jw^T u = (u x c) / ((u.c) L); the centres'
        # Jacobians -c2 [u]x Jw and u u^T - s3 [u]x Jw add m3 u u^T and
        # (m2 c2^2 + m3 s3^2) Jw^T (I - u u^T) Jw.
        for p in range(3):
            for q in range(3):
                mass_matrix[s, p, q] = mp if p == q else 0.0
        for i in range(3):
            u0, u1, u2 = u[i, 0], u[i, 1], u[i, 2]
            a0, a1, a2 = axes[i, 0], axes[i, 1], axes[i, 2]
            along = a0 * u0 + a1 * u1 + a2 * u2
            c0, c1, c2 = a0 * along - u0, a1 * along - u1, a2 * along - u2
            uc = u0 * c0 + u1 * c1 + u2 * c2
            # z2 = z1 x u / |z1 x u|, y2 = z2 x u (their signs do not matter)
            z0_, z1_, z2_ = a1 * u2 - a2 * u1, a2 * u0 - a0 * u2, a0 * u1 - a1 * u0
            norm = math.sqrt(z0_ * z0_ + z1_ * z1_ + z2_ * z2_)
            zb0, zb1, zb2 = z0_ / norm, z1_ / norm, z2_ / norm
            yb0, yb1, yb2 = zb1 * u2 - zb2 * u1, zb2 * u0 - zb0 * u2, zb0 * u1 - zb1 * u0
            scale = 1.0 / (uc * length[i])
            w0 = (u1 * c2 - u2 * c1) * scale
            w1 = (u2 * c0 - u0 * c2) * scale
            w2 = (u0 * c1 - u1 * c0) * scale
            reach = length[i] - piston_length + coms[1]  # A1 to the piston's centre
            swing = m2 * coms[0] * coms[0] + m3 * reach * reach
            spin = cylinder_moments[0] + piston_moments[2]  # about the leg
            ly = (cylinder_moments[1] + piston_moments[1] + swing) / (length[i] * length[i])
            lz = (cylinder_moments[2] + piston_moments[0] + swing) / (length[i] * length[i])
            ws = (w0, w1, w2)
            us = (u0, u1, u2)
            ys = (yb0, yb1, yb2)
            zs = (zb0, zb1, zb2)
            for p in range(3):
                for q in range(3):
                    mass_matrix[s, p, q] += (
                        m3 * us[p] * us[q] + spin * ws[p] * ws[q]
                        + ly * zs[p] * zs[q] + lz * ys[p] * ys[q]
                    )  # fmt: skip
        for p in range(3):
            for q in range(3):
                a[p, q] = stiffness[s, p, q]
        _inverse(a, inverse)
        for p in range(3):
            for q in range(3):
                compliance[s, p, q] = inverse[p, q]
        _jacobi(a, vectors, values, scratch)
        for p in range(3):
            eigenvalues[s, p] = values[p]
            for q in range(3):
                eigenvectors[s, p, q] = vectors[p, q]
        # (K, M): L^-1 K L^-T with M = L L^T (Cholesky), modes L^-T y.
        l00 = math.sqrt(mass_matrix[s, 0, 0])
        l10 = mass_matrix[s, 1, 0] / l00
        l20 = mass_matrix[s, 2, 0] / l00
        l11 = math.sqrt(mass_matrix[s, 1, 1] - l10 * l10)
        l21 = (mass_matrix[s, 2, 1] - l20 * l10) / l11
        l22 = math.sqrt(mass_matrix[s, 2, 2] - l20 * l20 - l21 * l21)
        for p in range(3):
            for q in range(3):
                tmp[p, q] = 0.0
        tmp[0, 0], tmp[1, 0], tmp[1, 1] = l00, l10, l11
        tmp[2, 0], tmp[2, 1], tmp[2, 2] = l20, l21, l22
        _inverse(tmp, inverse)  # L^-1, lower triangular
        for p in range(3):
            for q in range(3):
                total = 0.0
                for r in range(3):
                    for t in range(3):
                        total += inverse[p, r] * stiffness[s, r, t] * inverse[q, t]
                jt[p, q] = total
        for p in range(3):
            for q in range(3):
                a[p, q] = 0.5 * (jt[p, q] + jt[q, p])
        _jacobi(a, vectors, values, scratch)
        for k in range(3):
            frequencies[s, k] = math.copysign(math.sqrt(abs(values[k])), values[k]) / (
                2.0 * math.pi
            )
            for p in range(3):
                total = 0.0
                for r in range(3):
                    total += inverse[r, p] * vectors[r, k]
                modes[s, p, k] = total
        for k in range(3):
            for p in range(3):
                tmp[p, k] = modes[s, p, k]
            _orient(tmp, k)
            for p in range(3):
                modes[s, p, k] = tmp[p, k]


def structure_kernel():
    """The compiled :func:`structure_batch` (numba, cached; compiled on first use)."""
    if _compiled:
        return _compiled["batch"]
    with _lock:
        if not _compiled:
            import numba

            options = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
            helpers = {}
            for name in ("_rotate", "_jacobi", "_orient", "_inverse", "_skew_times"):
                helpers[name] = numba.njit(inline="always", **options)(globals()[name])
            globals().update(helpers)
            _compiled["batch"] = numba.njit(**options)(structure_batch)
    return _compiled["batch"]
