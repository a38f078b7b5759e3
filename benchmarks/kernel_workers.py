"""The measurements of ``benchmarks/bench_kernel.py``, each run in a fresh process (its
``--worker`` option): a batch, a batch of forces alone, one-sample calls, the Pinocchio
peer, and the instructions of the recursive block loop."""

from __future__ import annotations

import re
import resource
import threading
import time
import timeit

import numpy as np

CPU = time.thread_time  # the clock of the one-sample calls (processor time)


def _samples(n: int):
    import upu3

    m = upu3.Manipulator.paper()
    motion = upu3.paper_motion("combined", m)
    s = motion.evaluate(np.linspace(0.0, motion.duration, n))
    return m, np.ascontiguousarray(s.position), s.velocity, s.acceleration


def worker_batch(
    method: str, n: int, threads: int, reactions: bool, repeat: int, per_sample: bool = False
) -> dict:
    """One batch measurement, in this (fresh) process; ``per_sample``: the recursive
    batch one sample at a time (the kernel's ``recursive_samples``, the path before the
    blocks), for the ratio of the blocks to it."""
    import upu3
    from upu3.dynamics import kernel

    m, p, v, a = _samples(n)
    entries = kernel.compiled()
    if per_sample:
        entries[method] = entries["recursive_samples"]
    upu3.inverse_dynamics(m, p[:10], v[:10], a[:10], method=method, reactions=reactions)  # load
    entry, in_kernel, caller = entries[method], [], threading.get_ident()

    def timed_entry(*args):  # CPU time of the calling thread in the batch loops
        start = time.thread_time()
        try:
            return entry(*args)
        finally:
            if threading.get_ident() == caller:
                in_kernel.append(time.thread_time() - start)

    entries[method] = timed_entry
    wall, cpu, process, serial = (float("inf"),) * 4
    for _ in range(repeat):
        in_kernel.clear()
        start, start_cpu = time.perf_counter(), time.thread_time()
        start_process = time.process_time()
        result = upu3.inverse_dynamics(
            m, p, v, a, method=method, reactions=reactions, threads=threads
        )
        elapsed, elapsed_cpu = time.perf_counter() - start, time.thread_time() - start_cpu
        elapsed_process = time.process_time() - start_process
        del result
        wall, cpu = min(wall, elapsed), min(cpu, elapsed_cpu)
        process = min(process, elapsed_process)
        serial = min(serial, elapsed_cpu - sum(in_kernel))
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # kB on Linux
    return {"wall": wall, "cpu": cpu, "process": process, "serial": serial, "peak": peak}


# Arithmetic instructions of x86-64 on doubles: packed (...pd) or scalar (...sd).
_ARITHMETIC = re.compile(
    r"^\s+v?(add|sub|mul|div|sqrt|min|max|f[n]?m(?:add|sub)\d*|cmp\w*?)(pd|sd)\s+([^\n]*)",
    re.M,
)


def worker_asm() -> dict:
    """The arithmetic instructions of the recursive block loop (the kernel's
    ``blocks._recursive_block``, the function the batch calls). Its basic blocks
    with packed instructions are the vectorized loop: how many of their arithmetic
    instructions are packed (several samples each), how many scalar; and how many scalar
    ones the rest holds (LLVM's scalar copy of the loop, run only if the arrays overlap)."""
    from upu3.dynamics import kernel
    from upu3.dynamics.kernel import blocks

    kernel.compiled()
    m, *_ = _samples(2)
    block = blocks.new_block()
    block[:] = 1.0
    function = blocks._recursive_block  # the compiled one, since compiled()
    function(kernel.PackedModel.from_model(m).array, block)
    asm = function.inspect_asm(function.signatures[0])
    counts = {"packed": 0, "scalar": 0, "ymm": 0, "zmm": 0, "scalar_elsewhere": 0}
    for basic_block in re.split(r"^[.\w$]+:", asm, flags=re.M):  # a label starts one
        found = _ARITHMETIC.findall(basic_block)
        packed = [operands for _, kind, operands in found if kind == "pd"]
        scalar = len(found) - len(packed)
        if not packed:
            counts["scalar_elsewhere"] += scalar
            continue
        counts["packed"] += len(packed)
        counts["scalar"] += scalar
        counts["ymm"] += sum("ymm" in operands for operands in packed)
        counts["zmm"] += sum("zmm" in operands for operands in packed)
    return counts | {"block": blocks.BLOCK}


def worker_forces(method: str, n: int, threads: int, repeat: int, per_sample: bool) -> dict:
    """A batch of forces alone (``Solver.forces(p, v, a, out=)``, no joint written), in this
    (fresh) process; ``per_sample`` as :func:`worker_batch`."""
    import upu3
    from upu3.dynamics import kernel

    m, p, v, a = _samples(n)
    entries = kernel.compiled()
    if per_sample:
        entries[method] = entries["recursive_samples"]
    solver = upu3.Solver(m, method=method, threads=threads)
    out = np.empty((n, 3))
    wall, cpu, process = (float("inf"),) * 3
    for _ in range(repeat):
        start, start_cpu, start_process = (
            time.perf_counter(),
            time.thread_time(),
            time.process_time(),
        )
        solver.forces(p, v, a, out=out)
        wall = min(wall, time.perf_counter() - start)
        cpu = min(cpu, time.thread_time() - start_cpu)
        process = min(process, time.process_time() - start_process)
    return {"wall": wall, "cpu": cpu, "process": process, "serial": 0.0, "peak": 0}


def worker_single(method: str, number: int) -> dict:
    """Microseconds per one-sample call: Solver.forces (out given, and a new array
    without it), an allocation of three floats alone, and inverse_dynamics: its plain
    path (a clean report: the kernel's result) and, with ``chunk`` given, the ordinary one
    through the pieces (what a call that warns takes, its warning aside). Timed in the
    thread's processor time (:data:`CPU`): on a shared machine a call's wall time also
    counts the other processes' turns, a hundred times the call itself under load."""
    import upu3

    m, p, v, a = _samples(50)
    p1, v1, a1 = p[20].copy(), v[20].copy(), a[20].copy()
    solver = upu3.Solver(m, method=method)
    out = np.empty(3)
    solver.forces(p1, v1, a1, out=out)
    upu3.inverse_dynamics(m, p1, v1, a1, method=method, reactions=False)
    solver.forces(p1, v1, a1)
    solver_us = min(
        timeit.repeat(
            lambda: solver.forces(p1, v1, a1, out=out), number=number, repeat=5, timer=CPU
        )
    )
    new_us = min(
        timeit.repeat(lambda: solver.forces(p1, v1, a1), number=number, repeat=5, timer=CPU)
    )
    empty_us = min(timeit.repeat(lambda: np.empty(3), number=number, repeat=5, timer=CPU))
    direct_us = min(
        timeit.repeat(
            lambda: upu3.inverse_dynamics(m, p1, v1, a1, method=method, reactions=False),
            number=number // 4,
            repeat=5,
            timer=CPU,
        )
    )
    pieces_us = min(
        timeit.repeat(
            lambda: upu3.inverse_dynamics(
                m, p1, v1, a1, method=method, reactions=False, chunk=1 << 20
            ),
            number=number // 4,
            repeat=5,
            timer=CPU,
        )
    )
    return {
        "pieces": pieces_us / (number // 4) * 1e6,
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
