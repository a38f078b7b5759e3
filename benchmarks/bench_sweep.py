"""Speed of a design sweep end to end, on 1 and 2 local Dask workers.

    python benchmarks/bench_sweep.py [--designs 100000] [--samples 241] [--workers 1,2]

The specification is the one of docs/how-to/sweeps.md (and of issue 14): the paper's combined
motion, a grid of 3 base radii x 3 platform radii and uniform draws of the height and the
platform's mass, as many draws as make ``--designs``. For each worker count it prints the wall time
from the call to the DataFrame (local cluster started and closed, every worker loading the
kernel, the designs solved, the parquet file written), the designs per second, the share
of the workers' time spent in the compiled kernel's calls, the workers' processor time per
design (what an idle machine would take per core), the processor time of this process
(the client, and the local cluster's scheduler, which runs in it: gathering the rows,
the DataFrame, the parquet writes, the progress bar) and its peak resident memory so far
(the largest run's, with ``--workers`` in increasing order), and the load of the machine (shared
with other processes, which slows every wall-clock figure). Processor times do not
depend on the load; on an idle machine the wall time is about the fixed cost (cluster
started and closed, workers loading the kernel) plus the workers' processor time over
the worker count.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import resource
import tempfile
import time


def spec(designs: int, samples: int) -> dict:
    return {
        "sweep": {
            "trajectory": "combined",
            "samples": samples,
            "grid": {
                "geometry.base_radius": [0.5, 0.6, 0.7],
                "geometry.platform_radius": [0.15, 0.2, 0.25],
            },
            "random": {
                "count": math.ceil(designs / 9),
                "seed": 1,
                "geometry.height": [0.6, 1.0],
                "mass.platform": [3.0, 8.0],
            },
        }
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--designs", type=int, default=100_000)
    parser.add_argument("--samples", type=int, default=241)
    parser.add_argument("--workers", default="1,2", help="worker counts, comma-separated")
    args = parser.parse_args()
    import upu3

    cores = os.cpu_count()
    print(f"machine: {platform.machine()}, {cores} cores, Python {platform.python_version()}")
    for workers in (int(w) for w in args.workers.split(",")):
        load = os.getloadavg()[0]
        with tempfile.TemporaryDirectory() as out:
            started, client = time.perf_counter(), time.process_time()
            frame = upu3.sweep(spec(args.designs, args.samples), out=out, workers=workers)
            wall = time.perf_counter() - started
            client = time.process_time() - client
        seconds = frame.attrs["seconds"]
        share = seconds["kernel"] / (wall * workers)
        print(
            f"{workers} worker(s): {len(frame)} designs x {args.samples} samples in {wall:.1f} s "
            f"= {len(frame) / wall:,.0f} designs/s ({frame['reachable'].mean():.0%} reachable); "
            f"in the chunks {seconds['chunk']:.1f} s of worker time ({seconds['cpu']:.1f} s "
            f"of processor time, {seconds['cpu'] / len(frame) * 1e3:.3f} ms a design), in the "
            f"kernel's calls {seconds['kernel']:.1f} s = {share:.0%} of the {workers} "
            f"worker(s)' wall time, {seconds['kernel'] / seconds['chunk']:.0%} of the chunks' "
            f"time; this process (client and scheduler) {client:.1f} s of processor time, "
            f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB peak "
            f"resident (so far); load average before {load:.1f}"
        )


if __name__ == "__main__":
    main()
