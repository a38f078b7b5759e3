"""Design sweeps on Dask: the designs of a specification, in chunks, on a local cluster
or an existing one, into ``DIR/designs.parquet``.

With :mod:`~upu3.analysis.sweep_store` (the file), the only modules of upu3 that import
Dask, distributed, pandas and pyarrow (the ``upu3[sweep]`` extra), each on first use;
``import upu3`` imports none of them. The computation per design is the core's
(:func:`upu3.analysis.sweep_eval.evaluate_designs`); here the designs are split into
chunks, sent to the workers, gathered as they come, and written.

Faults: distributed reruns the chunks of a worker that dies; the rows done are written
to ``designs.parquet`` (atomically, marked incomplete) every ``checkpoint`` seconds and
when the run is interrupted, so that ``resume=True`` computes only the rest. A row
depends on its design alone, so the file is the same whatever the workers and chunks.
"""

from __future__ import annotations

import logging
import math
import os
import re
import sys
import time
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ..errors import Upu3Error, show
from ..userfiles import input_named
from .sweep import SweepSpec, parse_sweep_spec, read_sweep_spec
from .sweep_designs import design_values
from .sweep_eval import evaluate_designs
from .sweep_store import (
    FILE,
    Gathered,
    arrow_table,
    compact_rows,
    data_frame,
    described_run,
    reused_rows,
    with_values,
    write_table,
)

if TYPE_CHECKING:
    import pandas
FIGURE = "pareto"  # the Pareto front's figure, FIGURE.png and FIGURE.svg
FIGURES = (f"{FIGURE}.png", f"{FIGURE}.svg")
# The address schemes of distributed's network transports (not "inproc": this process
# alone); an address without one is tcp, as distributed reads it.
SCHEMES = ("tcp", "tls", "ws", "wss", "ucx")
DEFAULT_CONNECT_TIMEOUT = 10.0  # s
_ADDRESS = re.compile(
    r"^(?:([A-Za-z][A-Za-z0-9+.-]*)://)?(\[[0-9A-Fa-f:.]+\]|[^\s:/\[\]]+):(\d+)/?$"
)


def check_scheduler_address(address: str) -> str:
    """``address`` if it names a Dask scheduler as distributed reads it (``tcp://HOST:PORT``,
    or another scheme of :data:`SCHEMES`, or ``HOST:PORT``); else :class:`Upu3Error`
    naming it and the schemes accepted. An ``inproc://`` address (distributed's in-process
    transport: the scheduler of a ``LocalCluster(processes=False)`` in this process, as a
    Python caller passes it) is taken as it is."""
    if isinstance(address, str) and address.lower().startswith("inproc://"):
        return address
    match = _ADDRESS.match(address) if isinstance(address, str) else None
    expected = f"expected tcp://HOST:PORT (schemes accepted: {', '.join(SCHEMES)})"
    if match is None or not 0 < int(match.group(3)) < 65536:
        scheme = (
            address.partition("://")[0] if isinstance(address, str) and "://" in address else None
        )
        if scheme is not None and scheme.lower() not in SCHEMES:
            raise Upu3Error(f"--scheduler {show(address)}: unknown scheme {scheme!r}; {expected}")
        raise Upu3Error(f"--scheduler {show(address)}: {expected}")
    if match.group(1) is not None and match.group(1).lower() not in SCHEMES:
        raise Upu3Error(
            f"--scheduler {show(address)}: unknown scheme {match.group(1)!r}; {expected}"
        )
    return address


EXTRA = "upu3[sweep]"
# Designs per chunk at most: about a quarter of a second of the kernel's time, long
# enough that Dask's few milliseconds per task do not show.
MAX_CHUNK = 1000
IN_FLIGHT = 4  # chunks handed out per worker at a time


def require_extra() -> None:
    """Import the sweep extra's packages, or say which is missing and how to install it."""
    for name in ("dask", "distributed", "pandas", "pyarrow"):
        try:
            __import__(name)
        except ImportError:
            raise Upu3Error(
                f"sweeps need the {EXTRA} extra ({name} is not installed): pip install '{EXTRA}'"
            ) from None


def as_spec(spec: SweepSpec | Mapping[str, Any] | str | os.PathLike[str]) -> SweepSpec:
    """A :class:`~upu3.analysis.sweep.SweepSpec` from itself, a parsed TOML mapping, or a
    file."""
    if isinstance(spec, SweepSpec):
        return spec
    if isinstance(spec, Mapping):
        return parse_sweep_spec(spec, "sweep")
    return read_sweep_spec(spec)


def evaluate_chunk(
    spec: SweepSpec, ids: list[int], columns: dict[str, list], allow_limits: bool = False
) -> tuple[dict[str, list], dict[str, float]]:
    """One task: the rows of designs ``ids`` (run on a worker), and the seconds it took:
    ``"chunk"`` (wall), ``"cpu"`` (the worker's processor time) and ``"kernel"`` (wall, in
    the kernel's calls)."""
    clock = {"kernel": 0.0}
    started, cpu = time.perf_counter(), time.process_time()
    rows = evaluate_designs(spec, ids, columns, clock=clock, allow_limits=allow_limits)
    rows = compact_rows({"design": list(ids), **rows})
    clock["chunk"] = time.perf_counter() - started
    clock["cpu"] = time.process_time() - cpu
    return rows, clock


def _chunks(designs: int, done: set[int], size: int) -> Iterator[list[int]]:
    """The designs ``0 .. designs - 1`` not in ``done``, in order, ``size`` at a time,
    made as they are asked for."""
    ids: list[int] = []
    for design in range(designs):
        if design in done:
            continue
        ids.append(design)
        if len(ids) == size:
            yield ids
            ids = []
    if ids:
        yield ids


NO_MAIN_GUARD = (
    "the local cluster's worker processes did not start; each imports the script that "
    'calls upu3.sweep, so a script must call it under `if __name__ == "__main__":`'
)


def importing_main_in_worker() -> bool:
    """True in a process that multiprocessing spawned while it runs its parent's script
    (as ``__mp_main__``, before the process is bootstrapped): there ``upu3.sweep`` cannot
    start a cluster."""
    # runpy's module for the script there, beside the process's own __main__ (distributed
    # aliases __mp_main__ to __main__ in the parent; spawn does too once bootstrapped)
    running = sys.modules.get("__mp_main__")
    return running is not None and running is not sys.modules.get("__main__")


def run_sweep(
    spec: SweepSpec | Mapping[str, Any] | str | os.PathLike[str],
    out: str | os.PathLike[str] | None = None,
    scheduler: str | None = None,
    workers: int | None = None,
    resume: bool = False,
    chunk: int | None = None,
    progress: bool = False,
    checkpoint: float = 30.0,
    on_chunk: Callable[[int], None] | None = None,
    allow_limits: bool = False,
    overwrite: bool = False,
    connect_timeout: float = DEFAULT_CONNECT_TIMEOUT,
    on_estimate: Callable[[int, float, int], None] | None = None,
) -> pandas.DataFrame:
    """Compute every design of a sweep on Dask; the rows as a pandas DataFrame.

    Parameters
    ----------
    spec : SweepSpec, mapping or path
        The specification (:func:`~upu3.analysis.sweep.read_sweep_spec`).
    out : path, optional
        A folder for ``designs.parquet`` (created when missing); None writes nothing.
    scheduler : str, optional
        The address of a running Dask scheduler (``tcp://host:port``); default a
        ``distributed.LocalCluster`` of ``workers`` processes of one thread each,
        started here and closed at the end.
    workers : int, optional
        Worker processes of the local cluster (default: one per core).
    resume : bool
        Reuse the rows already in ``out/designs.parquet`` (of the same specification)
        and compute only the others.
    connect_timeout : float
        Seconds to wait for the ``scheduler`` (default 10) before giving up, naming it.
    overwrite : bool
        Replace an ``out/designs.parquet`` already there; without ``resume`` or
        ``overwrite``, such a folder is refused (before any work, the file untouched).
    chunk : int, optional
        Designs per task (default: enough chunks for four per worker, at most
        :data:`MAX_CHUNK` designs each). The chunks are made as the workers take them,
        :data:`IN_FLIGHT` per worker at most, so that the memory does not grow with the
        number of designs (but for the rows themselves).
    progress : bool
        Draw a progress bar of the designs done on stderr.
    checkpoint : float
        Seconds between two writes of the rows done so far (with ``out``).
    on_chunk : callable, optional
        Called with the number of designs done after each chunk arrives.
    on_estimate : callable, optional
        Called once, when the first chunk arrives, with the number of designs to compute,
        the estimated seconds of the whole run (at that chunk's pace per design, shared
        by the workers) and the number of workers.
    allow_limits : bool
        A design beyond its joint limits (the base model's ``[limits]``) is a row with
        its metrics and the count ``limit_samples`` of its samples beyond them, not an
        error (``--allow-limits``).

    Returns
    -------
    pandas.DataFrame
        One row a design, by design number: ``design``, the swept keys, then
        ``spec.metrics`` (:data:`~upu3.analysis.sweep.METRICS` and the structural ones; SI
        units, in ``frame.attrs["units"]``).
    """
    require_extra()
    import distributed
    from tqdm import tqdm

    spec = as_spec(spec)
    for name, value, low in (("workers", workers, 1), ("chunk", chunk, 1)):
        if value is not None and (isinstance(value, bool) or not isinstance(value, int)):
            raise Upu3Error(f"{name} = {show(value)}: must be an integer >= {low}")
        if value is not None and value < low:
            raise Upu3Error(f"{name} = {show(value)}: must be an integer >= {low}")
    if scheduler is not None:
        check_scheduler_address(scheduler)
    if isinstance(connect_timeout, bool) or not (
        isinstance(connect_timeout, int | float) and 0 < connect_timeout < math.inf
    ):
        raise Upu3Error(f"connect_timeout = {show(connect_timeout)}: must be a number of s > 0")
    if scheduler is not None and workers is not None:
        raise Upu3Error("workers: the local cluster's; an existing scheduler has its own workers")
    if out is not None and os.fspath(out) == "-":
        raise Upu3Error("--out '-': a folder of files cannot be standard output")
    folder = None if out is None else Path(out)
    rows: dict[str, list] = {"design": []} | {name: [] for name in spec.metrics}
    if folder is not None:
        if folder.exists() and not folder.is_dir():
            raise Upu3Error(f"--out {str(out)!r}: exists and is not a folder")
        if not folder.absolute().parent.is_dir():
            raise Upu3Error(f"--out {str(out)!r}: its parent folder does not exist")
        for name in (FILE, *FIGURES):  # before any work: never onto a file it read
            where = input_named(folder / name)
            if where is not None:
                raise Upu3Error(
                    f"--out {str(out)!r}: {str(folder / name)!r} is the same file as {where}"
                )
        if (folder / FILE).exists():
            if resume and overwrite:
                raise Upu3Error("--resume and --overwrite: give one (continue or replace)")
            if resume:
                rows = reused_rows(spec, folder / FILE, allow_limits)
            elif not overwrite:
                raise Upu3Error(
                    f"--out {str(out)!r} holds {described_run(folder / FILE)}: give --resume "
                    "to continue it (same specification) or --overwrite to replace it"
                )
    done = set(rows["design"])
    remaining = spec.size - len(done)
    gathered = Gathered(rows)
    if not remaining:  # every row reused: nothing to compute, no cluster to start
        whole = arrow_table(spec, with_values(rows, spec), True, allow_limits)
        if folder is not None:
            write_table(whole, folder)
        return data_frame(whole, {})
    cluster = None
    if scheduler is None:
        if importing_main_in_worker():
            # A new worker process runs the script that spawned it: a script calling
            # upu3.sweep at its top level calls it again here, where multiprocessing
            # cannot start processes. Leave quietly: the parent says it in one line.
            raise SystemExit(1)
        try:
            cluster = distributed.LocalCluster(
                n_workers=workers or os.cpu_count() or 1,
                threads_per_worker=1,
                processes=True,
                dashboard_address=None,
                # No dashboard; its HTTP server (health checks) on a free port, not 8787.
                scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                silence_logs=logging.CRITICAL,  # not the shutdown races of heartbeats
            )
        except RuntimeError as error:  # a worker failed to start: "Nanny failed to start."
            raise Upu3Error(f"upu3.sweep: {NO_MAIN_GUARD} ({error})") from None
    try:
        if cluster is not None:
            client = distributed.Client(cluster, timeout=20)
        else:
            client = distributed.Client(scheduler, timeout=connect_timeout)
    except (OSError, TimeoutError) as error:
        if cluster is not None:
            cluster.close()
        raise Upu3Error(
            f"--scheduler {scheduler}: cannot connect within {connect_timeout:g} s ({error})"
        ) from None
    bar = tqdm(
        total=spec.size, initial=len(done), unit="design", desc="designs", file=sys.stderr,
        disable=not progress, dynamic_ncols=True,
    )  # fmt: skip
    complete = False
    seconds_spent: dict[str, float] = {}
    try:
        count = max(1, len(client.scheduler_info()["workers"]))
        size = chunk or max(1, min(MAX_CHUNK, math.ceil(remaining / (4 * count))))
        # Chunks made and handed out as workers take them, IN_FLIGHT per worker at most:
        # the client's memory is that of a few chunks (and of the rows), whatever the count.
        pending = _chunks(spec.size, done, size)

        def submit_next() -> distributed.Future | None:
            ids = next(pending, None)
            if ids is None:
                return None
            values = design_values(spec, ids)
            return client.submit(evaluate_chunk, spec, ids, values, allow_limits, pure=False)

        queue = distributed.as_completed()
        for _ in range(IN_FLIGHT * count):
            future = submit_next()
            if future is None:
                break
            queue.add(future)
        last = time.monotonic()
        first = True
        for future in queue:
            part, clock = future.result()
            future.release()
            following = submit_next()
            if following is not None:
                queue.add(following)
            for name, seconds in clock.items():
                seconds_spent[name] = seconds_spent.get(name, 0.0) + seconds
            gathered.add(part)
            bar.update(len(part["design"]))
            if first and on_estimate is not None:
                # The whole run at this chunk's pace, shared by the workers.
                per_design = clock["chunk"] / max(1, len(part["design"]))
                with tqdm.external_write_mode(file=sys.stderr):
                    on_estimate(remaining, per_design * remaining / count, count)
            first = False
            if on_chunk is not None:
                on_chunk(gathered.count)
            if folder is not None and time.monotonic() - last > checkpoint:
                rows = with_values(gathered.rows(), spec)
                write_table(arrow_table(spec, rows, False, allow_limits), folder)
                last = time.monotonic()
        complete = True
    finally:
        bar.close()
        try:
            whole = None
            if complete or (folder is not None and gathered.count):
                whole = arrow_table(
                    spec, with_values(gathered.rows(), spec), complete, allow_limits
                )
            if folder is not None and whole is not None:
                write_table(whole, folder)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    return data_frame(whole, seconds_spent)
