"""Uses that mypy must refuse (tests/test_mypy.py: each line marked ``# refused``)."""

from __future__ import annotations

import numpy as np

import upu3

m = upu3.Manipulator.paper()
motion = upu3.paper_motion("combined", m)
upu3.solve_motion(m, motion, [0.0, 1.0], method="lagrang")  # refused
upu3.forward_kinematics(m, np.full((1, 3), 0.3), assembly="middle")  # refused
upu3.inverse_dynamics(m, [[0.0, 0.0, 0.8]], [[0.0] * 3], [[0.0] * 3], limits=None)  # refused
m.limits = upu3.Limits()  # refused
upu3.Solver(m).forces([0.0, 0.0, 0.8], [0.0] * 3, [0.0] * 3, out=[0.0] * 3)  # refused
