"""The numbers of the paper's application, in SI units, with their source.

Source: S. Staicu and C. Popa, *Dynamics of the translational 3-UPU parallel
manipulator*, section 3.2 ("As application let us consider ..."), and the
conventions fixed in docs/theory.md ("The paper's examples"):

==================  =========  ===========================================
symbol              value      meaning
==================  =========  ===========================================
``l0 = OA1``        0.6 m      radius of the circle of base joints
``r``               0.2 m      radius of the circle of platform joints
``h``               0.8 m      depth of G below the base at the central
                               configuration (z0 points down)
``nu``              30 deg     twist angle, eq. (1)
``l2``              1.0 m      cylinder length
``l3 = A3A4``       0.6 m      piston length
``m2``              1.0 kg     cylinder mass
``m3``              0.75 kg    piston mass
``mp``              5.0 kg     platform mass
``J2``              diag(0.01, 0.325, 0.325) kg m^2, about A2, frame 2
``J3``              diag(0.325, 0.325, 0.01) kg m^2, about A3, frame 3
``g``               9.81 m/s^2 gravity, along +z0
``Delta t``         3 s        duration of the example motions, eq. (4)
==================  =========  ===========================================

The centres of mass are at mid-length of the cylinder and the piston
(docs/theory.md, "Bodies and inertia"). The example amplitudes of eq. (4) are in
:mod:`upu3.motion`.
"""

from __future__ import annotations

import math

BASE_RADIUS = 0.6  # m, l0 = OA1
PLATFORM_RADIUS = 0.2  # m, r
HEIGHT = 0.8  # m, h
TWIST_DEG = 30.0  # deg, nu = pi/6, eq. (1)
CYLINDER_LENGTH = 1.0  # m, l2
PISTON_LENGTH = 0.6  # m, l3
CYLINDER_MASS = 1.0  # kg, m2
PISTON_MASS = 0.75  # kg, m3
PLATFORM_MASS = 5.0  # kg, mp
CYLINDER_INERTIA = (0.01, 0.325, 0.325)  # kg m^2, J2 about A2 in frame 2
PISTON_INERTIA = (0.325, 0.325, 0.01)  # kg m^2, J3 about A3 in frame 3
GRAVITY = 9.81  # m/s^2
DURATION = 3.0  # s, Delta t of eq. (4)


LEG_NAMES = ("A", "B", "C")


LEG_AZIMUTHS = (0.0, 2.0 * math.pi / 3.0, -2.0 * math.pi / 3.0)  # alpha_i, eq. (1)
