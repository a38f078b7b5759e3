"""The compiled stiffness and natural frequencies: one loop over the samples (numba).

The numbers of the NumPy reference (:mod:`upu3.analysis.structure`) beside the forces of
the inverse-dynamics kernel that preload the springs. Per sample and leg: the leg's unit
vector ``u`` and length ``L``, ``K = sum k u u^T - sum f (I - u u^T) / L``, the
deflection ``-J^-1 (f / k)`` (rows of J the ``u``), the mass matrix from each body's
velocity Jacobian, and the eigen-pairs of K and of ``(K, M_x)`` (reduced to ``L^-1 K
L^-T`` by the Cholesky factor ``M_x = L L^T``) by cyclic Jacobi rotations (G. H. Golub
and C. F. Van Loan, *Matrix Computations*, 4th ed., 2013, sec. 8.5) rather than LAPACK,
since a 3x3 matrix needs a handful of rotations.

The samples go in blocks of :data:`BLOCK`, through loops over the block free of
branches, which the compiler turns into SIMD instructions: one computes each sample's
numbers, the next rotates the block's ``2 BLOCK`` symmetric matrices (each sample's K and
reduced matrix) until the last one has converged (a converged one's rotations are then
the identity to round-off); a rotation's square roots and divisions, a chain of
latencies, run side by side for many matrices.

The legs' angular velocity here comes from the geometry, not from the connectivity
matrix the reference inverts: ``w = u x v / L + s u`` with the spin ``s`` that keeps
``w`` in the plane of the base joint's two axes (normal to ``c = z1 (z1.u) - u``). The
two derivations meet in the tests. Not one of :data:`upu3.dynamics.kernel.MODULES`:
compiled on its own (its own cache entry), so that a change here does not recompile the
forces' kernel.
"""

from __future__ import annotations

import math
import threading

import numpy as np

from . import structure_signature

__all__ = ["BLOCK", "structure_batch", "structure_kernel"]

_compiled: dict[str, object] = {}
_lock = threading.Lock()
JACOBI_SWEEPS = 12  # each sweep squares the off-diagonal's size: 5 reach round-off
BLOCK = 32  # samples whose eigen-problems rotate together (2 BLOCK matrices)
# The rows of the block's work array, one column per matrix: the diagonal, the
# off-diagonal (0, 1), (0, 2), (1, 2), then the eigenvectors row by row.
DIAGONAL, OFF, VECTORS = 0, 3, 6
# Then, for the block's samples: the preload 3, deflection 3, compliance 6 and mass
# matrix 6 (PRELOAD...), N = L^-1 (FACTOR: (0,0) (1,0) (1,1) (2,0) (2,1) (2,2)) and the
# inputs (INPUT: position, force, load).
PRELOAD, FACTOR, INPUT, ROWS = 15, 33, 39, 48
TINY = 1e-150  # keeps 0 / 0 out of a rotation of a zero matrix (its square > 0)


def _rotation(app, aqq, apq):
    """``c, s`` (cos, sin) of the Jacobi rotation zeroing ``a[p, q]`` and the shift ``t apq``
    of its diagonal: with ``h = aqq - app``, ``g = 2 apq``, ``r = |(h, g)|``, ``e = r + |h|``,
    ``t = s / c = sign(h) g / e`` (the smaller root of ``t^2 + 2 t h / g - 1 = 0``) and
    ``(c, s) = (e, sign(h) g) / |(e, g)|`` (the half angle; the identity when ``g = 0``)."""
    h = aqq - app
    g = 2.0 * apq
    r = math.sqrt(h * h + g * g)
    e = r + abs(h) + TINY
    scale = 1.0 / math.sqrt(e * e + g * g)
    s = math.copysign(1.0, h) * g * scale
    return e * scale, s, s * g * r * scale


def _sweep(a00, a11, a22, a01, a02, a12, v00, v01, v02, v10, v11, v12, v20, v21, v22):
    """One cyclic Jacobi sweep, (0, 1), (0, 2), (1, 2), of the symmetric ``a`` and its
    vectors: ``a <- G^T a G``, ``vectors <- vectors G`` for each rotation ``G``."""
    c, s, shift = _rotation(a00, a11, a01)  # (0, 1)
    a00, a11, a01 = a00 - shift, a11 + shift, 0.0
    a02, a12 = c * a02 - s * a12, s * a02 + c * a12
    v00, v01 = c * v00 - s * v01, s * v00 + c * v01
    v10, v11 = c * v10 - s * v11, s * v10 + c * v11
    v20, v21 = c * v20 - s * v21, s * v20 + c * v21
    c, s, shift = _rotation(a00, a22, a02)  # (0, 2)
    a00, a22, a02 = a00 - shift, a22 + shift, 0.0
    a01, a12 = c * a01 - s * a12, s * a01 + c * a12
    v00, v02 = c * v00 - s * v02, s * v00 + c * v02
    v10, v12 = c * v10 - s * v12, s * v10 + c * v12
    v20, v22 = c * v20 - s * v22, s * v20 + c * v22
    c, s, shift = _rotation(a11, a22, a12)  # (1, 2)
    a11, a22, a12 = a11 - shift, a22 + shift, 0.0
    a01, a02 = c * a01 - s * a02, s * a01 + c * a02
    v01, v02 = c * v01 - s * v02, s * v01 + c * v02
    v11, v12 = c * v11 - s * v12, s * v11 + c * v12
    v21, v22 = c * v21 - s * v22, s * v21 + c * v22
    return a00, a11, a22, a01, a02, a12, v00, v01, v02, v10, v11, v12, v20, v21, v22


def _sweeps(work):
    """Cyclic Jacobi sweeps over the ``2 BLOCK`` symmetric matrices of ``work``'s columns
    (rows DIAGONAL, OFF, VECTORS, the vectors from the identity) until each one's
    off-diagonal is below 1e-16 of its diagonal; each pass rotates the columns ``j`` and
    ``BLOCK + j``, two independent chains of latencies."""
    for _ in range(JACOBI_SWEEPS):
        pending = 0
        for j in range(2 * BLOCK):
            off = work[3, j] ** 2 + work[4, j] ** 2 + work[5, j] ** 2
            scale = work[0, j] ** 2 + work[1, j] ** 2 + work[2, j] ** 2
            pending += off > 1e-32 * scale  # round-off reached when not
        if pending == 0:
            return
        for j in range(BLOCK):  # straight-line code: one SIMD lane per pair of matrices
            k = BLOCK + j
            first = _sweep(
                work[0, j], work[1, j], work[2, j], work[3, j], work[4, j], work[5, j],
                work[6, j], work[7, j], work[8, j], work[9, j], work[10, j], work[11, j],
                work[12, j], work[13, j], work[14, j],
            )  # fmt: skip
            second = _sweep(
                work[0, k], work[1, k], work[2, k], work[3, k], work[4, k], work[5, k],
                work[6, k], work[7, k], work[8, k], work[9, k], work[10, k], work[11, k],
                work[12, k], work[13, k], work[14, k],
            )  # fmt: skip
            _store(work, j, first)
            _store(work, k, second)


def _store(work, j, matrix):
    """Column ``j`` of ``work`` = the 15 numbers of a :func:`_sweep`."""
    work[0, j], work[1, j], work[2, j], work[3, j], work[4, j] = matrix[:5]
    work[5, j], work[6, j], work[7, j], work[8, j], work[9, j] = matrix[5:10]
    work[10, j], work[11, j], work[12, j], work[13, j], work[14, j] = matrix[10:]


def _set_matrix(work, j, a00, a11, a22, a01, a02, a12):
    """Column ``j`` of the block's work array: that symmetric matrix, vectors = I."""
    work[0, j], work[1, j], work[2, j] = a00, a11, a22
    work[3, j], work[4, j], work[5, j] = a01, a02, a12
    for r in range(9):
        work[VECTORS + r, j] = 1.0 if r % 4 == 0 else 0.0


def _eigen_pairs(work, j, values, vectors):
    """The diagonalized column ``j`` of ``work``: its eigenvalues into ``values``,
    ascending, and its unit eigenvectors into the columns of ``vectors``, each column's
    largest component positive."""
    i0, i1, i2 = 0, 1, 2  # ascending order of the diagonal, by comparisons
    if work[i1, j] < work[i0, j]:
        i0, i1 = i1, i0
    if work[i2, j] < work[i1, j]:
        i1, i2 = i2, i1
    if work[i1, j] < work[i0, j]:
        i0, i1 = i1, i0
    values[0], values[1], values[2] = work[i0, j], work[i1, j], work[i2, j]
    for r in range(3):
        row = VECTORS + 3 * r
        vectors[r, 0], vectors[r, 1], vectors[r, 2] = (
            work[row + i0, j], work[row + i1, j], work[row + i2, j]
        )  # fmt: skip
    for k in range(3):
        _orient(vectors, k)


def _orient(vectors, j):
    """Column ``j`` of ``vectors`` scaled to unit length, its largest component > 0."""
    norm = math.sqrt(vectors[0, j] ** 2 + vectors[1, j] ** 2 + vectors[2, j] ** 2)
    big = 0
    for i in range(1, 3):
        if abs(vectors[i, j]) > abs(vectors[big, j]):
            big = i
    scale = (1.0 if vectors[big, j] > 0.0 else -1.0) / norm
    for i in range(3):
        vectors[i, j] = scale * vectors[i, j]


def _leg(px, py, pz, span):
    """A leg's unit vector ``u`` (A1 to A4), length ``L`` and ``1 / L`` for G at
    ``(px, py, pz)``, ``span`` its A4 - A1 with G at the origin."""
    d0, d1, d2 = px + span[0], py + span[1], pz + span[2]
    length = math.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
    r = 1.0 / length
    return d0 * r, d1 * r, d2 * r, length, r


def _leg_mass(u0, u1, u2, length, r, axis, constants):
    """Leg's cylinder and piston in the mass matrix (its 6 entries 00 11 22 01 02 12),
    ``axis`` the base joint's first axis; ``constants`` the piston's mass, the leg's moments about
    its axis and across it (y2, z2), ``m2 c2^2`` and ``reach``, ``L + reach`` the distance
    from A1 to the piston's centre.

    In the leg's frame (u, y2, z2) the angular velocity per unit velocity of G is
    Jw^T y2 = -z2 / L, Jw^T z2 = y2 / L, Jw^T u = (u x c) / ((u.c) L), c = z1 (z1.u) - u;
    the centres' Jacobians -c2 [u]x Jw and u u^T - s3 [u]x Jw add m3 u u^T and
    (m2 c2^2 + m3 s3^2) Jw^T (I - u u^T) Jw."""
    a0, a1, a2 = axis
    m3, spin, across_y, across_z, swing, reach = constants
    along = a0 * u0 + a1 * u1 + a2 * u2
    c0, c1, c2 = a0 * along - u0, a1 * along - u1, a2 * along - u2
    uc = u0 * c0 + u1 * c1 + u2 * c2
    # z2 = z1 x u / |z1 x u|, y2 = z2 x u (their signs do not matter)
    z0, z1, z2 = a1 * u2 - a2 * u1, a2 * u0 - a0 * u2, a0 * u1 - a1 * u0
    scale = 1.0 / math.sqrt(z0 * z0 + z1 * z1 + z2 * z2)
    z0, z1, z2 = z0 * scale, z1 * scale, z2 * scale
    y0, y1, y2 = z1 * u2 - z2 * u1, z2 * u0 - z0 * u2, z0 * u1 - z1 * u0
    scale = r / uc
    w0 = (u1 * c2 - u2 * c1) * scale
    w1 = (u2 * c0 - u0 * c2) * scale
    w2 = (u0 * c1 - u1 * c0) * scale
    reach = length + reach
    turn = (swing + m3 * reach * reach) * r * r
    ly, lz = across_y * r * r + turn, across_z * r * r + turn
    return (
        m3 * u0 * u0 + spin * w0 * w0 + ly * z0 * z0 + lz * y0 * y0,
        m3 * u1 * u1 + spin * w1 * w1 + ly * z1 * z1 + lz * y1 * y1,
        m3 * u2 * u2 + spin * w2 * w2 + ly * z2 * z2 + lz * y2 * y2,
        m3 * u0 * u1 + spin * w0 * w1 + ly * z0 * z1 + lz * y0 * y1,
        m3 * u0 * u2 + spin * w0 * w2 + ly * z0 * z2 + lz * y0 * y2,
        m3 * u1 * u2 + spin * w1 * w2 + ly * z1 * z2 + lz * y1 * y2,
    )


def _triple(array, i):
    """Row ``i`` of a (3, 3) array as a tuple."""
    return array[i, 0], array[i, 1], array[i, 2]


def _cross(a0, a1, a2, b0, b1, b2):
    """``a x b``."""
    return a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0


def _write_rows(out, s, work, row, j):
    """``out[s]`` = the symmetric 3x3 matrix of rows ``row...row + 5`` of ``work``'s
    column ``j`` (00 11 22 01 02 12)."""
    out[s, 0, 0], out[s, 1, 1], out[s, 2, 2] = work[row, j], work[row + 1, j], work[row + 2, j]
    out[s, 0, 1] = out[s, 1, 0] = work[row + 3, j]
    out[s, 0, 2] = out[s, 2, 0] = work[row + 4, j]
    out[s, 1, 2] = out[s, 2, 1] = work[row + 5, j]


def structure_batch(
    position, force, load, base, offsets, axes, springs, masses, coms, cylinder_moments,
    piston_moments, piston_length, stiffness, eigenvalues, eigenvectors, compliance,
    deflection, mass_matrix, frequencies, modes, preload,
):  # fmt: skip
    """Fill the outputs for every sample (see :func:`structure_kernel`)."""
    n = position.shape[0]
    values = np.empty(3)
    vectors = np.empty((3, 3))
    # One array for the block (the compiler sees its rows do not overlap). Column j: sample
    # j's K (rows 0-14) and numbers (PRELOAD...); column BLOCK + j: its N K N^T.
    work = np.zeros((ROWS, 2 * BLOCK))
    span = offsets - base  # A4 - A1 of each leg with G at the origin
    span_a, span_b, span_c = _triple(span, 0), _triple(span, 1), _triple(span, 2)
    axis_a, axis_b, axis_c = _triple(axes, 0), _triple(axes, 1), _triple(axes, 2)
    m2, m3, mp = masses[0], masses[1], masses[2]
    spin = cylinder_moments[0] + piston_moments[2]  # a leg's moment about its axis
    across_y = cylinder_moments[1] + piston_moments[1]  # and across it (y2, z2)
    across_z = cylinder_moments[2] + piston_moments[0]
    swing = m2 * coms[0] * coms[0]
    reach = coms[1] - piston_length  # A1 to the piston's centre: L + reach
    kA, kB, kC = springs[0], springs[1], springs[2]
    to_hz = 1.0 / (2.0 * math.pi)
    for start in range(0, n, BLOCK):
        count = min(BLOCK, n - start)
        for j in range(count):
            s = start + j
            for i in range(3):
                work[INPUT + i, j] = position[s, i]
                work[INPUT + 3 + i, j] = force[s, i]
                work[INPUT + 6 + i, j] = load[s, i]
        for j in range(count):  # straight-line code: one SIMD lane per sample
            px, py, pz = work[INPUT, j], work[INPUT + 1, j], work[INPUT + 2, j]
            a0, a1, a2, lA, rA = _leg(px, py, pz, span_a)
            b0, b1, b2, lB, rB = _leg(px, py, pz, span_b)
            c0, c1, c2, lC, rC = _leg(px, py, pz, span_c)
            # J's rows are the u: J^-1's columns the dual basis (u_B x u_C, ...) / det J.
            dA0, dA1, dA2 = _cross(b0, b1, b2, c0, c1, c2)
            dB0, dB1, dB2 = _cross(c0, c1, c2, a0, a1, a2)
            dC0, dC1, dC2 = _cross(a0, a1, a2, b0, b1, b2)
            r = 1.0 / (a0 * dA0 + a1 * dA1 + a2 * dA2)
            dA0, dA1, dA2, dB0, dB1, dB2 = dA0 * r, dA1 * r, dA2 * r, dB0 * r, dB1 * r, dB2 * r
            dC0, dC1, dC2 = dC0 * r, dC1 * r, dC2 * r
            # The load: J^T df = -F (virtual work).
            x, y, z = work[INPUT + 6, j], work[INPUT + 7, j], work[INPUT + 8, j]
            fA = work[INPUT + 3, j] - (dA0 * x + dA1 * y + dA2 * z)
            fB = work[INPUT + 4, j] - (dB0 * x + dB1 * y + dB2 * z)
            fC = work[INPUT + 5, j] - (dC0 * x + dC1 * y + dC2 * z)
            # Deflection -J^-1 (f / k).
            eA, eB, eC = fA / kA, fB / kB, fC / kC
            # k u u^T - (f / L) (I - u u^T) = (k + f / L) u u^T - (f / L) I
            gA, gB, gC = fA * rA, fB * rB, fC * rC
            hA, hB, hC = kA + gA, kB + gB, kC + gC
            geometric = gA + gB + gC
            k00 = hA * a0 * a0 + hB * b0 * b0 + hC * c0 * c0 - geometric
            k11 = hA * a1 * a1 + hB * b1 * b1 + hC * c1 * c1 - geometric
            k22 = hA * a2 * a2 + hB * b2 * b2 + hC * c2 * c2 - geometric
            k01 = hA * a0 * a1 + hB * b0 * b1 + hC * c0 * c1
            k02 = hA * a0 * a2 + hB * b0 * b2 + hC * c0 * c2
            k12 = hA * a1 * a2 + hB * b1 * b2 + hC * c1 * c2
            _set_matrix(work, j, k00, k11, k22, k01, k02, k12)
            work[PRELOAD, j], work[PRELOAD + 1, j], work[PRELOAD + 2, j] = fA, fB, fC
            work[PRELOAD + 3, j] = -(dA0 * eA + dB0 * eB + dC0 * eC)
            work[PRELOAD + 4, j] = -(dA1 * eA + dB1 * eB + dC1 * eC)
            work[PRELOAD + 5, j] = -(dA2 * eA + dB2 * eB + dC2 * eC)
            # The compliance K^-1, by the cofactors of the symmetric K.
            c00, c11, c22 = k11 * k22 - k12 * k12, k00 * k22 - k02 * k02, k00 * k11 - k01 * k01
            c01, c02, c12 = k02 * k12 - k01 * k22, k01 * k12 - k02 * k11, k01 * k02 - k00 * k12
            r = 1.0 / (k00 * c00 + k01 * c01 + k02 * c02)
            work[PRELOAD + 6, j], work[PRELOAD + 7, j], work[PRELOAD + 8, j] = (
                c00 * r,
                c11 * r,
                c22 * r,
            )
            work[PRELOAD + 9, j], work[PRELOAD + 10, j], work[PRELOAD + 11, j] = (
                c01 * r,
                c02 * r,
                c12 * r,
            )
            # The mass matrix: the platform, then each leg's cylinder and piston.
            constants = (m3, spin, across_y, across_z, swing, reach)
            mA = _leg_mass(a0, a1, a2, lA, rA, axis_a, constants)
            mB = _leg_mass(b0, b1, b2, lB, rB, axis_b, constants)
            mC = _leg_mass(c0, c1, c2, lC, rC, axis_c, constants)
            m00, m11, m22 = (
                mp + mA[0] + mB[0] + mC[0],
                mp + mA[1] + mB[1] + mC[1],
                mp + mA[2] + mB[2] + mC[2],
            )
            m01, m02, m12 = mA[3] + mB[3] + mC[3], mA[4] + mB[4] + mC[4], mA[5] + mB[5] + mC[5]
            work[PRELOAD + 12, j], work[PRELOAD + 13, j], work[PRELOAD + 14, j] = m00, m11, m22
            work[PRELOAD + 15, j], work[PRELOAD + 16, j], work[PRELOAD + 17, j] = m01, m02, m12
            # (K, M): C = N K N^T with N = L^-1, M = L L^T (Cholesky); modes N^T y.
            l00 = math.sqrt(m00)
            n00 = 1.0 / l00
            l10, l20 = m01 * n00, m02 * n00
            l11 = math.sqrt(m11 - l10 * l10)
            n11 = 1.0 / l11
            l21 = (m12 - l20 * l10) * n11
            n22 = 1.0 / math.sqrt(m22 - l20 * l20 - l21 * l21)
            n10 = -l10 * n00 * n11
            n21 = -l21 * n11 * n22
            n20 = -(l20 * n00 + l21 * n10) * n22
            work[FACTOR, j], work[FACTOR + 1, j], work[FACTOR + 2, j] = n00, n10, n11
            work[FACTOR + 3, j], work[FACTOR + 4, j], work[FACTOR + 5, j] = n20, n21, n22
            t00 = n00 * k00  # T = N K, the entries C = T N^T needs (N lower triangular)
            t10 = n10 * k00 + n11 * k01
            t11 = n10 * k01 + n11 * k11
            t20 = n20 * k00 + n21 * k01 + n22 * k02
            t21 = n20 * k01 + n21 * k11 + n22 * k12
            t22 = n20 * k02 + n21 * k12 + n22 * k22
            _set_matrix(
                work, BLOCK + j, t00 * n00, t10 * n10 + t11 * n11,
                t20 * n20 + t21 * n21 + t22 * n22, t10 * n00, t20 * n00,
                t20 * n10 + t21 * n11,
            )  # fmt: skip
        for j in range(count):  # the block's rows into the outputs
            s = start + j
            for i in range(3):
                preload[s, i] = work[PRELOAD + i, j]
                deflection[s, i] = work[PRELOAD + 3 + i, j]
            _write_rows(stiffness, s, work, DIAGONAL, j)
            _write_rows(compliance, s, work, PRELOAD + 6, j)
            _write_rows(mass_matrix, s, work, PRELOAD + 12, j)
        for j in range(count, BLOCK):  # a short last block: zero (diagonal) matrices
            _set_matrix(work, j, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            _set_matrix(work, BLOCK + j, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
        _sweeps(work)
        for j in range(count):
            s = start + j
            _eigen_pairs(work, j, values, vectors)
            for p in range(3):
                eigenvalues[s, p] = values[p]
                for q in range(3):
                    eigenvectors[s, p, q] = vectors[p, q]
            _eigen_pairs(work, BLOCK + j, values, vectors)
            n00, n10, n11 = work[FACTOR, j], work[FACTOR + 1, j], work[FACTOR + 2, j]
            n20, n21, n22 = work[FACTOR + 3, j], work[FACTOR + 4, j], work[FACTOR + 5, j]
            for k in range(3):
                frequencies[s, k] = math.copysign(math.sqrt(abs(values[k])), values[k]) * to_hz
                y0, y1, y2 = vectors[0, k], vectors[1, k], vectors[2, k]
                vectors[0, k] = n00 * y0 + n10 * y1 + n20 * y2
                vectors[1, k] = n11 * y1 + n21 * y2
                vectors[2, k] = n22 * y2
                _orient(vectors, k)
                for p in range(3):
                    modes[s, p, k] = vectors[p, k]


HELPERS = (
    "_leg", "_leg_mass", "_cross", "_rotation", "_sweep", "_sweeps", "_store", "_set_matrix",
    "_eigen_pairs", "_orient", "_write_rows", "_triple",
)  # fmt: skip


def structure_kernel():
    """:func:`structure_batch` compiled (numba, cached) on first use, for one signature."""
    if _compiled:
        return _compiled["batch"]
    with _lock:
        if not _compiled:
            import numba

            options = {"cache": True, "nogil": True, "fastmath": False, "error_model": "numpy"}
            inline = numba.njit(inline="always", **options)
            globals().update({name: inline(globals()[name]) for name in HELPERS})
            _compiled["batch"] = numba.njit([structure_signature()], **options)(structure_batch)
    return _compiled["batch"]
