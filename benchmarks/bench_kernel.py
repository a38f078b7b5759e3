"""Speed of inverse dynamics through the compiled kernel, both methods (``make bench``).

    python benchmarks/bench_kernel.py [--size 1000000] [--reactions-size 1000000]
                                      [--repeat 3] [--data FOLDER]

Prints, in one run: the machine; for both methods the samples per second in batch
(1 and 2 threads, forces and joint motion alone, or with the joint reactions),
the microseconds of one call through ``Solver.forces`` (into a given ``out=``, and
without it: their ratio) and through
``inverse_dynamics`` (N = 1), the peak memory of the process for the batch of
forces alone, the floating-point operations per sample (counted in the
kernel, ``tools/kernel_count.py``) and the Pinocchio peer per
sample when it is installed; then the ratios; then the import and first-call
times of a fresh process. Each batch runs in a fresh subprocess, so that its
peak resident memory (``ru_maxrss``) is its own. Wall time is the best of
``--repeat`` runs (the result is freed after the clock stops); CPU time (of the
calling thread) is beside it, since on a shared machine wall time also counts the
other processes.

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
import platform
import re
import resource
import subprocess
import sys
import threading
import time
import timeit
from pathlib import Path

import numpy as np

METHODS = ("recursive", "lagrange")


def _samples(n: int):
    import upu3

    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    s = motion.evaluate(np.linspace(0.0, motion.duration, n))
    return m, np.ascontiguousarray(s.position), s.velocity, s.acceleration


def worker_batch(method: str, n: int, threads: int, reactions: bool, repeat: int) -> dict:
    """One batch measurement, in this (fresh) process."""
    import upu3
    from upu3.dynamics import kernel

    m, p, v, a = _samples(n)
    upu3.inverse_dynamics(m, p[:10], v[:10], a[:10], method=method, reactions=reactions)  # load
    entries = kernel.compiled()
    entry, in_kernel, caller = entries[method], [], threading.get_ident()

    def timed_entry(*args):  # CPU time of the calling thread in the batch loops
        start = time.thread_time()
        try:
            return entry(*args)
        finally:
            if threading.get_ident() == caller:
                in_kernel.append(time.thread_time() - start)

    entries[method] = timed_entry
    wall, cpu, serial = float("inf"), float("inf"), float("inf")
    for _ in range(repeat):
        in_kernel.clear()
        start, start_cpu = time.perf_counter(), time.thread_time()
        result = upu3.inverse_dynamics(
            m, p, v, a, method=method, reactions=reactions, threads=threads
        )
        elapsed, elapsed_cpu = time.perf_counter() - start, time.thread_time() - start_cpu
        del result
        wall, cpu = min(wall, elapsed), min(cpu, elapsed_cpu)
        serial = min(serial, elapsed_cpu - sum(in_kernel))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # kB on Linux
    return {"wall": wall, "cpu": cpu, "serial": serial, "peak": peak}


def worker_single(method: str, number: int) -> dict:
    """Microseconds per one-sample call: Solver.forces (out given, and a new array
    without it), an allocation of three floats alone, and inverse_dynamics."""
    import upu3

    m, p, v, a = _samples(50)
    p1, v1, a1 = p[20].copy(), v[20].copy(), a[20].copy()
    solver = upu3.Solver(m, method=method)
    out = np.empty(3)
    solver.forces(p1, v1, a1, out=out)
    upu3.inverse_dynamics(m, p1, v1, a1, method=method, reactions=False)
    solver.forces(p1, v1, a1)
    solver_us = min(
        timeit.repeat(lambda: solver.forces(p1, v1, a1, out=out), number=number, repeat=5)
    )
    new_us = min(timeit.repeat(lambda: solver.forces(p1, v1, a1), number=number, repeat=5))
    empty_us = min(timeit.repeat(lambda: np.empty(3), number=number, repeat=5))
    direct_us = min(
        timeit.repeat(
            lambda: upu3.inverse_dynamics(m, p1, v1, a1, method=method, reactions=False),
            number=number // 4,
            repeat=5,
        )
    )
    return {
        "solver": solver_us / number * 1e6,
        "solver_new": new_us / number * 1e6,
        "empty": empty_us / number * 1e6,
        "direct": direct_us / (number // 4) * 1e6,
    }


def worker_peer(n: int) -> dict:
    try:
        from upu3.peers import pinocchio_3upu
    except ImportError:
        return {}
    m, p, v, a = _samples(n)
    peer = pinocchio_3upu.build(m)
    start = time.perf_counter()
    pinocchio_3upu.inverse_dynamics(peer, m, p, v, a)
    return {"per_sample": (time.perf_counter() - start) / n}


def _run_worker(*args: str) -> dict:
    output = subprocess.run(
        [sys.executable, __file__, "--worker", *args],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    return json.loads(output.strip().splitlines()[-1])


def _fresh_process_times() -> dict:
    """``import upu3`` alone, its peer ``import numpy`` alone, and import + first kernel
    result (kernel cached), each in a fresh process (best of three)."""
    code_import = (
        "import time; t = time.perf_counter(); import upu3; print(time.perf_counter() - t)"
    )
    code_numpy = (
        "import time; t = time.perf_counter(); import numpy; print(time.perf_counter() - t)"
    )
    code_first = (
        "import time; t = time.perf_counter(); import numpy as np, upu3; "
        "m = upu3.Manipulator.paper(); "
        "upu3.inverse_dynamics(m, m.central_position, np.zeros(3), np.zeros(3), reactions=False); "
        "print(time.perf_counter() - t)"
    )
    subprocess.run([sys.executable, "-c", code_first], check=True, capture_output=True)  # cache
    times = {}
    for name, code in (
        ("import", code_import),
        ("import numpy", code_numpy),
        ("first result", code_first),
    ):
        runs = [
            float(
                subprocess.run(
                    [sys.executable, "-c", code], check=True, capture_output=True, text=True
                ).stdout
            )  # fmt: skip
            for _ in range(3)
        ]
        times[name] = min(runs)
    return times


def cpu_model() -> str:
    """The processor's model name (``/proc/cpuinfo``), else what ``platform`` says."""
    model = platform.processor() or platform.machine()
    try:
        with open("/proc/cpuinfo") as info:
            for line in info:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return model


def versions() -> dict:
    """Python's and the libraries' versions the figures were measured with (Pinocchio's
    only when it is installed)."""
    import numba

    import upu3

    found = {
        "python": platform.python_version(),
        "upu3": upu3.__version__,
        "numpy": np.__version__,
        "numba": numba.__version__,
    }
    try:
        import pinocchio

        found["pinocchio"] = pinocchio.__version__
    except ImportError:
        pass
    return found


def machine() -> str:
    found = versions()
    load = f", load average {os.getloadavg()[0]:.1f}"
    return (
        f"machine: {cpu_model()}, {os.cpu_count()} cores{load}; Python {found['python']}, "
        f"numpy {found['numpy']}, numba {found['numba']}"
    )


def machine_slug(model: str, cores: int | None) -> str:
    """The data file's name for a machine: its CPU model and core count in lower case,
    words joined by ``-`` (``intel-xeon-cpu-2-20ghz-2-cores``)."""
    words = re.sub(r"\(r\)|\(tm\)|\bcpu\b|@", " ", model.lower())
    words = re.sub(r"[^a-z0-9]+", "-", words).strip("-")
    return f"{words}-{cores}-cores"


def write_data(folder: str, record: dict) -> str:
    """``record`` as ``folder/<machine>.json`` (through upu3's output module: complete or
    not at all); the path written."""
    from upu3.io.output import open_output

    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, record["machine"]["slug"] + ".json")
    with open_output(path, option="--data") as stream:
        stream.write(json.dumps(record, indent=2) + "\n")
    return path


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
            method, n, threads, reactions, repeat = rest
            result = worker_batch(method, int(n), int(threads), reactions == "1", int(repeat))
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
        f"{'method':<10} {'output':<17} {'N':>8} {'threads':>7} {'wall [s]':>9} {'samples/s':>11} "
        f"{'CPU samples/s':>14} {'peak [MB]':>10} {'serial share':>13}"
    )
    for method in METHODS:
        for reactions, output, n in (
            (False, "forces+joints", args.size),
            (True, "every output", args.reactions_size),
        ):
            for threads in (1, 2):
                r = _run_worker("batch", method, str(n), str(threads), str(int(reactions)),
                                str(args.repeat))  # fmt: skip
                rows[method, reactions, threads] = r | {"n": n}
                # The CPU times are the calling thread's: meaningful for one thread only.
                cpu, serial = f"{'-':>14}", f"{'-':>13}"
                entry = {"method": method, "output": output, "samples": n, "threads": threads,
                         "wall_s": r["wall"], "samples_per_s": n / r["wall"],
                         "cpu_samples_per_s": None, "peak_mb": r["peak"] / 1e6,
                         "serial_share": None}  # fmt: skip
                if threads == 1:
                    cpu = f"{n / r['cpu']:>14.0f}"
                    serial = f"{r['serial'] / r['cpu']:>13.4f}"
                    entry["cpu_samples_per_s"] = n / r["cpu"]
                    entry["serial_share"] = r["serial"] / r["cpu"]
                record["batch"].append(entry)
                print(
                    f"{method:<10} {output:<17} {n:>8} {threads:>7} {r['wall']:>9.3f} "
                    f"{n / r['wall']:>11.0f} {cpu} {r['peak'] / 1e6:>10.0f} {serial}"
                )
    print()
    print(f"{'method':<10} {'Solver.forces [us]':>19} {'no out= [us]':>13} {'ratio':>6} "
          f"{'inverse_dynamics N=1 [us]':>26} {'flops/sample':>13} "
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
                "flops_per_sample": c["total"],
                "trig_sqrt_div_per_sample": special,
            }  # fmt: skip
        )
        record["operations"][method] = dict(c)
        record["operations"][f"{method} with reactions"] = dict(flops[method, "reactions"])
        print(
            f"{method:<10} {s['solver']:>19.2f} {s['solver_new']:>13.2f} "
            f"{s['solver_new'] / s['solver']:>6.2f} {s['direct']:>26.2f} {c['total']:>13} "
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
    batch = {k: rows[k]["n"] / rows[k]["wall"] for k in rows}
    ratios = record["ratios"]
    ratios["lagrange / recursive, time per sample, forces+joints"] = (
        batch[r, False, 1] / batch[g, False, 1]
    )
    ratios["lagrange / recursive, flops"] = flops[g]["total"] / flops[r]["total"]
    print(f"lagrange / recursive, time per sample, forces+joints: "
          f"{batch[r, False, 1] / batch[g, False, 1]:.2f}; flops: "
          f"{flops[g]['total'] / flops[r]['total']:.2f}")  # fmt: skip
    for method in METHODS:
        bounds = []
        for reactions in (False, True):
            row = rows[method, reactions, 1]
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
    fresh = _fresh_process_times()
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
