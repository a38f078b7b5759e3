"""Time per sample of inverse dynamics in batch, for every method (run on demand).

    python benchmarks/bench_inverse_dynamics.py [--sizes 1,1000,100000] [--repeat 5]

Prints, for each method, output (forces alone, or with the joint reactions) and
batch size, the best wall time of a call, the time per sample and the samples
per second, and the machine it ran on.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import upu3

OUTPUTS = ((False, "forces"), (True, "forces+reactions"))


def best_time(function, repeat: int) -> float:
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        best = min(best, time.perf_counter() - start)
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", default="1,100,10000,100000")
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    sizes = [int(s) for s in args.sizes.split(",")]
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
        f"Python {platform.python_version()}, numpy {np.__version__}"
    )
    print(
        f"{'method':<10} {'output':<17} {'N':>8} {'call [ms]':>11} {'per sample [us]':>16} "
        f"{'samples/s':>12}"
    )
    per_sample = {}
    for reactions, output in OUTPUTS:
        for method in upu3.METHODS:
            for n in sizes:
                s = motion.evaluate(np.linspace(0.0, motion.duration, n))

                def call(s=s, method=method, reactions=reactions):
                    return upu3.inverse_dynamics(
                        m,
                        s.position,
                        s.velocity,
                        s.acceleration,
                        method=method,
                        reactions=reactions,
                    )

                call()  # warm up
                elapsed = best_time(call, args.repeat)
                per_sample[method, output, n] = elapsed / n
                print(
                    f"{method:<10} {output:<17} {n:>8} {elapsed * 1e3:>11.3f} "
                    f"{elapsed / n * 1e6:>16.3f} {n / elapsed:>12.0f}"
                )
    try:
        from upu3.peers import pinocchio_3upu
    except ImportError:
        print("pinocchio peer: not installed (pip install upu3[engines])")
    else:
        peer = pinocchio_3upu.build(m)
        n = min(100, max(sizes))
        s = motion.evaluate(np.linspace(0.0, motion.duration, n))
        elapsed = best_time(
            lambda: pinocchio_3upu.inverse_dynamics(
                peer, m, s.position, s.velocity, s.acceleration
            ),
            max(1, args.repeat // 2),
        )
        print(
            f"{'pinocchio':<10} {'forces':<17} {n:>8} {elapsed * 1e3:>11.3f} "
            f"{elapsed / n * 1e6:>16.3f} {n / elapsed:>12.0f}   (RNEA + loop constraints, "
            "one sample at a time)"
        )
    largest = max(sizes)
    for _, output in OUTPUTS:
        for method in [name for name in upu3.METHODS if name != "recursive"]:
            ratio = per_sample[method, output, largest] / per_sample["recursive", output, largest]
            print(f"{method} / recursive time per sample, {output}, N = {largest}: {ratio:.2f}")


if __name__ == "__main__":
    main()
