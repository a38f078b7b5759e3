"""One vocabulary (issue 25, item 6): the condition-number limits are ``condition_limits``
in every public signature (``limits`` is the manipulator's joint limits only), time arrays
are ``times``, and ``reactions`` defaults the same wherever a full result is asked for."""

from __future__ import annotations

import dataclasses
import inspect

import numpy as np

import upu3

# Names that meant a condition-number limit (or a switch of the joint limits) in a
# function's signature before (a result's attribute holding one number, as
# ``Workspace.condition_limit``, or a model's ``joint_limits``, says what it is).
RETIRED = {"condition_limit", "error_limit", "joint_limits"}


def _public_callables():
    for name in upu3.__all__:
        item = getattr(upu3, name)
        if not callable(item):
            continue
        yield name, item
        if inspect.isclass(item):
            for key, value in vars(item).items():
                if inspect.isfunction(value) and (key == "__init__" or not key.startswith("_")):
                    yield f"{name}.{key}", value


def _is_record(label):
    owner = getattr(upu3, label.split(".")[0])
    return dataclasses.is_dataclass(owner)


def test_condition_limits_have_one_name_everywhere():
    wrong = []
    for label, member in _public_callables():
        try:
            parameters = inspect.signature(member).parameters
        except (TypeError, ValueError):
            continue
        annotations = getattr(member, "__annotations__", {})
        for parameter in parameters:
            hint = str(annotations.get(parameter, ""))
            if "ConditionLimits" in hint and parameter != "condition_limits":
                wrong.append(f"{label}({parameter}=): a ConditionLimits")
            if parameter == "limits" and label not in {"Manipulator", "Manipulator.__init__"}:
                wrong.append(f"{label}(limits=): not the joint limits")
            if parameter in RETIRED and not _is_record(label):
                wrong.append(f"{label}({parameter}=): retired name")
    assert not wrong, wrong
    assert "times" in inspect.signature(upu3.mobility).parameters  # was time=


def test_reactions_default_the_same_in_solver_and_inverse_dynamics(paper_manipulator):
    default = inspect.signature(upu3.inverse_dynamics).parameters["reactions"].default
    assert inspect.signature(upu3.Solver.solve).parameters["reactions"].default is default
    pose = paper_manipulator.central_position + np.array([[0.01, -0.02, 0.03]])
    velocity, acceleration = np.array([[0.1, 0.0, -0.2]]), np.array([[0.5, 0.3, 1.0]])
    solved = upu3.Solver(paper_manipulator, engine="reference").solve(pose, velocity, acceleration)
    expected = upu3.inverse_dynamics(
        paper_manipulator, pose, velocity, acceleration, engine="reference"
    )
    assert solved.reactions is not None
    np.testing.assert_allclose(
        solved.reactions.base_force, expected.reactions.base_force, rtol=1e-12
    )
