"""Time of a retiming and of one controller call (run on demand).

    python benchmarks/bench_cycle.py [--gridpoints 200] [--calls 20000]

Times ``upu3.retime`` of the paper's combined path (60 N, 0.3 m/s) at ``--gridpoints``,
the coefficients (the solver's three states a grid point) apart from TOPP-RA's passes;
then the controller call of ``upu3 control`` (``Solver.forces`` of one sample and the PD's
three 3x3 products) ``--calls`` times in a tight loop: median, 99th percentile and
maximum in us, and whether a 1 kHz and a 10 kHz loop would meet their deadlines. Prints
the machine and its load, since both change every figure.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import upu3
from upu3.analysis.retime import path_dynamics


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--gridpoints", type=int, default=200)
    parser.add_argument("--calls", type=int, default=20000)
    args = parser.parse_args()
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.2f}")  # fmt: skip
    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    path = upu3.path_from(motion)
    upu3.retime(m, path, force_limit=60.0, speed_limit=0.3, gridpoints=10)  # warm the kernel
    grid = np.linspace(0.0, path.length, args.gridpoints)
    started = time.perf_counter()
    path_dynamics(m, path, grid)
    coefficients = time.perf_counter() - started
    started = time.perf_counter()
    table = upu3.retime(m, path, force_limit=60.0, speed_limit=0.3, gridpoints=args.gridpoints)
    whole = time.perf_counter() - started
    print(
        f"retime, {args.gridpoints} grid points: {whole * 1e3:.1f} ms (coefficients "
        f"{coefficients * 1e3:.1f} ms); duration {table.duration:.6g} s"
    )
    solver = upu3.Solver(m)
    out = np.empty(3)
    p, v, a = m.central_position.copy(), np.zeros(3), np.zeros(3)
    jacobian = stiffness = damping = np.eye(3)
    solver.forces(p, v, a, out)
    calls = np.empty(args.calls)
    for k in range(args.calls):
        started_ns = time.perf_counter_ns()
        e = jacobian @ (p - p)
        e_dot = jacobian @ (v - v)
        f = stiffness @ e + damping @ e_dot + solver.forces(p, v, a, out)
        calls[k] = (time.perf_counter_ns() - started_ns) / 1000.0
    assert np.all(np.isfinite(f))
    print(f"controller call: median {np.median(calls):.1f} us, 99th percentile "
          f"{np.percentile(calls, 99):.1f} us, max {calls.max():.1f} us")  # fmt: skip
    for rate in (1000.0, 10000.0):
        late = int(np.count_nonzero(calls > 1e6 / rate))
        print(f"{rate / 1000:g} kHz: {late} of {args.calls} calls over {1e6 / rate:g} us")


if __name__ == "__main__":
    main()
