"""``upu3 control``: computed-torque control of the mechanism along a motion, sampled at
``--rate``, against the same loop without feed-forward, with every controller call timed
(:func:`~upu3.simulation.control.simulate_control`)."""

from __future__ import annotations

import argparse
import json

import numpy as np

from ...io.output import STDOUT, open_output, write_stdout
from ...motion.cosine import PAPER_CASES
from ...simulation.control import simulate_control
from ..arguments import positive_float, ranged, say
from ..inputs import add_engine, add_model_options, command_motion, load_manipulator

COLUMNS = (
    "t", "ex", "ey", "ez", "ex_pd", "ey_pd", "ez_pd",
    "f_A", "f_B", "f_C", "f_A_pd", "f_B_pd", "f_C_pd", "call_us",
)  # fmt: skip
DEADLINES = (1000.0, 10000.0)  # Hz: the loops the run says it would keep up with
percent = ranged(float, -99.0, 1000.0, ">= -99 (%)", "<= 1000 (%)")
non_negative = ranged(float, 0.0, 1.0, ">= 0 m", "<= 1 m")


def register(commands) -> None:
    """``upu3 control``: its options, and :func:`run` to carry it out."""
    command = commands.add_parser(
        "control",
        help="computed-torque control of the mechanism in a simulated real-time loop",
        description="Simulate a sampled control loop: the feed-forward of the model's "
        "inverse dynamics plus a PD on the slider errors (computed torque), driving the "
        "mechanism's forward dynamics (its masses and inertias perturbed by --model-error), "
        "and the same loop with the PD alone. Prints the tracking error of G (RMS and peak, "
        "m) and of the forces (N) of both, and the measured time of each controller call "
        "(median, 99th percentile, maximum, us) with whether a 1 kHz and a 10 kHz loop would "
        "meet its deadline.",
    )
    motion = command.add_mutually_exclusive_group()
    motion.add_argument("--trajectory", metavar="FILE", help="the desired motion's file")
    motion.add_argument("--case", choices=list(PAPER_CASES), help="a paper motion")
    add_model_options(command)
    command.add_argument(
        "--rate", type=positive_float, default=1000.0, metavar="HZ",
        help="the controller's sampling rate (default 1000 Hz)",
    )  # fmt: skip
    command.add_argument(
        "--model-error", type=percent, default=0.0, metavar="PCT",
        help="the real masses and inertias are the model's times 1 + PCT/100 (default 0)",
    )  # fmt: skip
    command.add_argument(
        "--noise", type=non_negative, default=0.0, metavar="M",
        help="standard deviation of the noise on the measured position of G, m (default 0)",
    )  # fmt: skip
    command.add_argument(
        "--bandwidth", type=positive_float, default=10.0, metavar="HZ",
        help="of the PD: gains w^2 and 2 w times the model's inertia at the sliders, "
        "w = 2 pi HZ (default 10)",
    )  # fmt: skip
    command.add_argument(
        "--span", type=positive_float, metavar="S",
        help="simulated span from the motion's start, s (default the whole motion)",
    )  # fmt: skip
    command.add_argument(
        "-o", "--output", metavar="RUN.csv",
        help="the run's samples: " + ",".join(COLUMNS) + " (s, m, N, us); '-' stdout",
    )  # fmt: skip
    command.add_argument(
        "--format", choices=("text", "json"), default="text", help="text (default) or json"
    )
    add_engine(command)
    command.set_defaults(run=run, amplitude=None, duration=None, times=None, samples=None)


def run_text(result) -> str:
    """The run's figures in words."""
    figures = result.to_dict()
    lines = [
        f"computed torque: G error RMS {figures['rms_error']:.3g} m, peak "
        f"{figures['peak_error']:.3g} m; force error RMS {figures['rms_force_error']:.3g} N",
        f"PD alone:        G error RMS {figures['rms_error_pd']:.3g} m, peak "
        f"{figures['peak_error_pd']:.3g} m; force error RMS {figures['rms_force_error_pd']:.3g} N",
        f"controller call (measured, {len(result.call_us)} calls): median "
        f"{figures['call_us_median']:.1f} us, 99th percentile {figures['call_us_p99']:.1f} us, "
        f"max {figures['call_us_max']:.1f} us",
    ]
    for rate in DEADLINES:
        period = 1e6 / rate
        late = int(np.count_nonzero(result.call_us > period))
        verdict = "meets its deadline on every call" if late == 0 else f"misses it {late} times"
        lines.append(f"a {rate / 1000:g} kHz loop ({period:g} us a call) {verdict}")
    return "\n".join(lines) + "\n"


def run(args: argparse.Namespace) -> int:
    manipulator = load_manipulator(args)
    _, motion = command_motion(args, manipulator)
    result = simulate_control(
        manipulator,
        motion,
        rate=args.rate,
        model_error=args.model_error / 100.0,
        noise=args.noise,
        bandwidth=args.bandwidth,
        duration=args.span,
        engine=args.engine,
    )
    if args.output is not None:
        data = np.column_stack(
            [
                result.times, result.position_error, result.position_error_pd,
                result.force, result.force_pd, result.call_us,
            ]
        )  # fmt: skip
        with open_output(args.output, "w", option="-o") as stream:
            stream.write(",".join(COLUMNS) + "\n")
            for row in data:
                stream.write(",".join(repr(float(value)) for value in row) + "\n")
    text = json.dumps(result.to_dict()) + "\n" if args.format == "json" else run_text(result)
    if args.output == STDOUT:
        for line in text.splitlines():
            say(line)
    else:
        write_stdout(text)
    return 0
