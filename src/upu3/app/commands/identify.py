"""``upu3 identify``: the dynamic parameters from a recorded run, written as a manipulator
file; with ``--validate`` the forces of another run predicted by it
(:func:`upu3.identify`)."""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from ..._version import __version__
from ...analysis.identification import DEFAULT_CUTOFF, Identification, identify, validate
from ...io.measurements import read_measurements
from ...io.output import open_output, write_stdout
from ...model.paper import LEG_NAMES
from ..arguments import positive_float
from ..inputs import add_engine, load_manipulator


def register(commands) -> None:
    """Add ``upu3 identify`` to the subparsers ``commands``."""
    command = commands.add_parser(
        "identify",
        help="identify masses, inertias and friction from a recorded run",
        description="The masses, first moments, inertias and actuator friction that the "
        "forces of a recorded run give, by least squares in the identifiable combinations "
        "(the base parameters); what the run cannot identify keeps its value of --config, "
        "whose geometry and gravity are taken as known. The run (--measurements) is a CSV "
        "with t (s, uniformly sampled), the slider positions lambda32_A,lambda32_B,lambda32_C "
        "(m) or G's x,y,z (m; with all six vx,vy,vz,ax,ay,az used as given), and the measured "
        "forces f_A,f_B,f_C (N). Prints each parameter with its standard deviation, the "
        "condition number of the scaled regressor and the RMS residual; -o writes the "
        "identified manipulator, a file every command takes.",
    )
    command.add_argument(
        "--config", metavar="FILE",
        help="the nominal manipulator (default the paper's): its geometry is kept, its "
        "parameters are the start",
    )  # fmt: skip
    command.add_argument(
        "--measurements", metavar="RUN.csv", required=True, help="the recorded run (CSV)"
    )
    command.add_argument(
        "-o", "--output", metavar="IDENTIFIED.toml",
        help="write the identified manipulator here (TOML); '-' standard output (the "
        "report then goes to standard error)",
    )  # fmt: skip
    command.add_argument(
        "--cutoff", type=positive_float, default=DEFAULT_CUTOFF, metavar="HZ",
        help=f"the zero-phase low-pass filter's cutoff, Hz (default {DEFAULT_CUTOFF:g}), below "
        "half the sampling rate; the samples at both ends where it has not settled are left "
        "out",
    )  # fmt: skip
    command.add_argument(
        "--validate", metavar="OTHER.csv",
        help="another recorded run: its forces predicted by the identified model, the RMS "
        "error per actuator and relative to the RMS force",
    )  # fmt: skip
    command.add_argument("--format", choices=("text", "json"), default="text",
                         help="text (default) or json, on standard output")  # fmt: skip
    add_engine(command)
    command.set_defaults(run=run)


def _percent(std: float, value: float) -> str:
    if not math.isfinite(std):
        return ""
    return f"{100.0 * std / abs(value):.3g} %" if value else ""


def text_report(found: Identification) -> str:
    """The parameters, base parameters and fit, aligned."""
    lines = [f"{found.samples} samples used, {found.left_out} left out at the ends"
             + (f" (filter cutoff {found.cutoff:g} Hz)" if found.cutoff else
                " (derivatives as given)")]  # fmt: skip
    if found.constrained:
        lines.append("physically consistent by constrained least squares (the plain one was not)")
    lines.append("")
    width = max(len(name) for name in found.names)
    lines.append(f"{'parameter':<{width}}  {'value':>13}  {'std':>11}  {'std %':>9}  identified")
    for name, value, std, known in zip(
        found.names, found.values, found.std, found.identified, strict=True
    ):
        shown = f"{std:11.4g}" if math.isfinite(std) else f"{'':11}"
        verdict = "yes" if known else "no (in a combination, or nominal)"
        lines.append(
            f"{name:<{width}}  {value:13.6g}  {shown}  {_percent(std, value):>9}  {verdict}"
        )
    lines.append("")
    lines.append("base parameters (the combinations the forces determine):")
    for name, value, std in zip(found.base.names, found.base_values, found.base_std, strict=True):
        lines.append(f"  {name} = {value:.6g} +- {std:.3g} ({_percent(std, value)})")
    lines.append("")
    lines.append(f"condition number of the scaled regressor: {found.condition:.4g}")
    rms = ", ".join(
        f"{leg} {r:.4g} N ({100 * r / f:.3g} %)" if f else f"{leg} {r:.4g} N"
        for leg, r, f in zip(LEG_NAMES, found.rms_residual, found.rms_force, strict=True)
    )
    lines.append(f"RMS residual of the forces: {rms}")
    return "\n".join(lines) + "\n"


def _validation_text(check: dict) -> str:
    rms = ", ".join(
        f"{leg} {e:.4g} N ({100 * r:.3g} %)"
        for leg, e, r in zip(LEG_NAMES, check["rms_error"], check["relative"], strict=True)
    )
    return (
        f"\nvalidation on {check['source']} ({check['samples']} samples): RMS error {rms}; "
        f"all {100 * check['relative_all']:.3g} % of the RMS force\n"
    )


def run(args: argparse.Namespace) -> int:
    nominal = load_manipulator(args)
    run_data = read_measurements(args.measurements)
    other = read_measurements(args.validate, "--validate") if args.validate else None
    found = identify(
        nominal, run_data.times, run_data.forces, cutoff=args.cutoff, engine=args.engine,
        **run_data.motion,
    )  # fmt: skip
    check = None
    if other is not None:
        check = validate(
            found.manipulator, other.times, other.forces, cutoff=args.cutoff,
            engine=args.engine, **other.motion,
        )  # fmt: skip
        check["source"] = other.source
    if args.output is not None:
        with open_output(args.output, option="-o") as stream:
            stream.write(
                f"# identified by upu3 {__version__} from {run_data.source}\n"
                + found.manipulator.to_toml()
            )
    if args.format == "json":
        data = {"upu3": __version__, "measurements": run_data.source, **found.to_dict()}
        if check is not None:
            data["validation"] = {
                key: (value.tolist() if isinstance(value, np.ndarray) else value)
                for key, value in check.items()
            }
        report = json.dumps(data, indent=2) + "\n"
    else:
        report = text_report(found) + ("" if check is None else _validation_text(check))
    if args.output == "-":  # the file on standard output: the report beside it, on stderr
        sys.stderr.write(report)
    else:
        write_stdout(report)
    return 0
