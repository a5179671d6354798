"""Where a chapter's units run: a local process pool or Ray Core tasks.

A *unit* is one independent job ``fn(spec)`` with a picklable top-level ``fn`` and a picklable ``spec``
(see :func:`run_units_parallel`). An :class:`Executor` submits every
unit at once and yields a :class:`UnitOutcome` for each, in the order they finish; the caller decides in
which order to record them. A unit that raises gives an outcome with ``error`` set and does not stop the
others. When the caller stops iterating (``break``, an exception, ``KeyboardInterrupt``), units that have
not finished are cancelled before the exception goes on.

``make_executor()`` picks the backend from its arguments or from ``PRIORLIB_BACKEND`` (``local`` or
``ray``) and ``PRIORLIB_RAY_ADDRESS``. Ray is imported only by :class:`RayExecutor`, so priorlib imports
without it.
"""

from __future__ import annotations

import os
import pickle
import time
import traceback
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterable, Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from priorlib.numerics import PINNED
from priorlib.report.store import ExperimentRecord, ResultStore, unit_items, units_bar

BACKENDS = ("local", "ray")

RAY_VERSION = "2.61.0"  # the pin in environment.lock
"""The Ray release this module is tested with."""

FORWARDED_ENV_VARS = tuple(PINNED)   # the pinned numerical path (priorlib.numerics)
"""Variables (besides ``PRIORLIB_*``) a Ray worker gets from the driver, so it computes on the same numerical path."""


@dataclass(frozen=True)
class UnitOutcome:
    """What became of one unit."""

    key: str
    """The unit's key string."""
    result: Any
    """``fn(spec)``'s return value; None if it failed."""
    wall_s: float
    """Seconds ``fn(spec)`` ran in the worker (NaN when the worker did not report it, e.g. it died)."""
    error: BaseException | None
    """The exception ``fn(spec)`` raised (its remote traceback as ``__cause__``), or the backend's error
    when the unit could not run or return; None on success."""

    @property
    def ok(self) -> bool:
        return self.error is None


# ---------------------------------------------------------------------------------------------------
# the worker side: the same wrapper for both backends


class _RemoteTraceback(Exception):
    """The traceback text of an exception raised in a worker (like ``concurrent.futures``' own)."""

    def __init__(self, tb: str):
        super().__init__(tb)
        self.tb = tb

    def __str__(self) -> str:
        return self.tb


@dataclass(frozen=True)
class _Done:
    """What a worker sends back: fn(spec)'s result or exception, and how long it ran."""

    result: Any
    wall_s: float
    error: BaseException | None = None
    tb: str | None = None


def _timed_call(fn: Callable[[Any], Any], spec: Any) -> _Done:
    """Run ``fn(spec)`` in a worker and time it there. An ``Exception`` (or ``SystemExit``) from fn comes back
    as data, with its traceback as text, so both backends report it as the same exception class;
    ``KeyboardInterrupt`` (Ctrl-C, a cancel) propagates to the backend."""
    t0 = time.perf_counter()
    try:
        out = fn(spec)
    except (Exception, SystemExit) as e:  # noqa: BLE001 - reported to the driver as the unit's error
        wall = time.perf_counter() - t0
        return _Done(None, wall, _portable(e), "".join(traceback.format_exception(e)))
    return _Done(out, time.perf_counter() - t0)


class UnitError(RuntimeError):
    """Stands for an exception from a unit that would not survive pickling on its way to the driver."""


def _portable(e: BaseException) -> BaseException:
    """``e`` if it pickles and unpickles (a custom exception whose ``__init__`` does not match its ``args``
    does not, and would break the process pool on its way back), else a :class:`UnitError` with its text."""
    try:
        pickle.loads(pickle.dumps(e))
    except Exception:  # noqa: BLE001 - any failure means: send text instead
        return UnitError(f"{type(e).__module__}.{type(e).__qualname__}: {e}")
    return e


def _outcome(key: str, done: Any) -> UnitOutcome:
    if not isinstance(done, _Done):  # cannot happen unless the worker ran another wrapper
        return UnitOutcome(key, None, float("nan"), TypeError(f"unit {key!r}: unexpected worker reply {done!r}"))
    if done.error is not None:
        err = done.error
        if done.tb and err.__cause__ is None:
            err.__cause__ = _RemoteTraceback(done.tb)
        return UnitOutcome(key, None, done.wall_s, err)
    return UnitOutcome(key, done.result, done.wall_s, None)


def _failed(key: str, err: BaseException) -> UnitOutcome:
    return UnitOutcome(key, None, float("nan"), err)


# ---------------------------------------------------------------------------------------------------
# executors


class Executor(ABC):
    """Runs units and yields their outcomes as they finish."""

    name: str

    @abstractmethod
    def run(self, fn: Callable[[Any], Any], specs: Mapping[str, Any]) -> Iterator[UnitOutcome]:
        """Submit ``fn(spec)`` for every ``(key, spec)`` of ``specs``; yield each outcome as it finishes
        (completion order). A failing unit yields an outcome with ``error`` set and does not stop the
        others. If the consumer stops iterating or ``KeyboardInterrupt`` arrives, pending work is cancelled
        before the exception propagates. Use it as ``for o in ex.run(fn, specs): ...`` or wrap it in
        :func:`contextlib.closing` to cancel at a known point when leaving the loop early."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in vars(self).items() if not k.startswith('_'))})"


class LocalExecutor(Executor):
    """Units in ``workers`` processes of a :class:`~concurrent.futures.ProcessPoolExecutor` (spawn context,
    so workers start clean whatever the driver has imported or threaded)."""

    name = "local"

    def __init__(self, workers: int):
        if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
            raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
        self.workers = workers

    def run(self, fn: Callable[[Any], Any], specs: Mapping[str, Any]) -> Iterator[UnitOutcome]:
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed

        specs = dict(specs)
        if not specs:
            return
        pool = ProcessPoolExecutor(max_workers=min(self.workers, len(specs)), mp_context=mp.get_context("spawn"))
        finished = False
        try:
            futures = {pool.submit(_timed_call, fn, spec): key for key, spec in specs.items()}
            for fut in as_completed(futures):
                try:
                    reply = fut.result()
                except Exception as e:  # noqa: BLE001 - a spec or result that did not pickle, a dead worker
                    yield _failed(futures[fut], e)
                else:
                    yield _outcome(futures[fut], reply)
            finished = True
        finally:
            if finished:
                pool.shutdown(wait=True)
            else:
                _stop_pool(pool)


def _stop_pool(pool: Any) -> None:
    """Cancel what has not started and stop the running workers (``terminate_workers`` from Python 3.14)."""
    terminate = getattr(pool, "terminate_workers", None)
    if terminate is not None:
        terminate()
        return
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        if p.is_alive():
            p.terminate()
    for p in processes:
        p.join(timeout=5)
    pool.shutdown(wait=True)


def _forwarded_env() -> dict[str, str]:
    """The driver's variables a Ray worker must share: ``PRIORLIB_*`` and :data:`FORWARDED_ENV_VARS` that are set."""
    return {k: v for k, v in sorted(os.environ.items()) if k.startswith("PRIORLIB_") or k in FORWARDED_ENV_VARS}


def _import_ray() -> Any:
    try:
        import ray
    except ImportError as e:
        raise ImportError(f"the 'ray' backend needs Ray: pip install ray=={RAY_VERSION}") from e
    return ray


class RayExecutor(Executor):
    """Units as Ray Core tasks (``num_cpus=1`` each).

    ``address``: None attaches to the Ray instance Ray finds (``RAY_ADDRESS``, or a ``ray start`` on this
    machine) or else starts a local one with ``num_cpus`` CPUs (default: all); ``"auto"`` joins the cluster
    this machine is part of and fails if there is none; ``"ray://host:10001"`` connects through Ray Client
    (needs ``ray[client]`` on both ends). Ray is initialised on the
    first :meth:`run` only if ``ray.is_initialized()`` is False, so an instance the caller started is reused,
    and it stays up for later runs (Ray shuts it down at exit; :meth:`shutdown` does it earlier).

    Each task gets the driver's ``PRIORLIB_*`` and :data:`FORWARDED_ENV_VARS` through
    ``runtime_env={"env_vars": ...}``. Workers import ``fn`` by its module, so every node needs priorlib
    installed at the same commit (or a ``runtime_env`` that ships it).
    """

    name = "ray"

    def __init__(self, address: str | None = None, num_cpus: int | None = None):
        if num_cpus is not None and (isinstance(num_cpus, bool) or not isinstance(num_cpus, int) or num_cpus < 1):
            raise ValueError(f"num_cpus must be an integer >= 1, got {num_cpus!r}")
        self.address = address or None
        self.num_cpus = num_cpus
        self._ray = _import_ray()
        self._started = False
        self._remote: Any = None

    def _init(self) -> Any:
        ray = self._ray
        if not ray.is_initialized():
            kwargs = dict(address=self.address, ignore_reinit_error=True, include_dashboard=False, log_to_driver=False)
            if self.address is None and self.num_cpus is not None:
                try:  # num_cpus sizes a new local instance ...
                    ray.init(num_cpus=self.num_cpus, **kwargs)
                except ValueError as e:  # ... but address=None also attaches to one `ray start` left on this machine
                    if "existing cluster" not in str(e):
                        raise
                    ray.init(**kwargs)
            else:
                ray.init(**kwargs)
            self._started = True
        if self._remote is None:
            self._remote = ray.remote(num_cpus=1)(_timed_call)
        return ray

    def shutdown(self) -> None:
        """Shut Ray down if this executor started (or connected) it."""
        if self._started and self._ray.is_initialized():
            self._ray.shutdown()
        self._started = False
        self._remote = None

    def run(self, fn: Callable[[Any], Any], specs: Mapping[str, Any]) -> Iterator[UnitOutcome]:
        specs = dict(specs)
        if not specs:
            return
        ray = self._init()
        env = _forwarded_env()
        task = self._remote.options(runtime_env={"env_vars": env}) if env else self._remote
        fn_ref = ray.put(fn)  # once, not once per task
        pending: dict[Any, str] = {}
        finished = False
        try:
            for key, spec in specs.items():
                pending[task.remote(fn_ref, spec)] = key
            while pending:
                ready, _ = ray.wait(list(pending), num_returns=1)
                for ref in ready:
                    key = pending.pop(ref)
                    try:
                        reply = ray.get(ref)
                    except Exception as e:  # noqa: BLE001 - a worker that died, a reply that did not unpickle
                        yield _failed(key, _ray_cause(e))
                    else:
                        yield _outcome(key, reply)
            finished = True
        finally:
            if not finished:
                for ref in pending:
                    try:
                        ray.cancel(ref, force=True)
                    except Exception:  # noqa: BLE001, S110 - finished meanwhile, or the connection is gone
                        pass


def _ray_cause(e: BaseException) -> BaseException:
    """A ``RayTaskError`` stands for an exception in the task: report that exception (the Ray error, whose text
    has the remote traceback, as its ``__cause__``); other Ray errors (worker died, ...) as they are."""
    cause = getattr(e, "cause", None)
    if isinstance(cause, BaseException) and cause is not e:
        if cause.__cause__ is None:
            cause.__cause__ = e
        return cause
    return e


def default_workers() -> int:
    """Worker processes for a chapter's units: ``PRIORLIB_WORKERS`` if set, else the CPUs this process may use."""
    env = os.environ.get("PRIORLIB_WORKERS")
    if env is not None:
        if not env.isdigit() or int(env) < 1:
            raise ValueError(f"PRIORLIB_WORKERS must be an integer >= 1, got {env!r}")
        return int(env)
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # not on Linux
        return max(1, os.cpu_count() or 1)


def make_executor(backend: str | None = None, workers: int | None = None, address: str | None = None) -> Executor:
    """The executor for ``backend`` (None: ``PRIORLIB_BACKEND``, default ``"local"``).

    ``workers`` (None: :func:`default_workers`) is the pool size for ``local`` and the
    CPUs of a local Ray instance that ``ray`` starts itself; ``address`` (None: ``PRIORLIB_RAY_ADDRESS``;
    unset: a local instance) is where ``ray`` connects.
    """
    from_env = backend is None
    given = (os.environ.get("PRIORLIB_BACKEND") or "local") if from_env else backend
    backend = str(given).strip().lower()
    if backend not in BACKENDS:
        source = " (from PRIORLIB_BACKEND)" if from_env else ""
        raise ValueError(f"unknown backend {given!r}{source}; choose one of {', '.join(BACKENDS)}")
    if workers is None:
        workers = default_workers()
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"workers must be an integer >= 1, got {workers!r}")
    if backend == "local":
        return LocalExecutor(workers)
    if address is None:
        address = os.environ.get("PRIORLIB_RAY_ADDRESS") or None
    return RayExecutor(address=address, num_cpus=workers if address is None else None)


def run_units_parallel(store: ResultStore, record: ExperimentRecord, units: Mapping[Any, Any] | Iterable[Any],
                       fn: Any, workers: int | None = None, progress: Any = True, backend: str | None = None) -> None:
    """Like :meth:`ResultStore.run_units <priorlib.report.store.ResultStore.run_units>`, with ``fn`` (a picklable
    top-level function) run by an executor: ``backend`` ``"local"`` — ``workers`` processes here (None:
    :func:`default_workers`) — or ``"ray"`` — Ray Core tasks on a cluster; None: ``$PRIORLIB_BACKEND``, else local.

    Each unit is recorded as soon as it returns, so an interruption loses only the running ones; at the end
    (also after a failure or Ctrl-C) the file is rewritten with the units in the order given, so it does not
    depend on which worker or node finished first. A failing unit does not stop the others; the first failure
    is raised after them.
    """
    items = unit_items(units)
    workers = default_workers() if workers is None else workers
    if workers < 1:
        raise ValueError(f"workers must be >= 1, got {workers}")
    backend = backend or os.environ.get("PRIORLIB_BACKEND") or "local"
    todo = store.unfinished(record, items)
    if backend == "local" and (workers <= 1 or len(todo) <= 1):
        store.run_units(record, todo, fn, progress)
        record.reorder([k for k, _ in items])     # a resumed file may hold the units in another order
        return
    executor = make_executor(backend, workers=workers)
    failed: BaseException | None = None
    with units_bar(progress, len(items), record) as bar:
        bar.update(len(items) - len(todo))
        try:
            for out in executor.run(fn, todo):
                if out.error is not None:
                    failed = failed or out.error
                    continue
                metrics, curves = out.result
                record.add(out.key, metrics, curves, out.wall_s)
                bar.update(1)
        finally:
            record.reorder([k for k, _ in items])
    if failed is not None:
        raise failed
