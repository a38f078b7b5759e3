"""Speed of inverse dynamics through the compiled kernel, both methods (``make bench``).

    python benchmarks/bench_kernel.py [--size 1000000] [--reactions-size 1000000]
                                      [--repeat 3] [--data FOLDER]

Prints, in one run: the machine (CPU model; numba and its LLVM); for both methods the
samples per second in batch (1 and 2 threads, forces and joint motion alone, or with the
joint reactions), and for the recursive forces also by the path before the blocks of
samples (the kernel's ``recursive_samples``, one sample at a time: the ratio of the two
in the same run); the share of packed instructions among the arithmetic of the
recursive block loop (counted in its assembly); the microseconds of one call through
``Solver.forces`` (into a given ``out=``, and without it: their ratio) and through
``inverse_dynamics`` (N = 1), the peak memory of the process for the batch of forces
alone, the floating-point operations per sample (counted in the kernel,
``tools/kernel_count.py``) and the Pinocchio peer per sample when it is installed; then
the ratios; then the import and first-call times of a fresh process (``machine_info``).
Each batch runs in a fresh subprocess, so that its peak resident memory (``ru_maxrss``)
is its own. Wall time is the best of ``--repeat`` runs (the result is freed after the
clock stops); CPU time is beside it (of the process, every thread, and of the calling
thread, for the samples per CPU second), since on a shared machine wall time also
counts the other processes.

With ``--data FOLDER`` (``make bench`` gives ``docs/performance``) every figure printed is
also written to ``FOLDER/<machine>.json``, with the machine (CPU model, cores), the Python
and library versions, the date and the load average at the start and the end; the
documentation's performance page renders one table per such file.

The one-thread runs also give the serial share of a batch: the CPU time of the call
spent outside the kernel's batch loops (validation, allocation, the result), which
threads cannot share, and the bound it puts on two threads (Amdahl,
``1 / (serial + (1 - serial) / 2)``). It does not depend on the load of the machine,
as the wall-clock ratio of two threads to one does.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import subprocess
import sys
from pathlib import Path

from kernel_workers import worker_asm, worker_batch, worker_forces, worker_peer, worker_single
from machine_info import cpu_model, fresh_process_times, machine, machine_slug, versions, write_data

METHODS = ("recursive", "lagrange")


def _run_worker(*args: str) -> dict:
    output = subprocess.run(
        [sys.executable, __file__, "--worker", *args],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(output.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--size", type=int, default=1_000_000)
    parser.add_argument("--reactions-size", type=int, default=1_000_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument(
        "--data", metavar="FOLDER", help="also write every figure to FOLDER/<machine>.json"
    )
    parser.add_argument("--worker", nargs="+", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.worker:
        kind, *rest = args.worker
        if kind == "batch":
            method, n, threads, reactions, repeat, per_sample = rest
            result = worker_batch(
                method, int(n), int(threads), reactions == "1", int(repeat), per_sample == "1"
            )
        elif kind == "asm":
            result = worker_asm()
        elif kind == "forces":
            method, n, threads, repeat, per_sample = rest
            result = worker_forces(method, int(n), int(threads), int(repeat), per_sample == "1")
        elif kind == "single":
            result = worker_single(rest[0], int(rest[1]))
        else:
            result = worker_peer(int(rest[0]))
        print(json.dumps(result))
        return

    import upu3

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
    from kernel_count import count_operations

    print(machine())
    started = datetime.datetime.now(datetime.UTC)
    record = {
        "machine": {
            "cpu": cpu_model(),
            "cores": os.cpu_count(),
            "slug": machine_slug(cpu_model(), os.cpu_count()),
        },
        "versions": versions(),
        "date": started.strftime("%Y-%m-%d %H:%M UTC"),
        "arguments": {
            "size": args.size,
            "reactions_size": args.reactions_size,
            "repeat": args.repeat,
        },  # fmt: skip
        "load_average": {"start": round(os.getloadavg()[0], 2)},
        "batch": [],
        "single_call": [],
        "operations": {},
        "ratios": {},
    }
    m = upu3.Manipulator.paper()
    rows = {}
    print(
        f"{'method':<10} {'output':<25} {'N':>8} {'threads':>7} {'wall [s]':>9} {'samples/s':>11} "
        f"{'CPU [s]':>8} {'CPU samples/s':>14} {'peak [MB]':>10} {'serial share':>13}"
    )
    # (method, reactions, per sample, output, N): the recursive forces also by the path
    # before the blocks (one sample at a time), for the ratio; and the forces alone
    # ("forces": Solver.forces, no joint written).
    runs = [
        (method, reactions, False, output, n)
        for method in METHODS
        for reactions, output, n in (
            (False, "forces+joints", args.size),
            (True, "every output", args.reactions_size),
        )
    ]
    runs[1:1] = [
        ("recursive", False, True, "forces+joints, per sample", args.size),
        ("recursive", "forces", False, "forces alone", args.size),
        ("recursive", "forces", True, "forces alone, per sample", args.size),
    ]
    for method, reactions, per_sample, output, n in runs:
        for threads in (1, 2):
            if reactions == "forces":
                r = _run_worker("forces", method, str(n), str(threads), str(args.repeat),
                                str(int(per_sample)))  # fmt: skip
            else:
                r = _run_worker("batch", method, str(n), str(threads), str(int(reactions)),
                                str(args.repeat), str(int(per_sample)))  # fmt: skip
            rows[method, reactions, threads, per_sample] = r | {"n": n}
            # The thread's CPU time and the serial share: meaningful for one thread only;
            # the process's CPU time (every thread) is given for both.
            cpu, serial = f"{'-':>14}", f"{'-':>13}"
            entry = {"method": method, "output": output, "samples": n, "threads": threads,
                     "wall_s": r["wall"], "samples_per_s": n / r["wall"],
                     "process_cpu_s": r["process"], "cpu_samples_per_s": None,
                     "peak_mb": r["peak"] / 1e6, "serial_share": None}  # fmt: skip
            if threads == 1:
                cpu = f"{n / r['cpu']:>14.0f}"
                serial = f"{r['serial'] / r['cpu']:>13.4f}"
                entry["cpu_samples_per_s"] = n / r["cpu"]
                entry["serial_share"] = r["serial"] / r["cpu"]
            if reactions == "forces":  # into out=: no allocation, no serial share measured
                serial, entry["serial_share"] = f"{'-':>13}", None
            record["batch"].append(entry)
            print(
                f"{method:<10} {output:<25} {n:>8} {threads:>7} {r['wall']:>9.3f} "
                f"{n / r['wall']:>11.0f} {r['process']:>8.3f} {cpu} {r['peak'] / 1e6:>10.0f} "
                f"{serial}"
            )
    asm = _run_worker("asm")
    record["block_loop"] = asm
    arithmetic = asm["packed"] + asm["scalar"]
    print(f"recursive block loop ({asm['block']} samples a block), vectorized: "
          f"{asm['packed']} of its {arithmetic} arithmetic instructions packed "
          f"({asm['packed'] / max(arithmetic, 1):.0%}; {asm['ymm']} on ymm, {asm['zmm']} on "
          f"zmm registers); its scalar copy (arrays overlapping): "
          f"{asm['scalar_elsewhere']}")  # fmt: skip
    print()
    print(f"{'method':<10} {'Solver.forces [us]':>19} {'no out= [us]':>13} {'ratio':>6} "
          f"{'inverse_dynamics N=1 [us]':>26} {'through the pieces [us]':>24} {'flops/sample':>13} "
          f"{'of which trig/sqrt/div':>23}")  # fmt: skip
    singles, flops = {}, {}
    for method in METHODS:
        singles[method] = s = _run_worker("single", method, "20000")
        flops[method] = c = count_operations(m, method)
        flops[method, "reactions"] = count_operations(m, method, reactions=True)
        special = sum(c.get(k, 0) for k in ("sin", "cos", "atan2", "sqrt", "div"))
        record["single_call"].append(
            {
                "method": method,
                "solver_forces_us": s["solver"],
                "inverse_dynamics_n1_us": s["direct"],
                "inverse_dynamics_n1_pieces_us": s["pieces"],
                "flops_per_sample": c["total"],
                "trig_sqrt_div_per_sample": special,
            }  # fmt: skip
        )
        record["operations"][method] = dict(c)
        record["operations"][f"{method} with reactions"] = dict(flops[method, "reactions"])
        print(
            f"{method:<10} {s['solver']:>19.2f} {s['solver_new']:>13.2f} "
            f"{s['solver_new'] / s['solver']:>6.2f} {s['direct']:>26.2f} {s['pieces']:>24.2f} "
            f"{c['total']:>13} "
            f"{special:>23}"
        )
    print(f"  Solver.forces without out= allocates its result: np.empty(3) alone takes "
          f"{singles[METHODS[0]]['empty']:.2f} us")  # fmt: skip
    for method in METHODS:
        detail = ", ".join(f"{k} {v}" for k, v in flops[method].items() if k != "total")
        print(f"  {method} operations per sample: {detail}")
    print(f"  with the reactions and holding moment: recursive "
          f"{flops['recursive', 'reactions']['total']}, Lagrange "
          f"{flops['lagrange', 'reactions']['total']} per sample")  # fmt: skip
    peer = _run_worker("peer", "200")
    record["pinocchio_peer_us_per_sample"] = peer["per_sample"] * 1e6 if peer else None
    if peer:
        print(f"pinocchio peer (RNEA + loop constraints): {peer['per_sample'] * 1e6:.1f} us/sample")
    else:
        print("pinocchio peer: not installed (pip install upu3[engines])")
    print()
    r, g = "recursive", "lagrange"
    batch = {k[:3]: rows[k]["n"] / rows[k]["wall"] for k in rows if not k[3]}
    before = {k[:3]: rows[k]["n"] / rows[k]["wall"] for k in rows if k[3]}
    ratios = record["ratios"]
    ratios["lagrange / recursive, time per sample, forces+joints"] = (
        batch[r, False, 1] / batch[g, False, 1]
    )
    ratios["lagrange / recursive, flops"] = flops[g]["total"] / flops[r]["total"]
    for output, kind in (("forces+joints", False), ("forces alone", "forces")):
        wall = [batch[r, kind, t] / before[r, kind, t] for t in (1, 2)]
        cpu = rows[r, kind, 1, False]["n"] / rows[r, kind, 1, False]["cpu"]
        cpu_before = rows[r, kind, 1, True]["n"] / rows[r, kind, 1, True]["cpu"]
        name = f"recursive {output}: blocks / one sample at a time"
        ratios[f"{name}, wall, 1 thread"], ratios[f"{name}, wall, 2 threads"] = wall
        ratios[f"{name}, CPU, 1 thread"] = cpu / cpu_before
        print(f"{name}: {wall[0]:.2f}x wall, {cpu / cpu_before:.2f}x CPU (1 thread); "
              f"{wall[1]:.2f}x wall (2 threads)")  # fmt: skip
    print(f"lagrange / recursive, time per sample, forces+joints: "
          f"{batch[r, False, 1] / batch[g, False, 1]:.2f}; flops: "
          f"{flops[g]['total'] / flops[r]['total']:.2f}")  # fmt: skip
    for method in METHODS:
        bounds = []
        for reactions in (False, True):
            row = rows[method, reactions, 1, False]
            share = row["serial"] / row["cpu"]
            bounds.append(f"{1.0 / (share + (1.0 - share) / 2.0):.2f}x")
            output = "every output" if reactions else "forces+joints"
            ratios[f"{method}: 2 threads / 1 thread, {output}"] = (
                batch[method, reactions, 2] / batch[method, reactions, 1]
            )
            ratios[f"{method}: serial share's bound on 2 threads, {output}"] = 1.0 / (
                share + (1.0 - share) / 2.0
            )
        ratios[f"{method}: every output / forces+joints, time per sample"] = (
            batch[method, False, 1] / batch[method, True, 1]
        )
        print(f"{method}: 2 threads / 1 thread, forces+joints: "
              f"{batch[method, False, 2] / batch[method, False, 1]:.2f}x, every output: "
              f"{batch[method, True, 2] / batch[method, True, 1]:.2f}x (serial share's "
              f"bound: {bounds[0]}, {bounds[1]}); every output / forces+joints time per "
              f"sample: {batch[method, False, 1] / batch[method, True, 1]:.1f}")  # fmt: skip
    if peer:
        ratios["pinocchio / recursive kernel, time per sample"] = (
            peer["per_sample"] * batch[r, False, 1]
        )
        print(f"pinocchio / recursive kernel, per sample: "
              f"{peer['per_sample'] * batch[r, False, 1]:.0f}x")  # fmt: skip
    fresh = fresh_process_times()
    print(f"fresh process: import upu3 {fresh['import']:.3f} s (import numpy alone "
          f"{fresh['import numpy']:.3f} s); import + first result "
          f"(kernel cached) {fresh['first result']:.2f} s")  # fmt: skip
    print(f"load average at the end: {os.getloadavg()[0]:.1f}")
    record["fresh_process"] = {
        "import_s": fresh["import"],
        "import_numpy_s": fresh["import numpy"],
        "first_result_s": fresh["first result"],
    }
    record["load_average"]["end"] = round(os.getloadavg()[0], 2)
    if args.data:
        print(f"figures written to {write_data(args.data, record)}")


if __name__ == "__main__":
    main()
