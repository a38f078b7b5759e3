"""Speed of the stiffness and natural frequencies against the forces alone.

    python benchmarks/bench_stiffness.py [--size 1000000] [--repeat 3]

Prints the samples per second of ``upu3.inverse_dynamics(..., reactions=False)`` (the
forces alone, the compiled kernel) and of ``upu3.stiffness(...)`` (those forces, then K,
its eigen-pairs, the compliance, the deflection, the mass matrix, the frequencies and
the modes by the compiled structural kernel) on the same random poses of the paper's
manipulator, and their ratio; the issue's target is a ratio of at least 0.3. Wall time
is the best of ``--repeat`` runs, after one call that compiles or loads the kernels.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

import upu3


def best(function, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=1_000_000, help="samples (default 1e6)")
    parser.add_argument("--repeat", type=int, default=3, help="runs, the best kept")
    args = parser.parse_args()
    m = upu3.Manipulator(structure={"actuator_stiffness": 2.0e6})
    rng = np.random.default_rng(1)
    position = m.central_position + rng.uniform(-0.05, 0.05, (args.size, 3))
    velocity = rng.normal(0.0, 0.2, (args.size, 3))
    acceleration = rng.normal(0.0, 0.5, (args.size, 3))
    upu3.stiffness(m, position[:10], velocity[:10], acceleration[:10])  # compile or load

    def forces() -> None:
        upu3.inverse_dynamics(m, position, velocity, acceleration, reactions=False)

    def structure() -> None:
        upu3.stiffness(m, position, velocity, acceleration)

    forces_time = best(forces, args.repeat)
    structure_time = best(structure, args.repeat)
    print(f"samples: {args.size}")
    print(f"forces alone:             {args.size / forces_time:12.0f} samples/s")
    print(f"stiffness and frequencies: {args.size / structure_time:12.0f} samples/s")
    print(f"ratio: {forces_time / structure_time:.3f} (target >= 0.3)")


if __name__ == "__main__":
    main()
