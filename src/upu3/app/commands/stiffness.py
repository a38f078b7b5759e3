"""``upu3 stiffness``: the platform's stiffness, deflection and natural frequencies at a pose."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ..._version import __version__
from ...analysis.clearance import PAIR_NAMES
from ...analysis.structure import StiffnessResult, stiffness
from ...io.output import write_stdout
from ...model.paper import LEG_NAMES
from ..arguments import parse_numbers
from ..inputs import add_allow_limits, add_engine, add_model_options, load_manipulator


def register(commands) -> None:
    """Add ``upu3 stiffness`` to the subparsers ``commands``."""
    command = commands.add_parser(
        "stiffness",
        help="stiffness, deflection and natural frequencies of the platform at a pose",
        description="The Cartesian stiffness K of the platform at rest at a pose (N/m: the "
        "actuators as springs of the file's [stiffness] section, preloaded by the static "
        "forces and the optional load), its eigenvalues and eigenvectors, the compliance, "
        "the deflection of G under those forces, and the natural frequencies and mode "
        "shapes of the whole mechanism; the legs' clearances with [collision], the rods' "
        "buckling margins with [structure].",
    )
    command.add_argument(
        "--at",
        required=True,
        metavar="X,Y,Z",
        help="the position of G in frame 0, m (z0 points down; the paper's central pose is "
        "0,0,0.8)",
    )
    add_model_options(command)
    command.add_argument(
        "--load",
        metavar="FX,FY,FZ",
        help="an external force on G, frame 0, N (default none): the actuators' forces "
        "holding it preload the springs and deflect the platform",
    )
    command.add_argument(
        "--format",
        choices=("text", "json"),
        default="text",
        help="text (default) or json (keys stiffness, eigenvalues, eigenvectors as columns, "
        "compliance, deflection, frequencies_hz, modes as columns)",
    )
    add_engine(command)
    add_allow_limits(command)
    command.set_defaults(run=run)


def _document(result: StiffnessResult) -> dict[str, object]:
    """The result's first pose as the JSON keys, SI units."""
    values: dict[str, object] = {
        "position": result.position[0],
        "force": result.force[0],
        "stiffness": result.stiffness[0],
        "eigenvalues": result.eigenvalues[0],
        "eigenvectors": result.eigenvectors[0],
        "compliance": result.compliance[0],
        "deflection": result.deflection[0],
        "mass_matrix": result.mass_matrix[0],
        "frequencies_hz": result.frequencies_hz[0],
        "modes": result.modes[0],
    }
    if result.clearance is not None:
        values["clearance"] = dict(zip(PAIR_NAMES, result.clearance[0].tolist(), strict=True))
    if result.buckling_margin is not None:
        margins = [m if np.isfinite(m) else None for m in result.buckling_margin[0].tolist()]
        values["buckling_margin"] = dict(zip(LEG_NAMES, margins, strict=True))
    return {k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in values.items()}


def _rows(matrix: np.ndarray, indent: str = "  ") -> str:
    return "".join(indent + "  ".join(f"{x:14.6e}" for x in row) + "\n" for row in matrix)


def _text(result: StiffnessResult) -> str:
    n = 0
    x, y, z = result.position[n]
    text = f"pose G = ({x:.6g}, {y:.6g}, {z:.6g}) m\n"
    text += (
        "forces (N): "
        + ", ".join(f"{leg} {f:.6g}" for leg, f in zip(LEG_NAMES, result.force[n], strict=True))
        + "\n"
    )
    text += "stiffness K (N/m):\n" + _rows(result.stiffness[n])
    text += "eigenvalues (N/m): " + ", ".join(f"{v:.6e}" for v in result.eigenvalues[n]) + "\n"
    text += "eigenvectors (columns):\n" + _rows(result.eigenvectors[n])
    text += "compliance K^-1 (m/N):\n" + _rows(result.compliance[n])
    text += "deflection of G (m): " + ", ".join(f"{v:.6e}" for v in result.deflection[n]) + "\n"
    text += (
        "natural frequencies (Hz): "
        + ", ".join(f"{v:.6g}" for v in result.frequencies_hz[n])
        + "\n"
    )
    text += "mode shapes (columns):\n" + _rows(result.modes[n])
    if result.clearance is not None:
        text += (
            "clearance (m): "
            + ", ".join(
                f"{pair} {c:.6g}" for pair, c in zip(PAIR_NAMES, result.clearance[n], strict=True)
            )
            + "\n"
        )
    if result.buckling_margin is not None:
        text += (
            "buckling margin: "
            + ", ".join(
                f"{leg} {m:.6g}"
                for leg, m in zip(LEG_NAMES, result.buckling_margin[n], strict=True)
            )
            + "\n"
        )
    return text


def run(args: argparse.Namespace) -> int:
    position = parse_numbers("--at", args.at, 3)
    load = None if args.load is None else parse_numbers("--load", args.load, 3)
    manipulator = load_manipulator(args)
    result = stiffness(
        manipulator, [position], load=None if load is None else [load],
        allow_limits=args.allow_limits, engine=args.engine,
    )  # fmt: skip
    if args.format == "json":
        document = {"upu3": __version__, "load": load, **_document(result)}
        write_stdout(json.dumps(document, indent=2) + "\n")
    else:
        write_stdout(_text(result))
    return 0
