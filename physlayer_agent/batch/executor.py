"""Run one function over many items on worker processes: a local pool or a Dask cluster.

The one entry point is :func:`run_jobs`; it knows nothing about photos or videos, so any
corpus runner (``physlayer batch``, ``physlayer eval``) can use it. ``fn`` must be a module-level
function (workers import it by name) and ``fn(item)`` must be safe to run twice: a job whose
worker dies is run again on another worker, up to ``max_attempts`` times in all.

>>> [o.value for o in run_jobs(abs, [-1, 2, -3], workers=1, local_processes=False)]
[1, 2, 3]
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

__all__ = ["Outcome", "run_jobs", "pin_threads", "default_workers", "Done", "THREAD_ENV"]

# Read by the BLAS builds numpy/OpenCV may link (OpenMP, OpenBLAS, MKL, Accelerate, numexpr)
# when they load: they must be set before numpy is imported in the worker.
THREAD_ENV = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "VECLIB_MAXIMUM_THREADS",
              "NUMEXPR_NUM_THREADS")
FFMPEG_THREADS_ENV = "PHYSLAYER_FFMPEG_THREADS"  # read by synthesis.encode: `ffmpeg -threads N`


@dataclass
class Outcome:
    """What became of one item: ``value`` when ``ok``, else ``error`` (``lost`` when its worker
    died on every attempt). ``attempts`` counts starts where the executor can see them (the
    local pool); on Dask the scheduler re-runs lost tasks itself and it is None."""

    index: int
    ok: bool
    value: Any = None
    error: str | None = None
    lost: bool = False
    attempts: int | None = 1


Done = Callable[[int, int, Outcome], None]  # (finished so far, total, the outcome just in)


def default_workers() -> int:
    """The cores this process may use (its CPU affinity where the OS tells)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - macOS, Windows
        return max(1, os.cpu_count() or 1)


def pin_threads(threads: int | None) -> dict[str, Any]:
    """Limit this process's worker threads: BLAS (environment, effective only before numpy
    loads), OpenCV (``cv2.setNumThreads``, effective at once) and ffmpeg (``-threads``).
    Returns what was set, for the job's record."""
    if not threads:
        return {"pinned": False}
    n = str(int(threads))
    for name in THREAD_ENV:
        os.environ[name] = n
    os.environ[FFMPEG_THREADS_ENV] = n
    info: dict[str, Any] = {"pinned": True, "threads": int(threads), "blas_before_numpy": "numpy" not in sys.modules}
    try:
        import cv2

        cv2.setNumThreads(int(threads))
        info["opencv_threads"] = cv2.getNumThreads()
    except ImportError:  # pragma: no cover - opencv is a dependency
        pass
    return info


def call(fn: Callable[..., Any], item: Any, threads: int | None, unpack: bool = False) -> Any:
    """What a worker runs for one item: ``fn(item)``, or ``fn(*item)`` with ``unpack``."""
    pin_threads(threads)
    return fn(*item) if unpack else fn(item)


def describe(exc: BaseException) -> str:
    return f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def run_jobs(
    fn: Callable[..., Any],
    items: Sequence[Any],
    *,
    unpack: bool = False,
    workers: int | None = None,
    scheduler: Any = None,
    threads_per_worker: int | None = None,
    progress: Done | None = None,
    max_attempts: int = 3,
    local_processes: bool = True,
) -> list[Outcome]:
    """``fn(item)`` for every item, in parallel; the outcomes come back in the items' order.

    - ``scheduler``: a Dask scheduler address (``tcp://HOST:PORT``), a ``distributed.Client``
      or a ``LocalCluster``; None runs a local process pool of ``workers`` (default: cores).
    - ``threads_per_worker``: pin each worker's OpenCV, BLAS and ffmpeg threads; None leaves
      the libraries' defaults.
    - An exception in ``fn`` fails that item only; a worker that dies has its items run again.
    - ``unpack=True`` calls ``fn(*item)``: items are argument tuples (``run_case(base, scene, ...)``).
    - ``local_processes=False`` runs the items in this process, one after another (tests,
      debugging, doctests).
    """
    if max_attempts < 1:
        raise ValueError(f"max_attempts={max_attempts}: allowed >= 1")
    items = list(items)
    if not items:
        return []
    if scheduler is not None:
        from .dask import run_dask

        return run_dask(fn, items, scheduler, threads_per_worker, progress, unpack)
    n = workers or default_workers()
    if not local_processes:
        return _run_here(fn, items, threads_per_worker, progress, unpack)
    from .local import run_local

    return run_local(fn, items, n, threads_per_worker, progress, max_attempts, unpack)


def _run_here(fn, items, threads, progress, unpack) -> list[Outcome]:
    out = []
    for i, item in enumerate(items):
        try:
            o = Outcome(i, True, call(fn, item, threads, unpack))
        except Exception as e:
            o = Outcome(i, False, error=describe(e))
        out.append(o)
        if progress:
            progress(len(out), len(items), o)
    return out
