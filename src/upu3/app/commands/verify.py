"""``upu3 verify``: the recursive and Lagrange methods held against each other and energy."""

from __future__ import annotations

import argparse
import sys

from ...io.output import write_stdout
from ..arguments import non_negative_int, sample_count, say
from ..inputs import add_allow_limits, add_model_options, fit_notice, load_manipulator


def register(commands) -> None:
    """Add ``upu3 verify`` to the subparsers ``commands``."""
    verify = commands.add_parser(
        "verify", help="hold the recursive and Lagrange methods against each other and energy"
    )
    add_model_options(verify)
    verify.add_argument(
        "--samples", type=sample_count, default=31, metavar="N", help="per case (default 31)"
    )
    verify.add_argument(
        "--random",
        type=non_negative_int,
        default=20,
        metavar="K",
        help="random manipulators and motions (default 20)",
    )
    verify.add_argument("--seed", type=non_negative_int, default=0, help="of the random cases")
    add_allow_limits(verify)
    verify.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from ...analysis.verify import verify, verify_table

    manipulator = load_manipulator(args)
    checks = verify(
        manipulator,
        samples=args.samples,
        random_cases=args.random,
        seed=args.seed,
        allow_limits=args.allow_limits,
    )
    for check in checks:
        if check.fit is not None and check.fit.scaled:
            say(fit_notice(args, check.fit))
    write_stdout(verify_table(checks))
    failed = [c.name for c in checks if not c.passed]
    if failed:
        print(f"upu3: verify failed on {len(failed)} case(s): {', '.join(failed)}", file=sys.stderr)
        return 1
    write_stdout(f"all {len(checks)} cases agree\n")
    return 0
