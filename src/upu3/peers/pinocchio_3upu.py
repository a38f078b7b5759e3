"""The 3-UPU in Pinocchio: a kinematic tree closed by 6-D loop constraints.

A peer implementation, for cross-checks and benchmarks; it needs ``pin``
(``pip install upu3[engines]``) and is never imported by upu3's core.

Tree (21 degrees of freedom): each leg from the base, the two revolute joints
of the base universal joint at A1 (the base axis, then z2) and the slide; the
platform as a free flyer at G, carrying for each leg the two revolute joints
of the platform universal joint at A4 (platform-fixed axis parallel to the
base axis, then z2) ending at a massless frame ``top_L``. Loop closure: the
frame ``end_L`` at the piston's end A4 coincides with ``top_L`` (6-D: position
and orientation), 18 equations.

Inverse dynamics of a platform motion: the tree's velocities and accelerations
follow from the loop constraints (``J v = 0``, ``J a + drift = 0``) with those
of the platform given; RNEA gives the generalized forces of the tree; they are
balanced by the three slide forces, the constraint forces ``J^T lambda`` and
(for vertical base axes, whose legs leave the yaw free) a moment on the
platform about z0, solved in the least-squares sense (with vertical axes the
three horizontal couples are statically indeterminate; the actuator forces
and the moment are not).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..kinematics.inverse import inverse_kinematics
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES
from ..spatial import P32


@dataclass(frozen=True)
class PinocchioPeer:
    """The Pinocchio model of one manipulator, and the indices the solver needs."""

    model: pin.Model
    data: pin.Data
    end_frames: tuple[int, ...]
    top_frames: tuple[int, ...]
    slide_dofs: tuple[int, ...]
    leg_dofs: tuple[tuple[int, int, int], ...]  # idx_v of base hinge 1, hinge 2, slide
    top_dofs: tuple[tuple[int, int], ...]
    platform_dof: int  # idx_v of the free flyer (linear 0..2, angular 3..5, local frame)
    platform_q: int


def build(manipulator: Manipulator) -> PinocchioPeer:
    """The Pinocchio tree of ``manipulator``, with the central configuration as zero."""
    m = manipulator
    config = inverse_kinematics(m, m.central_position)
    p20, p30 = config.p20[0], config.p30[0]
    model = pin.Model()
    model.gravity.linear = np.array([0.0, 0.0, m.gravity])  # z0 points down
    end_frames, slide_dofs, leg_joints = [], [], []
    piston_inertia = pin.Inertia(
        m.piston_mass, np.array([0.0, 0.0, m.piston_com]), np.diag(m.piston_inertia_com)
    )
    cylinder_inertia = pin.Inertia(
        m.cylinder_mass, np.array([m.cylinder_com, 0.0, 0.0]), np.diag(m.cylinder_inertia_com)
    )
    for leg, name in enumerate(LEG_NAMES):
        frame2 = pin.SE3(p20[leg].T, m.base_joints[leg])  # cylinder frame at A1
        hinge1 = model.addJoint(
            0,
            pin.JointModelRevoluteUnaligned(p20[leg] @ m.base_axis_vectors[leg]),
            frame2,
            f"base_{name}_1",
        )
        hinge2 = model.addJoint(
            hinge1,
            pin.JointModelRevoluteUnaligned(np.array([0.0, 0.0, 1.0])),
            pin.SE3.Identity(),
            f"base_{name}_2",
        )
        model.appendBodyToJoint(hinge2, cylinder_inertia, pin.SE3.Identity())
        slide = model.addJoint(
            hinge2,
            pin.JointModelPrismaticUnaligned(np.array([0.0, 0.0, 1.0])),
            pin.SE3(P32.T, np.array([m.initial_slider, 0.0, 0.0])),  # frame 3 at A3
            f"slide_{name}",
        )
        model.appendBodyToJoint(slide, piston_inertia, pin.SE3.Identity())
        end_frames.append(
            model.addFrame(
                pin.Frame(
                    f"end_{name}",
                    slide,
                    pin.SE3(np.eye(3), np.array([0, 0, m.piston_length])),
                    pin.FrameType.OP_FRAME,
                )
            )
        )
        leg_joints.append((hinge1, hinge2, slide))
        slide_dofs.append(slide)
    flyer = model.addJoint(
        0,
        pin.JointModelFreeFlyer(),
        pin.SE3.Identity(),
        "platform",  # q holds G itself
    )
    model.appendBodyToJoint(
        flyer,
        pin.Inertia(m.platform_mass, np.zeros(3), np.diag(m.platform_inertia)),
        pin.SE3.Identity(),
    )
    z2_in_frame3 = P32 @ np.array([0.0, 0.0, 1.0])
    top_frames, top_joints = [], []
    for leg, name in enumerate(LEG_NAMES):
        top1 = model.addJoint(
            flyer,
            pin.JointModelRevoluteUnaligned(p30[leg] @ m.base_axis_vectors[leg]),
            pin.SE3(p30[leg].T, m.platform_joint_offsets[leg]),
            f"platform_{name}_1",
        )
        top2 = model.addJoint(
            top1,
            pin.JointModelRevoluteUnaligned(z2_in_frame3),
            pin.SE3.Identity(),
            f"platform_{name}_2",
        )
        top_frames.append(
            model.addFrame(
                pin.Frame(f"top_{name}", top2, pin.SE3.Identity(), pin.FrameType.OP_FRAME)
            )
        )
        top_joints.append((top1, top2))
    index_v = model.idx_vs
    return PinocchioPeer(
        model=model,
        data=model.createData(),
        end_frames=tuple(end_frames),
        top_frames=tuple(top_frames),
        slide_dofs=tuple(index_v[j] for j in slide_dofs),
        leg_dofs=tuple(tuple(index_v[j] for j in joints) for joints in leg_joints),
        top_dofs=tuple(tuple(index_v[j] for j in joints) for joints in top_joints),
        platform_dof=index_v[flyer],
        platform_q=model.idx_qs[flyer],
    )


def configuration(
    peer: PinocchioPeer, manipulator: Manipulator, position: np.ndarray
) -> np.ndarray:
    """Tree coordinates for the platform at ``position`` (3,), orientation unchanged.

    The legs' joint angles come from upu3's inverse kinematics (positions only). The
    platform joint's angles equal the base joint's: its axes are parallel to the
    base joint's, taken in the same order, and the platform does not turn (the loop
    residual, :func:`loop_residual`, checks it)."""
    q = pin.neutral(peer.model)
    joints = inverse_kinematics(manipulator, position).joint_position[0]
    for leg in range(3):
        hinge1, hinge2, slide = (peer.model.joints[j].idx_q for j in _joint_ids(peer, leg))
        q[hinge1], q[hinge2] = joints[leg, 0], joints[leg, 1]
        q[slide] = joints[leg, 2] - manipulator.initial_slider
        top1, top2 = (peer.model.joints[j].idx_q for j in _top_ids(peer, leg))
        q[top1], q[top2] = joints[leg, 0], joints[leg, 1]
    q[peer.platform_q : peer.platform_q + 3] = position
    return q


def _joint_ids(peer: PinocchioPeer, leg: int) -> list[int]:
    name = LEG_NAMES[leg]
    return [
        peer.model.getJointId(f"{kind}")
        for kind in (f"base_{name}_1", f"base_{name}_2", f"slide_{name}")
    ]


def _top_ids(peer: PinocchioPeer, leg: int) -> list[int]:
    name = LEG_NAMES[leg]
    return [peer.model.getJointId(f"platform_{name}_{k}") for k in (1, 2)]


def loop_residual(peer: PinocchioPeer, q: np.ndarray) -> float:
    """Largest 6-D mismatch (m and rad) between each ``end_L`` and ``top_L`` frame."""
    pin.framesForwardKinematics(peer.model, peer.data, q)
    worst = 0.0
    for end, top in zip(peer.end_frames, peer.top_frames, strict=True):
        error = pin.log6(peer.data.oMf[end].inverse() * peer.data.oMf[top]).vector
        worst = max(worst, float(np.max(np.abs(error))))
    return worst


def _constraint_jacobian(peer: PinocchioPeer, q: np.ndarray) -> np.ndarray:
    pin.computeJointJacobians(peer.model, peer.data, q)
    pin.updateFramePlacements(peer.model, peer.data)
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    rows = [
        pin.getFrameJacobian(peer.model, peer.data, top, frame)
        - pin.getFrameJacobian(peer.model, peer.data, end, frame)
        for end, top in zip(peer.end_frames, peer.top_frames, strict=True)
    ]
    return np.vstack(rows)  # (18, nv)


def _drift(peer: PinocchioPeer, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Relative classical acceleration of the coincident frames with zero joint accelerations."""
    pin.forwardKinematics(peer.model, peer.data, q, v, np.zeros(peer.model.nv))
    pin.updateFramePlacements(peer.model, peer.data)
    frame = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    parts = []
    for end, top in zip(peer.end_frames, peer.top_frames, strict=True):
        a_top = pin.getFrameClassicalAcceleration(peer.model, peer.data, top, frame).vector
        a_end = pin.getFrameClassicalAcceleration(peer.model, peer.data, end, frame).vector
        parts.append(a_top - a_end)
    return np.concatenate(parts)


def inverse_dynamics(
    peer: PinocchioPeer,
    manipulator: Manipulator,
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Actuator forces (N, 3) and the moment about +z0 that must hold the platform (N,),
    for N platform samples (positions m, velocities m/s, accelerations m/s^2; (N, 3))."""
    model = peer.model
    nv = model.nv
    platform = slice(peer.platform_dof, peer.platform_dof + 6)
    rest = np.setdiff1d(np.arange(nv), np.arange(nv)[platform])
    forces, moments = [], []
    for p, v_g, a_g in zip(position, velocity, acceleration, strict=True):
        q = configuration(peer, manipulator, p)
        jac = _constraint_jacobian(peer, q)
        v = np.zeros(nv)
        v[platform] = np.concatenate([v_g, np.zeros(3)])  # local = world: it does not turn
        v[rest] = np.linalg.lstsq(jac[:, rest], -jac[:, platform] @ v[platform], rcond=None)[0]
        a = np.zeros(nv)
        a[platform] = np.concatenate([a_g, np.zeros(3)])
        drift = _drift(peer, q, v)
        a[rest] = np.linalg.lstsq(
            jac[:, rest], -jac[:, platform] @ a[platform] - drift, rcond=None
        )[0]
        tau = pin.rnea(model, peer.data, q, v, a)
        # tau = S^T f + J^T lambda + e_yaw M: unknowns (f, lambda, M).
        selection = np.zeros((nv, 3))
        for leg, dof in enumerate(peer.slide_dofs):
            selection[dof, leg] = 1.0
        yaw = np.zeros((nv, 1))
        yaw[peer.platform_dof + 5, 0] = 1.0
        # The moment is an unknown only where the constraints cannot supply it (yaw free).
        held = np.linalg.matrix_rank(np.hstack([jac.T, yaw])) == np.linalg.matrix_rank(jac.T)
        system = np.hstack([selection, jac.T] + ([] if held else [yaw]))
        solution = np.linalg.lstsq(system, tau, rcond=None)[0]
        forces.append(solution[:3])
        moments.append(0.0 if held else solution[-1])
    return np.array(forces), np.array(moments)
