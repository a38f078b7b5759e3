"""The compiled structural kernel where its numerics are delicate: a double eigenvalue (the
symmetric pose, where only the plane of the two eigenvectors is defined) and batches that
span more than one of its blocks of rotated matrices, with a short last block. Checked
against the NumPy reference (LAPACK) and against the eigen-equations themselves."""

from __future__ import annotations

import numpy as np
import pytest

import upu3
from upu3.analysis.structure import stiffness
from upu3.dynamics.kernel.structure import BLOCK


def _plane(vectors: np.ndarray) -> np.ndarray:
    """The orthogonal projector on the span of the columns of ``vectors`` (3, k)."""
    basis, _ = np.linalg.qr(vectors)
    return basis @ basis.T


@pytest.mark.slow  # compiles the structural kernel (about 20 s idle) unless it is cached
def test_the_compiled_kernel_at_a_double_eigenvalue_and_across_blocks(rng):
    """Equal springs on the vertical manipulator: at its centre K and (K, M_x) each have a
    double eigenvalue (the threefold symmetry). That pose closes the first block and the
    short second one, among random poses: every number as the reference's to 1e-12 of
    its scale; at the centre the eigenvalues as the reference's, K v = lambda v and
    K x = w^2 M_x x for each pair, the unit vectors orthonormal (K's), and the double
    pair spanning the reference's plane."""
    m = upu3.Manipulator(base_axis="vertical", structure={"actuator_stiffness": 2.0e6})
    n = BLOCK + 5
    position = m.central_position + rng.uniform(-0.06, 0.06, (n, 3))
    centre = [BLOCK - 1, n - 1]
    position[centre] = m.central_position
    reference = stiffness(m, position, engine="reference")
    compiled = stiffness(m, position, engine="compiled")
    names = ("force", "stiffness", "eigenvalues", "compliance", "deflection", "mass_matrix",
             "frequencies_hz", "eigenvectors", "modes")  # fmt: skip
    others = np.setdiff1d(np.arange(n), centre)
    for name in names:
        a, b = getattr(reference, name), getattr(compiled, name)
        scale = np.abs(a).max()
        rows = others if name in ("eigenvectors", "modes") else slice(None)
        assert np.allclose(a[rows], b[rows], rtol=0, atol=1e-12 * scale), name
    for s in centre:
        k, masses = compiled.stiffness[s], compiled.mass_matrix[s]
        values, vectors = compiled.eigenvalues[s], compiled.eigenvectors[s]
        scale = values[2]
        assert values[1] - values[0] < 1e-9 * scale  # the premise: a double eigenvalue
        assert np.allclose(k @ vectors, vectors * values, rtol=0, atol=1e-12 * scale)
        assert np.allclose(vectors.T @ vectors, np.eye(3), rtol=0, atol=1e-12)
        expected = reference.eigenvectors[s]
        assert np.allclose(_plane(vectors[:, :2]), _plane(expected[:, :2]), atol=1e-12)
        assert np.allclose(vectors[:, 2], expected[:, 2], atol=1e-12)
        squared = (2.0 * np.pi * compiled.frequencies_hz[s]) ** 2
        modes, expected = compiled.modes[s], reference.modes[s]
        assert squared[1] - squared[0] < 1e-9 * squared[2]
        assert np.allclose(k @ modes, masses @ modes * squared, rtol=0, atol=1e-12 * scale)
        assert np.allclose(np.linalg.norm(modes, axis=0), 1.0, rtol=0, atol=1e-14)
        assert np.allclose(_plane(modes[:, :2]), _plane(expected[:, :2]), atol=1e-12)
        assert np.allclose(modes[:, 2], expected[:, 2], atol=1e-12)


@pytest.mark.slow  # compiles the rotations on their own (a few seconds) unless cached
def test_the_block_rotations_diagonalize_every_column(rng):
    """The kernel's Jacobi sweeps over one block's columns: a zero matrix and diagonal
    ones (3 I, a double entry) stay as they are, with the identity for vectors (their
    rotations are the identity, not 0 / 0); a double diagonal entry coupled by 1e-20 and
    random symmetric matrices end diagonal, ``V diag(d) V^T`` the matrix, V orthonormal,
    d the eigenvalues LAPACK gives."""
    from upu3.dynamics.kernel import structure

    structure.structure_kernel()  # the helpers become numba functions
    width = 2 * BLOCK
    matrices = rng.normal(0.0, 1e6, (width, 3, 3))
    matrices = matrices + np.swapaxes(matrices, 1, 2)
    matrices[0] = 0.0
    matrices[1] = 3.0 * np.eye(3)
    matrices[2] = np.diag([2.0, 1.0, 1.0])
    matrices[3] = [[1.0, 1e-20, 0.0], [1e-20, 1.0, 0.0], [0.0, 0.0, 5.0]]
    work = np.zeros((15, width))
    work[0:3] = np.diagonal(matrices, axis1=1, axis2=2).T
    work[3:6] = matrices[:, [0, 0, 1], [1, 2, 2]].T
    work[6:15] = np.eye(3).reshape(9, 1)
    structure._sweeps(work)
    diagonal, vectors = work[0:3].T, work[6:15].T.reshape(width, 3, 3)
    for j in range(3):  # already diagonal: untouched
        assert np.array_equal(diagonal[j], np.diagonal(matrices[j])), j
        assert np.array_equal(vectors[j], np.eye(3)), j
    for j in range(width):
        scale = max(np.abs(matrices[j]).max(), 1.0)
        assert np.all(np.abs(work[3:6, j]) <= 1e-15 * scale), j
        rebuilt = vectors[j] @ np.diag(diagonal[j]) @ vectors[j].T
        assert np.allclose(rebuilt, matrices[j], rtol=0, atol=1e-13 * scale), j
        assert np.allclose(vectors[j].T @ vectors[j], np.eye(3), rtol=0, atol=1e-14), j
        expected = np.linalg.eigvalsh(matrices[j])
        assert np.allclose(np.sort(diagonal[j]), expected, rtol=0, atol=1e-14 * scale), j
