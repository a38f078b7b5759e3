"""The Lagrange method (eqs. 18-23): generated code, independence, agreement, multipliers."""

from __future__ import annotations

import ast
import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from physics import free_body_forces, static_forces
from strategies import SETTINGS, cases

import upu3
from upu3.analysis.sampling import random_manipulator, random_motion
from upu3.app.cli import main

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_regenerating_gives_the_committed_module():
    pytest.importorskip("sympy", reason="the codegen extra (SymPy) regenerates the module")
    spec = importlib.util.spec_from_file_location("generator", ROOT / "tools/generate_lagrange.py")
    generator = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(generator)
    committed = (ROOT / "src/upu3/dynamics/_lagrange_generated.py").read_text()
    assert generator.generate() == committed


def test_the_core_imports_no_sympy_plotting_cli_or_engine():
    """Solving with either method (the Lagrange one too: its generated module is plain
    Python) imports no SymPy, plotting, command line, integrator or engine."""
    code = (
        "import sys, upu3\n"
        "m = upu3.Manipulator.paper()\n"
        "for method in ('recursive', 'lagrange'):\n"
        "    upu3.solve_motion(m, upu3.paper_motion('combined'), [0.0, 1.0], method=method)\n"
        "heavy = {'matplotlib', 'sympy', 'mujoco', 'pinocchio', 'upu3.app', 'scipy.integrate'}\n"
        "assert not heavy & set(sys.modules), heavy & set(sys.modules)\n"
    )
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert completed.returncode == 0, completed.stderr


def test_lagrange_shares_only_model_motion_and_positions():
    """The Lagrange module may take positions from inverse kinematics, nothing else: no
    velocity, acceleration or force code of the recursive method. For the joint reactions
    it also shares the couple directions (geometry of the positions) and the result
    contract with the split of a platform moment among the couples (statics)."""
    tree = ast.parse((ROOT / "src/upu3/dynamics/lagrange.py").read_text())
    imported = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level > 0:
            where = "." * node.level + (node.module or "")
            imported.setdefault(where, set()).update(alias.name for alias in node.names)
    assert set(imported) <= {
        ".",  # the generated module
        "..conditioning",
        "..kinematics.inverse",
        "..model.constants",
        "..model.manipulator",
        "..spatial",  # the cross product: algebra, not the recursive method's code
        ".holding",
        ".result",
    }
    assert imported["."] == {"_lagrange_generated"}
    assert imported.get("..spatial", set()) <= {"cross"}
    assert imported["..kinematics.inverse"] <= {"inverse_kinematics", "constraint_couples"}
    assert imported["..conditioning"] <= {"ConditionLimits", "DEFAULT_LIMITS", "free_rotations"}
    assert imported[".holding"] <= {"platform_couples"}
    assert imported[".result"] <= {"JointReactions"}


def _relative_difference(m, motion, t):
    a = upu3.solve_motion(m, motion, t, method="recursive")
    b = upu3.solve_motion(m, motion, t, method="lagrange")
    return np.max(np.abs(a.force - b.force)) / np.max(np.abs(a.force))


@pytest.mark.parametrize("axis", ["vertical", "tangent"])
@pytest.mark.parametrize("case", list(upu3.PAPER_CASES))
def test_methods_agree_on_paper_cases(case, axis):
    m = upu3.Manipulator(base_axis=axis)
    t = np.linspace(0, 3, 301)
    assert _relative_difference(m, upu3.paper_motion(case, m), t) < 1e-8


@pytest.mark.parametrize("axis", ["vertical", "tangent", "random"])
def test_methods_agree_on_100_random_cases(axis):
    rng = np.random.default_rng(31415)
    worst = 0.0
    for _ in range(100):
        m = random_manipulator(rng, axis)
        motion = random_motion(rng, m)
        worst = max(worst, _relative_difference(m, motion, np.linspace(0, motion.duration, 25)))
    assert worst < 1e-8


@pytest.mark.parametrize("seed", range(4))
def test_static_multipliers_are_the_leg_end_forces_of_free_bodies(seed):
    """lambda_(3i+j) is component j of the force of the platform on leg i at A4: the
    same unknown Lambda_i of the free-body calculation in tests/physics.py."""
    rng = np.random.default_rng(seed)
    m = upu3.Manipulator.paper() if seed == 0 else random_manipulator(rng)
    pose = m.central_position + (0 if seed == 0 else rng.uniform(-0.05, 0.05, 3))
    result = upu3.inverse_dynamics(m, pose, np.zeros(3), np.zeros(3), method="lagrange")
    forces, leg_end = static_forces(m, pose)
    np.testing.assert_allclose(result.multipliers[0], leg_end.ravel(), rtol=1e-11, atol=1e-11)
    if seed == 0:
        # Vertical symmetric pose: each leg carries a third of the platform's weight.
        np.testing.assert_allclose(result.multipliers[0, 2::3], m.platform_mass * m.gravity / 3)


@pytest.mark.parametrize("case", ["horizontal", "combined"])
def test_moving_multipliers_match_free_bodies(case):
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion(case, m)
    t = np.linspace(0, 3, 7)
    result = upu3.solve_motion(m, motion, t, method="lagrange")
    _, leg_end = free_body_forces(m, motion, t)
    np.testing.assert_allclose(result.multipliers, leg_end.reshape(-1, 9), rtol=0, atol=1e-7)


def test_solve_method_lagrange_prints_multipliers(capsys):
    assert main(["solve", "--method", "lagrange", "--case", "horizontal", "--times", "3"]) == 0
    header, row = capsys.readouterr().out.splitlines()
    values = dict(zip(header.split(","), map(float, row.split(",")), strict=True))
    np.testing.assert_allclose(
        [values[f"f_{leg}"] for leg in "ABC"], (-36.39, -35.58, -10.43), rtol=6e-4
    )
    assert all(f"mu_{s}" in values for s in range(1, 10))


def test_verify_passes_and_can_fail(capsys, monkeypatch):
    assert main(["verify", "--random", "2", "--samples", "9"]) == 0
    out = capsys.readouterr().out
    assert "vertical" in out and "random 2" in out and "all 5 cases agree" in out
    import upu3.analysis.verify

    monkeypatch.setattr(upu3.analysis.verify, "ENERGY_TOLERANCE", 0.0)
    assert main(["verify", "--random", "0", "--samples", "5"]) == 1
    assert "verify failed" in capsys.readouterr().err


@SETTINGS
@given(cases(axes=("vertical", "tangent")))
def test_two_methods_agree(case):
    m, motion, t = case
    a = upu3.solve_motion(m, motion, t, method="recursive")
    b = upu3.solve_motion(m, motion, t, method="lagrange")
    assert np.max(np.abs(a.force - b.force)) <= 1e-8 * np.max(np.abs(a.force)) + 1e-12
    assert np.max(np.abs(a.yaw_moment - b.yaw_moment)) <= 1e-8 * (
        1.0 + np.max(np.abs(a.yaw_moment))
    )
