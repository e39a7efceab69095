"""Running independent jobs in process or through Dask, with a rich progress bar.

``scheduler``: ``None``/``"sync"`` (in this process, serial), ``"local"`` (a local Dask cluster
of ``workers`` processes — nothing to set up), ``"threads"`` (a local cluster of threads, for
tests) or the address of an existing Dask scheduler (``tcp://host:8786``).  Results come back
to this process, which writes them (``on_result``) — workers need no shared file system.
Jobs are deterministic functions of their arguments, so results do not depend on the number
of workers or the order they finish in.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Sequence
from typing import Any

from vitruvian.errors import InputError, MissingDependency


def _progress(enabled: bool, label: str, total: int):
    if not enabled:
        return contextlib.nullcontext(None)
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        Progress,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )

    return Progress(TextColumn(f"[bold]{label}"), BarColumn(), MofNCompleteColumn(),
                    TimeElapsedColumn(), TimeRemainingColumn(), transient=False)


@contextlib.contextmanager
def dask_client(scheduler: str, workers: int | None = None) -> Iterator[Any]:
    """A Dask client for ``scheduler`` (``local``, ``threads`` or an address)."""
    try:
        from dask.distributed import Client, LocalCluster
    except ImportError as err:  # pragma: no cover
        raise MissingDependency("parallel workspace runs", "workspace", err) from err
    if workers is not None and workers < 1:
        raise InputError(f"workers must be at least 1; got {workers}.")
    if scheduler in ("local", "threads"):
        import dask

        # Dask starts worker processes with MALLOC_TRIM_THRESHOLD_=65536, which makes glibc
        # return memory to the system so eagerly that the allocation-heavy posture solves
        # run ~40 % slower than in this process (measured); keep glibc's default.
        environ = {k: v for k, v in
                   dask.config.get("distributed.nanny.pre-spawn-environ", {}).items()
                   if k != "MALLOC_TRIM_THRESHOLD_"}
        with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
            cluster = LocalCluster(n_workers=workers or 2, threads_per_worker=1,
                                   processes=scheduler == "local", dashboard_address=":0",
                                   silence_logs=50)
        client = Client(cluster)
        try:
            yield client
        finally:
            client.close()
            cluster.close()
    elif "://" in scheduler:
        client = Client(scheduler)
        try:
            yield client
        finally:
            client.close()
    else:
        raise InputError(f"scheduler {scheduler!r} is not known; expected sync, local, "
                         f"threads or a Dask address such as tcp://host:8786.")


def run_tasks(fn: Callable[..., Any], jobs: Sequence[tuple], *, scheduler: str | None = None,
              workers: int | None = None, progress: bool = False,
              on_result: Callable[[int, Any], None], label: str = "working",
              skip: set[int] | frozenset[int] = frozenset(), client: Any = None,
              sizes: Sequence[float] | None = None) -> None:
    """Run ``fn(*jobs[i])`` for every i not in ``skip``; ``on_result(i, result)`` is called in
    this process as each finishes.

    Args:
        fn: A picklable top-level function.
        jobs: Argument tuples.
        scheduler: See the module docstring.
        workers: Local workers (``local``/``threads``).
        progress: Show a rich progress bar.
        on_result: Called with the job index and its result.
        label: Progress-bar label.
        skip: Jobs already done (resume).
        client: An existing Dask client (overrides ``scheduler``).
        sizes: Expected cost of each job: through Dask the largest are submitted first (and
            with higher priority), which shortens the tail when few workers share uneven
            jobs. Results do not depend on it.
    """
    todo = [i for i in range(len(jobs)) if i not in skip]
    if sizes is not None and (client is not None or scheduler not in (None, "sync")):
        todo.sort(key=lambda i: -sizes[i])          # through Dask: the largest jobs first
    with _progress(progress, label, len(jobs)) as bar:
        task = bar.add_task(label, total=len(jobs), completed=len(jobs) - len(todo)) \
            if bar is not None else None
        if client is None and scheduler in (None, "sync"):
            for i in todo:
                on_result(i, fn(*jobs[i]))
                if bar is not None:
                    bar.advance(task)
            return
        ctx = contextlib.nullcontext(client) if client is not None else \
            dask_client(scheduler, workers)
        with ctx as cl:
            from dask.distributed import as_completed

            futures = {cl.submit(fn, *jobs[i], pure=False, key=f"{label}-{i}-{id(jobs)}",
                                 priority=0 if sizes is None else len(todo) - rank): i
                       for rank, i in enumerate(todo)}
            for future in as_completed(futures):
                on_result(futures[future], future.result())
                if bar is not None:
                    bar.advance(task)
