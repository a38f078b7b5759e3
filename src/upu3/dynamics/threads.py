"""Batches shared by threads: the compiled kernel releases the GIL, so a long batch is
cut in blocks that a pool of threads computes, with one result whatever thread computed
which block."""

from __future__ import annotations

import itertools
import threading
from typing import TYPE_CHECKING

import numpy as np

from ..errors import MotionError, show
from . import kernel

if TYPE_CHECKING:
    from concurrent.futures import ThreadPoolExecutor

# Below this many samples per thread a batch runs on the calling thread alone.
MIN_SAMPLES_PER_THREAD = 2048
# A shared batch is cut in this many blocks per thread, taken in turn by the threads that
# are free: a thread slowed by other work on its core takes fewer of them.
BLOCKS_PER_THREAD = 8

_executor: ThreadPoolExecutor | None = None
_executor_lock = threading.Lock()


def check_threads(threads: int) -> int:
    """Validate ``threads`` (an int >= 1)."""
    if type(threads) is int and threads >= 1:  # the common case, without isinstance's union
        return threads
    if isinstance(threads, bool) or not isinstance(threads, int | np.integer) or threads < 1:
        raise MotionError(f"threads = {show(threads)}: must be an integer >= 1")
    return int(threads)


def _pool(threads: int) -> ThreadPoolExecutor:
    from concurrent.futures import ThreadPoolExecutor  # on the first batch that shares

    global _executor
    with _executor_lock:
        if _executor is None or _executor._max_workers < threads - 1:
            _executor = ThreadPoolExecutor(max_workers=threads - 1, thread_name_prefix="upu3")
        return _executor


def run_batch(batch, before, after, n: int, threads: int, report: np.ndarray) -> np.ndarray:
    """Run ``batch(*before, report, start, stop, *after)`` over 0..n, shared by ``threads``
    threads; returns the report of the whole batch.

    A shared batch is cut in contiguous blocks (:data:`BLOCKS_PER_THREAD` per thread),
    each with its own report; every thread takes the next block not yet taken until none
    is left, and the reports are merged in the blocks' order: the outputs and the report
    are those of one run over the batch, whatever thread computed which block.
    """
    if threads == 1 or n < 2 * MIN_SAMPLES_PER_THREAD:
        batch(*before, report, 0, n, *after)  # also resets the report
        return report
    threads = min(threads, n // MIN_SAMPLES_PER_THREAD)
    blocks = min(threads * BLOCKS_PER_THREAD, n // MIN_SAMPLES_PER_THREAD)
    bounds = [n * k // blocks for k in range(blocks + 1)]
    reports = [kernel.new_report() for _ in range(blocks)]
    taken = itertools.count()  # next() on it is atomic under the GIL

    def work() -> None:
        k = next(taken)
        while k < blocks:
            batch(*before, reports[k], bounds[k], bounds[k + 1], *after)
            k = next(taken)

    pool = _pool(threads)
    futures = [pool.submit(work) for _ in range(threads - 1)]
    work()
    for future in futures:
        future.result()
    return kernel.merge_reports(reports)
