"""Export the mechanism to other engines' formats (MuJoCo MJCF). No engine is imported.

The MJCF model is written in upu3's fixed frame (z0 down, so gravity is
``(0, 0, +g)``), with every body at the central configuration (``qpos0``):

* each leg: a ``cylinder_L`` body at A1 with the two hinges of the base
  universal joint (base axis, then the cylinder axis z2) and a slide joint
  carrying ``piston_L`` (the lower half of the piston, frame 3 at A3);
* ``platform``: a free body at G; for each leg it carries ``piston_top_L`` at A4
  through the two hinges of the platform universal joint (platform-fixed axis
  parallel to the base axis, then z2);
* each loop is closed by a stiff ``weld`` between the two halves of the
  piston, each half with half the piston's mass and inertia about the same
  centre of mass, so that the constraint acts inside a massive body;
* motors ``A``, ``B``, ``C`` on the slides, gear 1: the control is the actuator
  force in N (positive pushes the piston out);
* the joint limits of ``[limits]`` (:class:`~upu3.model.limits.Limits`) as MuJoCo joint
  ranges, ``limited="true"``: each slide ``range`` is the stroke less the slider's
  position at the central configuration (a slide's ``qpos`` is ``lambda32`` less it), each
  base hinge's the range of ``phi10`` (first hinge) or ``phi21`` (second), in radians (their
  ``qpos`` are those angles, 0 at the central configuration); an angle without a limit
  leaves its hinge unlimited. The platform's hinges have no limit in ``[limits]``.

Solver settings: RK4 at 0.1 ms, weld ``solref`` time constant 0.2 ms (twice the
timestep, critically damped) and ``solimp`` 0.9999: the loops then close to
well under a micrometre (MuJoCo's stock softness leaves about 0.5 mm here). The joint
limits are as stiff (``solreflimit``, ``solimplimit``): a slide driven into its stroke's
end stops there, where MuJoCo's stock softness lets it sink centimetres past.
"""

from __future__ import annotations

import math

import numpy as np

from ..kinematics.inverse import inverse_kinematics
from ..model.manipulator import Manipulator
from ..model.paper import LEG_NAMES
from ..spatial import P32

TIMESTEP = 1e-4  # s
WELD_SOLREF = (2e-4, 1.0)  # time constant (s), damping ratio
WELD_SOLIMP = (0.9999, 0.9999, 0.001, 0.5, 2.0)


def _v(values) -> str:
    return " ".join(repr(float(v)) for v in np.ravel(values))


def _range(pair, offset: float = 0.0, scale: float = 1.0) -> str:
    """`` range="lo hi" limited="true"`` of a ``(min, max)`` limit, less ``offset`` and
    times ``scale``; ``""`` for no limit."""
    if pair is None:
        return ""
    low, high = ((float(value) - offset) * scale for value in pair)
    return f' range="{low!r} {high!r}" limited="true"'


def mjcf(manipulator: Manipulator) -> str:
    """The MJCF (MuJoCo XML) text of ``manipulator`` at its central configuration, its
    joint limits as the joints' ranges."""
    m = manipulator
    limits = m.limits
    radians = math.pi / 180.0
    phi10 = _range(limits.phi10_deg, scale=radians)
    phi21 = _range(limits.phi21_deg, scale=radians)
    stroke = _range(limits.stroke, offset=m.initial_slider)
    config = inverse_kinematics(m, m.central_position)
    p20, p30 = config.p20[0], config.p30[0]  # rows: frame axes in frame 0
    axes = m.base_axis_vectors
    half_inertia = np.array(m.piston_inertia_com) / 2.0
    lines = [
        f'<mujoco model="upu3 3-UPU ({m.base_axis if isinstance(m.base_axis, str) else "axes"})">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{TIMESTEP!r}" integrator="RK4" gravity="0 0 {m.gravity!r}" '
        'tolerance="1e-12" iterations="200">',
        '    <flag contact="disable"/>',
        "  </option>",
        "  <default>",
        '    <geom contype="0" conaffinity="0" group="1"/>',
        f'    <equality solref="{_v(WELD_SOLREF)}" solimp="{_v(WELD_SOLIMP)}"/>',
        f'    <joint solreflimit="{_v(WELD_SOLREF)}" solimplimit="{_v(WELD_SOLIMP)}"/>',
        "  </default>",
        "  <worldbody>",
        '    <light pos="0 0 -2" dir="0 0 1"/>',
    ]
    for leg, name in enumerate(LEG_NAMES):
        local_axis = p20[leg] @ axes[leg]  # base axis in frame 2
        lines += [
            f'    <body name="cylinder_{name}" pos="{_v(m.base_joints[leg])}" '
            f'xyaxes="{_v(p20[leg, 0])} {_v(p20[leg, 1])}">',
            f'      <joint name="base_{name}_1" type="hinge" axis="{_v(local_axis)}"{phi10}/>',
            f'      <joint name="base_{name}_2" type="hinge" axis="0 0 1"{phi21}/>',
            f'      <inertial pos="{m.cylinder_com!r} 0 0" mass="{m.cylinder_mass!r}" '
            f'diaginertia="{_v(m.cylinder_inertia_com)}"/>',
            f'      <geom type="capsule" fromto="0 0 0 {m.cylinder_length!r} 0 0" size="0.02"/>',
            f'      <body name="piston_{name}" pos="{m.initial_slider!r} 0 0" '
            f'xyaxes="{_v(P32[0])} {_v(P32[1])}">',
            f'        <joint name="slide_{name}" type="slide" axis="0 0 1"{stroke}/>',
            f'        <inertial pos="0 0 {m.piston_com!r}" mass="{m.piston_mass / 2.0!r}" '
            f'diaginertia="{_v(half_inertia)}"/>',
            f'        <geom type="capsule" fromto="0 0 0 0 0 {m.piston_length!r}" size="0.012"/>',
            "      </body>",
            "    </body>",
        ]
    lines += [
        f'    <body name="platform" pos="{_v(m.central_position)}">',
        '      <freejoint name="platform"/>',
        f'      <inertial pos="0 0 0" mass="{m.platform_mass!r}" '
        f'diaginertia="{_v(m.platform_inertia)}"/>',
        f'      <geom type="cylinder" size="{m.platform_radius!r} 0.01"/>',
    ]
    z2_in_frame3 = P32 @ np.array([0.0, 0.0, 1.0])
    for leg, name in enumerate(LEG_NAMES):
        local_axis = p30[leg] @ axes[leg]  # base axis in frame 3
        lines += [
            f'      <body name="piston_top_{name}" pos="{_v(m.platform_joint_offsets[leg])}" '
            f'xyaxes="{_v(p30[leg, 0])} {_v(p30[leg, 1])}">',
            f'        <joint name="platform_{name}_1" type="hinge" axis="{_v(local_axis)}"/>',
            f'        <joint name="platform_{name}_2" type="hinge" axis="{_v(z2_in_frame3)}"/>',
            f'        <inertial pos="0 0 {m.piston_com - m.piston_length!r}" '
            f'mass="{m.piston_mass / 2.0!r}" diaginertia="{_v(half_inertia)}"/>',
            "      </body>",
        ]
    lines += ["    </body>", "  </worldbody>", "  <equality>"]
    for name in LEG_NAMES:
        lines.append(
            f'    <weld name="loop_{name}" body1="piston_{name}" body2="piston_top_{name}" '
            f'relpose="0 0 {m.piston_length!r} 1 0 0 0"/>'
        )
    lines += ["  </equality>", "  <actuator>"]
    for name in LEG_NAMES:
        lines.append(f'    <motor name="{name}" joint="slide_{name}" gear="1"/>')
    lines += ["  </actuator>", "</mujoco>"]
    return "\n".join(lines) + "\n"
