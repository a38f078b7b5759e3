"""upu3: kinematics and dynamics of 3-UPU parallel manipulators.

Built from S. Staicu and C. Popa, *Dynamics of the translational 3-UPU
parallel manipulator*. The core never imports plotting or the command line.

>>> import upu3
>>> m = upu3.Manipulator.paper()
>>> motion = upu3.paper_motion("vertical", m)
>>> result = upu3.solve_motion(m, motion, [0.0, 3.0])
>>> result.force.shape
(2, 3)
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

from ._version import __version__

# Every public name and the module that defines it, imported on its first use (module
# __getattr__, PEP 562): `import upu3` itself loads no NumPy and no stage, and a command
# or a script loads only the stages it touches. The same names, imported as type
# checkers and editors read them, are under TYPE_CHECKING below (tests/test_layers.py
# holds the two lists equal).
_HOMES = {
    "ExcitingTrajectory": "analysis.excitation",
    "exciting_trajectory": "analysis.excitation",
    "Identification": "analysis.identification",
    "identify": "analysis.identification",
    "ExampleError": "analysis.fit",
    "ExampleFit": "analysis.fit",
    "fit_example": "analysis.fit",
    "MobilityReport": "analysis.mobility",
    "mobility": "analysis.mobility",
    "retime": "analysis.retime",
    "StiffnessResult": "analysis.structure",
    "stiffness": "analysis.structure",
    "Workspace": "analysis.workspace",
    "workspace": "analysis.workspace",
    "ConditionLimits": "conditioning",
    "ENGINES": "dynamics",
    "METHODS": "dynamics",
    "ActuatorSizing": "dynamics",
    "InverseDynamicsResult": "dynamics",
    "JointReactions": "dynamics",
    "Sizing": "dynamics",
    "Solver": "dynamics",
    "inverse_dynamics": "dynamics",
    "operating_envelope": "dynamics.envelope",
    "inverse_dynamics_chunks": "dynamics",
    "solve_motion": "dynamics",
    "solve_motion_chunks": "dynamics",
    "BaseParameters": "dynamics.base_parameters",
    "base_parameters": "dynamics.base_parameters",
    "parameters": "dynamics.regressor",
    "regressor": "dynamics.regressor",
    "ConfigError": "errors",
    "LimitError": "errors",
    "LimitWarning": "errors",
    "MotionError": "errors",
    "NearSingularWarning": "errors",
    "SingularPoseError": "errors",
    "UnreachablePoseError": "errors",
    "Upu3Error": "errors",
    "Configuration": "kinematics",
    "KinematicJacobian": "kinematics",
    "MechanismPoints": "kinematics",
    "forward_kinematics": "kinematics",
    "inverse_kinematics": "kinematics",
    "kinematic_jacobian": "kinematics",
    "mechanism_points": "kinematics",
    "solve_kinematics": "kinematics",
    "LEG_NAMES": "model",
    "Limits": "model",
    "Manipulator": "model",
    "Model": "model",
    "Structure": "model",
    "PAPER_CASES": "motion",
    "CosineMotion": "motion",
    "HelixMotion": "motion",
    "MotionSamples": "motion",
    "TableMotion": "motion",
    "WaypointMotion": "motion",
    "load_trajectory": "motion",
    "paper_motion": "motion",
    "path_from": "motion.path_curve",
    "trajectory_from_mapping": "motion",
    "uniform_times": "motion",
    "ForceInputError": "simulation",
    "ForceTable": "simulation",
    "JointLimitStop": "simulation",
    "SimulationError": "simulation",
    "SimulationResult": "simulation",
    "simulate": "simulation",
    "simulate_control": "simulation.control",
}

if TYPE_CHECKING:
    from .analysis.excitation import ExcitingTrajectory, exciting_trajectory
    from .analysis.fit import ExampleError, ExampleFit, fit_example
    from .analysis.identification import Identification, identify
    from .analysis.mobility import MobilityReport, mobility
    from .analysis.retime import retime
    from .analysis.structure import StiffnessResult, stiffness
    from .analysis.workspace import Workspace, workspace
    from .conditioning import ConditionLimits
    from .dynamics import (
        ENGINES,
        METHODS,
        ActuatorSizing,
        InverseDynamicsResult,
        JointReactions,
        Sizing,
        Solver,
        inverse_dynamics,
        inverse_dynamics_chunks,
        solve_motion,
        solve_motion_chunks,
    )
    from .dynamics.base_parameters import BaseParameters, base_parameters
    from .dynamics.envelope import operating_envelope
    from .dynamics.regressor import parameters, regressor
    from .errors import (
        ConfigError,
        LimitError,
        LimitWarning,
        MotionError,
        NearSingularWarning,
        SingularPoseError,
        UnreachablePoseError,
        Upu3Error,
    )
    from .kinematics import (
        Configuration,
        KinematicJacobian,
        MechanismPoints,
        forward_kinematics,
        inverse_kinematics,
        kinematic_jacobian,
        mechanism_points,
        solve_kinematics,
    )
    from .model import LEG_NAMES, Limits, Manipulator, Model, Structure
    from .motion import (
        PAPER_CASES,
        CosineMotion,
        HelixMotion,
        MotionSamples,
        TableMotion,
        WaypointMotion,
        load_trajectory,
        paper_motion,
        trajectory_from_mapping,
        uniform_times,
    )
    from .motion.path_curve import path_from
    from .simulation import (
        ForceInputError,
        ForceTable,
        JointLimitStop,
        SimulationError,
        SimulationResult,
        simulate,
    )
    from .simulation.control import simulate_control


def __getattr__(name: str) -> object:
    """The public ``name``, imported from its module on first use (then an attribute
    of the package like any other)."""
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f".{home}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))


def sweep(
    spec,
    out=None,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    chunk: int | None = None,
    progress: bool = False,
    allow_limits: bool = False,
    overwrite: bool = False,
):
    """A design sweep on Dask (:func:`upu3.analysis.sweep_run.run_sweep`): one row a design of
    ``spec`` (a ``[sweep]`` TOML file, its parsed mapping, or a
    :class:`~upu3.analysis.sweep.SweepSpec`) as a pandas DataFrame; ``out`` a folder for
    ``designs.parquet``; ``allow_limits``: a design beyond its joint limits is a row with
    its metrics and ``limit_samples`` > 0, not an error; ``resume`` continues and
    ``overwrite`` replaces the ``designs.parquet`` already in ``out`` (else refused).
    Needs the ``upu3[sweep]`` extra (imported only here).

    Parameters
    ----------
    spec : str, path, mapping or SweepSpec
        The designs: a ``[sweep]`` TOML file, its parsed mapping or a ``SweepSpec``.
    out : str or path, optional
        A folder for ``designs.parquet``; default none (the frame only).
    scheduler : str, optional
        The address of a running Dask scheduler (``tcp://host:port``); default a local
        cluster of ``workers`` processes, started and closed here.
    workers : int, optional
        Worker processes of the local cluster (a count); default the CPUs.
    resume, overwrite : bool
        Continue, or replace, the ``designs.parquet`` already in ``out``.
    chunk : int, optional
        Designs per task (a count).
    progress : bool
        Draw a progress bar of the designs done on stderr.
    allow_limits : bool
        A design beyond its joint limits is a row with ``limit_samples`` > 0.

    Returns
    -------
    pandas.DataFrame
        One row a design: its parameters (SI units) and metrics.

    Notes
    -----
    With a local cluster the workers are new processes that import the script: call
    ``upu3.sweep`` under ``if __name__ == "__main__":`` in a script.
    """
    from .analysis.sweep_run import run_sweep

    return run_sweep(
        spec,
        out=out,
        scheduler=scheduler,
        workers=workers,
        resume=resume,
        chunk=chunk,
        progress=progress,
        allow_limits=allow_limits,
        overwrite=overwrite,
    )


__all__ = [
    "__version__",
    "LEG_NAMES",
    "ENGINES",
    "METHODS",
    "PAPER_CASES",
    "ActuatorSizing",
    "BaseParameters",
    "ConditionLimits",
    "ConfigError",
    "Configuration",
    "CosineMotion",
    "ExampleError",
    "ExampleFit",
    "ExcitingTrajectory",
    "ForceInputError",
    "ForceTable",
    "HelixMotion",
    "Identification",
    "InverseDynamicsResult",
    "JointLimitStop",
    "JointReactions",
    "KinematicJacobian",
    "LimitError",
    "LimitWarning",
    "Limits",
    "Manipulator",
    "MechanismPoints",
    "MobilityReport",
    "Model",
    "MotionError",
    "MotionSamples",
    "NearSingularWarning",
    "SimulationError",
    "SimulationResult",
    "SingularPoseError",
    "Sizing",
    "Solver",
    "StiffnessResult",
    "Structure",
    "TableMotion",
    "UnreachablePoseError",
    "Upu3Error",
    "fit_example",
    "forward_kinematics",
    "WaypointMotion",
    "Workspace",
    "base_parameters",
    "exciting_trajectory",
    "identify",
    "inverse_dynamics",
    "inverse_dynamics_chunks",
    "inverse_kinematics",
    "load_trajectory",
    "kinematic_jacobian",
    "mechanism_points",
    "mobility",
    "operating_envelope",
    "paper_motion",
    "path_from",
    "retime",
    "parameters",
    "regressor",
    "simulate",
    "simulate_control",
    "solve_kinematics",
    "solve_motion",
    "solve_motion_chunks",
    "stiffness",
    "sweep",
    "trajectory_from_mapping",
    "uniform_times",
    "workspace",
]
