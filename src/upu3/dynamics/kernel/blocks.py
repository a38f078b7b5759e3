"""The recursive method's forces and joints over a block of :data:`BLOCK` samples at once,
the arithmetic of the block in one loop that the compiler vectorizes across its samples.

The block's numbers live in one scratch array, structure of arrays: row ``q`` of the
block is ``block[q * BLOCK : (q + 1) * BLOCK]``, one number per sample (the ``B_*``
rows). :func:`_block_inputs` copies the block's positions, velocities and accelerations
in; :func:`_recursive_block` runs :func:`.recursive.recursive_sample` on each of its
samples, in a loop with no branch that is not a select, no call and no store but to the
block, so that LLVM computes several samples in each (packed) instruction; it also
computes, for each sample, whether any check of :mod:`.checks` would record anything
(the checks as data: one comparison each, reduced once by :func:`_block_clean`).
:func:`_store_block` writes a clean block's forces and joints (its ``atan2``, which the
compiler does not vectorize, one sample at a time). A block in which anything would be
recorded is computed again sample by sample by the per-sample loop
(:func:`.loops._recursive_range`), which fills the report in the reference's order.

Each sample's numbers are the same operations on the same numbers in either path (no
``fastmath``, no contraction into FMA), so the results do not depend on the block
boundaries, the thread count or the path.
"""

from __future__ import annotations

from math import atan2

import numpy as np

from ...conditioning import SINGULAR_TOLERANCE
from .algebra import (
    C_ANGLES_LIMITED,
    C_COULOMB,
    C_CYLINDER_LENGTH,
    C_ERROR_LIMIT,
    C_FORCE_LIMIT,
    C_FRICTION,
    C_JOINT_LIMITS,
    C_VISCOUS,
    C_WARNING_LIMIT,
    L_BETA,
    LEG_STRIDE,
)
from .recursive import recursive_sample

# Samples a block: LLVM vectorizes no loop of fewer than 16 iterations that needs run-time
# checks that its arrays do not overlap.
BLOCK = 16
# Rows of a block: inputs, forces, the clean flag, per leg the joints and atan2's arguments.
B_INPUTS = 0  # px, py, pz, vx, vy, vz, ax, ay, az (9)
B_FORCE = 9  # (3)
B_CLEAN = 12  # 1.0 when no check would record anything, else 0.0
B_JOINTS = 13  # per leg: lambda32, omega10, omega21, v32, eps10, eps21, gamma32 (7 x 3)
B_ANGLES = B_JOINTS + 21  # per leg: the arguments of _joint_angles' two atan2 (4 x 3)
B_ROWS = B_ANGLES + 12


def new_block():
    """The scratch array of one block (its rows ``B_*``)."""
    return np.empty(B_ROWS * BLOCK)


def _block_inputs(position, velocity, acceleration, n, block):
    """Samples ``n : n + BLOCK`` of the inputs into the block's rows ``B_INPUTS``."""
    for j in range(BLOCK):
        for c in range(3):
            block[(B_INPUTS + c) * BLOCK + j] = position[n + j, c]
            block[(B_INPUTS + 3 + c) * BLOCK + j] = velocity[n + j, c]
            block[(B_INPUTS + 6 + c) * BLOCK + j] = acceleration[n + j, c]


def _put_leg(block, j, leg, joints, angles):
    """One leg's joints and the arguments of its angles into sample ``j`` of the block."""
    row = (B_JOINTS + 7 * leg) * BLOCK + j
    block[row] = joints[0]
    block[row + BLOCK] = joints[1]
    block[row + 2 * BLOCK] = joints[2]
    block[row + 3 * BLOCK] = joints[3]
    block[row + 4 * BLOCK] = joints[4]
    block[row + 5 * BLOCK] = joints[5]
    block[row + 6 * BLOCK] = joints[6]
    row = (B_ANGLES + 4 * leg) * BLOCK + j
    block[row] = angles[0]
    block[row + BLOCK] = angles[1]
    block[row + 2 * BLOCK] = angles[2]
    block[row + 3 * BLOCK] = angles[3]


def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


def _recursive_block(model, block):
    """The recursive method on the block's samples (eqs. 1-17), with the friction of
    :func:`.algebra._friction`, into the block's rows; and whether each sample is clean.

    Clean: its inputs finite, every gimbal, actuation and constraint condition within both
    the warning and the error limit, every slider within ``[0, l2]`` and its joint
    limits, eq. (8)'s matrix well conditioned and every force finite and within the force
    limit (nan anywhere: not clean). The angles' limits are tested by :func:`_store_block`.
    """
    level = min(model[C_ERROR_LIMIT], model[C_WARNING_LIMIT])
    top = min(model[C_CYLINDER_LENGTH], model[C_JOINT_LIMITS + 5])
    bottom = max(0.0, model[C_JOINT_LIMITS + 4])
    force_limit = model[C_FORCE_LIMIT]
    friction = model[C_FRICTION] != 0.0
    viscous_a, viscous_b, viscous_c = model[C_VISCOUS], model[C_VISCOUS + 1], model[C_VISCOUS + 2]
    coulomb_a, coulomb_b, coulomb_c = model[C_COULOMB], model[C_COULOMB + 1], model[C_COULOMB + 2]
    for j in range(BLOCK):
        px, py, pz = block[j], block[BLOCK + j], block[2 * BLOCK + j]
        vx, vy, vz = block[3 * BLOCK + j], block[4 * BLOCK + j], block[5 * BLOCK + j]
        ax, ay, az = block[6 * BLOCK + j], block[7 * BLOCK + j], block[8 * BLOCK + j]
        legs, angles, rigid, checks, _ = recursive_sample(model, px, py, pz, vx, vy, vz, ax, ay, az)
        # .algebra._friction, its branches as selects.
        va, vb, vc = legs[0][3], legs[1][3], legs[2][3]
        fa = rigid[0] + (viscous_a * va + coulomb_a * _sign(va)) if friction else rigid[0]
        fb = rigid[1] + (viscous_b * vb + coulomb_b * _sign(vb)) if friction else rigid[1]
        fc = rigid[2] + (viscous_c * vc + coulomb_c * _sign(vc)) if friction else rigid[2]
        finite = (
            (px - px) + (py - py) + (pz - pz) + (vx - vx) + (vy - vy) + (vz - vz)
            + (ax - ax) + (ay - ay) + (az - az)
        ) == 0.0  # fmt: skip
        conditions = (
            (checks[0] <= level) & (checks[1] <= level) & (checks[2] <= level)
            & (checks[6] <= level) & (checks[7] <= level)
            & (checks[8] * SINGULAR_TOLERANCE < 1.0)
        )  # fmt: skip
        sliders = (
            (checks[3] >= bottom) & (checks[3] <= top) & (checks[4] >= bottom)
            & (checks[4] <= top) & (checks[5] >= bottom) & (checks[5] <= top)
        )  # fmt: skip
        forces = (abs(fa) <= force_limit) & (abs(fb) <= force_limit) & (abs(fc) <= force_limit)
        block[B_FORCE * BLOCK + j] = fa
        block[(B_FORCE + 1) * BLOCK + j] = fb
        block[(B_FORCE + 2) * BLOCK + j] = fc
        block[B_CLEAN * BLOCK + j] = 1.0 if finite & conditions & sliders & forces else 0.0
        _put_leg(block, j, 0, legs[0], angles[0])
        _put_leg(block, j, 1, legs[1], angles[1])
        _put_leg(block, j, 2, legs[2], angles[2])


def _block_clean(block):
    """Whether every sample of the block is clean (:func:`_recursive_block`)."""
    clean = 0.0
    for j in range(BLOCK):
        clean += block[B_CLEAN * BLOCK + j]
    return clean == BLOCK


def _store_block(model, block, n, joint_position, joint_velocity, joint_acceleration, force,
                 joints):  # fmt: skip
    """A clean block's forces (and with ``joints`` its joints) into samples ``n : n +
    BLOCK`` of the outputs; False (the block to be computed again sample by sample) when
    a joint angle is beyond its limits."""
    limited = model[C_ANGLES_LIMITED] > 0.0
    within = True
    for j in range(BLOCK):
        s = n + j
        for c in range(3):
            force[s, c] = block[(B_FORCE + c) * BLOCK + j]
        if joints or limited:
            for leg in range(3):
                row, k = B_ANGLES + 4 * leg, leg * LEG_STRIDE
                # .algebra._joint_angles
                phi10 = atan2(block[row * BLOCK + j], block[(row + 1) * BLOCK + j])
                phi21 = (
                    atan2(block[(row + 2) * BLOCK + j], block[(row + 3) * BLOCK + j])
                    - model[k + L_BETA]
                )
                within = within and (
                    model[C_JOINT_LIMITS] <= phi10 <= model[C_JOINT_LIMITS + 1]
                    and model[C_JOINT_LIMITS + 2] <= phi21 <= model[C_JOINT_LIMITS + 3]
                )
                if joints:
                    row = B_JOINTS + 7 * leg
                    slider = block[row * BLOCK + j]
                    joint_position[s, leg, 0] = phi10
                    joint_position[s, leg, 1] = phi21
                    joint_position[s, leg, 2] = slider
                    for k in range(3):
                        joint_velocity[s, leg, k] = block[(row + 1 + k) * BLOCK + j]
                        joint_acceleration[s, leg, k] = block[(row + 4 + k) * BLOCK + j]
    return within
