"""Run independent tasks in parallel and stream their messages to the parent as they come.

:func:`run_tasks` calls ``func(*args)`` for each task: in this process (one worker), in
a local process pool (:class:`concurrent.futures.ProcessPoolExecutor`, its workers forked
from a forkserver that has imported the solver once), or on dask.distributed (a
``LocalCluster`` or a running scheduler; the optional ``dask`` extra).  Inside a task
:func:`emit` sends a message to the parent, where ``on_message`` receives it at once, in
the parent's main thread: the sweep runner writes each point to its database that way,
so only the parent ever writes.  As with any multiprocessing, a script that runs a pool
must guard its top level with ``if __name__ == "__main__":``.

Every task runs with one BLAS thread (threadpoolctl), so results do not depend on the
number of workers, and inside the parent's time budget when it has one
(:mod:`vesfem.core.budget`).  Pool workers exit when the parent dies, and are killed
when the parent stops early (an error, a budget, Ctrl-C).  The module imports only the
standard library at import time; :mod:`vesfem.phases.fixed_volume.numeric` uses it too.
"""
from __future__ import annotations

import contextlib
import os
import queue as queue_module
import threading
import time
import uuid
from collections.abc import Callable, Sequence

__all__ = ["emit", "run_tasks", "default_workers"]

_SINK: Callable | None = None      # in a task: where emit() sends (kind, index, payload)
_INDEX: int | None = None


def default_workers() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def emit(message) -> None:
    """Send ``message`` to the parent's ``on_message`` (dropped outside a task).  With
    dask it must be msgpack-encodable (numbers, strings, bytes, lists, dicts)."""
    if _SINK is not None:
        _SINK(("msg", _INDEX, message))


@contextlib.contextmanager
def _task_context(index: int, sink, deadline: tuple[float, float] | None):
    global _SINK, _INDEX
    from threadpoolctl import threadpool_limits

    from vesfem.core.budget import BudgetExceeded, time_budget

    saved = _SINK, _INDEX
    _SINK, _INDEX = sink, index
    try:
        left = None if deadline is None else deadline[0] - time.time()
        if left is not None and left <= 0.0:
            raise BudgetExceeded(f"time budget of {deadline[1]:g} s exceeded before the "
                                 "task started")
        try:
            with threadpool_limits(1), time_budget(left):
                yield
        except BudgetExceeded as e:   # the worker's budget is what was left of the parent's
            if left is None:
                raise
            raise BudgetExceeded(str(e).replace(f"time budget of {left:g} s exceeded",
                                                f"time budget of {deadline[1]:g} s exceeded",
                                                1)) from None
    finally:
        sink(("end", index, None))
        _SINK, _INDEX = saved


def _call(func, index, args, deadline):
    """A pool task: ``func(*args)`` with emit() going to the pool's queue."""
    with _task_context(index, _POOL_QUEUE.put, deadline):
        return func(*args)


def _call_dask(func, index, args, deadline, queue_name):
    from distributed import Queue

    q = Queue(queue_name)
    with _task_context(index, lambda item: q.put(list(item)), deadline):
        return func(*args)


_POOL_QUEUE = None


def _preload(modules) -> None:
    import importlib

    for name in modules:
        importlib.import_module(name)


def _init_pool_worker(q, parent_pid: int, preload=()) -> None:
    """Pool initializer: the message queue, exit when the parent is gone, and import
    ``preload`` (while the parent is still submitting)."""
    global _POOL_QUEUE
    _POOL_QUEUE = q
    ppid = os.getppid()

    def watch():
        while True:
            time.sleep(0.25)
            if os.getppid() != ppid:
                os._exit(1)
            try:
                os.kill(parent_pid, 0)
            except ProcessLookupError:
                os._exit(1)
            except PermissionError:  # pragma: no cover - pid reused by another user
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="vesfem-parent-watch").start()
    _preload(preload)


def _deadline() -> tuple[float, float] | None:
    """(the wall-clock deadline of the current budget, its whole length), None without one."""
    from vesfem.core.budget import budget_seconds, remaining

    left = remaining()
    return None if left is None else (time.time() + left, budget_seconds())


def run_tasks(func: Callable, tasks: Sequence[tuple], *, workers: int | None = None,
              dask: bool = False, scheduler: str | None = None,
              on_message: Callable | None = None, preload: Sequence[str] = (),
              on_result: Callable | None = None) -> list:
    """``[func(*args) for args in tasks]``, the tasks run in parallel.

    ``workers``: processes (default :func:`default_workers`; at most one per task; 1
    runs in this process unless dask is asked for).  ``dask``: start a dask
    ``LocalCluster`` of ``workers`` processes; ``scheduler``: use the dask cluster at
    that address.  ``func`` must be importable by the workers; ``preload`` names
    modules each worker imports as it starts.  ``on_result(i, result)`` is called here
    as each task finishes (to save it at once).  A task that raises stops the others and
    its exception is raised here.
    """
    tasks = [tuple(t) for t in tasks]
    on_message = on_message or (lambda message: None)
    on_result = on_result or (lambda i, result: None)
    if not tasks:
        return []
    deadline = _deadline()
    if dask or scheduler:
        return _run_dask(func, tasks, workers, scheduler, on_message, deadline, preload,
                         on_result)
    n = min(len(tasks), workers or default_workers())
    if n <= 1:
        return _run_here(func, tasks, on_message, deadline, on_result)
    return _run_pool(func, tasks, n, on_message, deadline, preload, on_result)


def _run_here(func, tasks, on_message, deadline, on_result):
    def sink(item):
        if item[0] == "msg":
            on_message(item[2])

    out = []
    for i, args in enumerate(tasks):
        with _task_context(i, sink, deadline):
            out.append(func(*args))
        on_result(i, out[-1])
    return out


def _drain(get, futures, on_message, failed, on_result) -> list:
    """Receive messages until every task has sent its end; ``get()`` returns a list of
    items (empty after a short wait), ``failed()`` the exception of a lost worker."""
    results, open_ = [None] * len(futures), set(range(len(futures)))
    while open_:
        items = get()
        if not items:
            exc = failed()
            if exc is not None:
                raise exc
            continue
        for kind, i, payload in items:
            if kind == "msg":
                on_message(payload)
            elif i in open_:
                open_.discard(i)
                results[i] = futures[i].result()
                on_result(i, results[i])
    return results


def _context(preload):
    """The forkserver context where there is one (its server imports ``preload`` once,
    so workers start with them, in this process and in later pools), else spawn."""
    import multiprocessing

    if "forkserver" not in multiprocessing.get_all_start_methods():  # pragma: no cover
        return multiprocessing.get_context("spawn")
    ctx = multiprocessing.get_context("forkserver")
    ctx.set_forkserver_preload(["vesfem.sweeps.pool", *preload])   # before its first start
    return ctx


def _run_pool(func, tasks, n, on_message, deadline, preload, on_result):
    from concurrent.futures import ProcessPoolExecutor
    from concurrent.futures.process import BrokenProcessPool

    ctx = _context(preload)
    q = ctx.Queue()
    ex = ProcessPoolExecutor(n, mp_context=ctx, initializer=_init_pool_worker,
                             initargs=(q, os.getpid(), tuple(preload)))
    ok = False
    try:
        futures = [ex.submit(_call, func, i, args, deadline) for i, args in enumerate(tasks)]

        def get():
            try:
                items = [q.get(timeout=0.2)]
            except queue_module.Empty:
                return []
            with contextlib.suppress(queue_module.Empty):
                while len(items) < 1000:
                    items.append(q.get_nowait())
            return items

        def failed():
            for f in futures:
                if f.done() and isinstance(f.exception(), BrokenProcessPool):
                    return f.exception()
            return None

        results = _drain(get, futures, on_message, failed, on_result)
        ok = True
        return results
    finally:
        if not ok:
            _kill(ex)
        ex.shutdown(wait=ok, cancel_futures=not ok)
        q.close()
        q.join_thread()


def _kill(ex) -> None:
    """Stop a pool's workers now (concurrent.futures has no public way before 3.14)."""
    kill = getattr(ex, "kill_workers", None)
    if kill is not None:  # pragma: no cover - Python >= 3.14
        kill()
        return
    for p in list((getattr(ex, "_processes", None) or {}).values()):
        with contextlib.suppress(Exception):
            p.kill()


def _run_dask(func, tasks, workers, scheduler, on_message, deadline, preload, on_result):
    try:
        from distributed import Client, LocalCluster, Queue
    except ImportError:
        from vesfem.core.errors import ParameterError

        raise ParameterError("dask is not installed: pip install 'vesfem[dask]' "
                             "(or leave out --dask/--scheduler)") from None
    import logging

    cluster = None
    if scheduler:
        try:
            client = Client(scheduler, timeout=10)
        except (OSError, TimeoutError, ValueError) as e:
            from vesfem.core.errors import ParameterError

            raise ParameterError(f"scheduler {scheduler!r}: cannot connect "
                                 f"({type(e).__name__}: {e})") from None
    else:
        cluster = LocalCluster(n_workers=min(len(tasks), workers or default_workers()),
                               threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=logging.ERROR)
        client = Client(cluster)
    ok = False
    try:
        if preload:
            client.run(_preload, tuple(preload))
        q = Queue(f"vesfem-{uuid.uuid4().hex}", client=client)
        token = uuid.uuid4().hex[:12]
        futures = [client.submit(_call_dask, func, i, args, deadline, q.name, pure=False,
                                 key=f"vesfem-task-{token}-{i}")
                   for i, args in enumerate(tasks)]

        def get():
            items = q.get(batch=True)
            if not items:
                time.sleep(0.05)
            return [tuple(item) for item in items]

        def failed():
            for f in futures:
                if f.status == "error":
                    return f.exception()
            return None

        results = _drain(get, futures, on_message, failed, on_result)
        ok = True
        return results
    finally:
        if not ok:
            with contextlib.suppress(Exception):
                client.cancel(futures)
        client.close()
        if cluster is not None:
            cluster.close()
