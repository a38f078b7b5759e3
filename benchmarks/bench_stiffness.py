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


def best(function, repeat: int) -> tuple[float, float]:
    """The best wall time and the best CPU time (of this process) of ``repeat`` runs, s."""
    walls, cpus = [], []
    for _ in range(repeat):
        start, cpu = time.perf_counter(), time.process_time()
        function()
        walls.append(time.perf_counter() - start)
        cpus.append(time.process_time() - cpu)
    return min(walls), min(cpus)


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

    forces_wall, forces_cpu = best(forces, args.repeat)
    structure_wall, structure_cpu = best(structure, args.repeat)
    n = args.size
    print(f"samples: {n}")
    print(
        f"forces alone:              {n / forces_wall:10.0f} samples/s (CPU: {n / forces_cpu:.0f})"
    )
    print(
        f"stiffness and frequencies: {n / structure_wall:10.0f} samples/s "
        f"(CPU: {n / structure_cpu:.0f})"
    )
    print(
        f"ratio: {forces_wall / structure_wall:.3f} (CPU: {forces_cpu / structure_cpu:.3f}; "
        "target >= 0.3)"
    )


if __name__ == "__main__":
    main()
