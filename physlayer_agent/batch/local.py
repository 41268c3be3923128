"""The local executor: a pool of worker processes on this machine, N = cores by default.

Processes, not threads: the pipeline is Python and numpy, and one process per core is what
scales. Workers are *spawned* (not forked), so each starts clean -- no inherited OpenCV or
BLAS thread pools -- and the thread limits are in its environment before numpy loads.

A worker that dies (killed, out of memory, a crash in native code) breaks the whole pool in
``concurrent.futures``; then the jobs that were running are started again on a fresh pool.
At most ``workers`` jobs are handed out at a time, so "were running" is exact.
"""

from __future__ import annotations

import multiprocessing
from collections import deque
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from .executor import Done, Outcome, call, describe, pin_threads

__all__ = ["run_local"]


def _init_worker(threads: int | None) -> None:
    pin_threads(threads)


class _Pool:
    """The jobs, their attempts and their outcomes across the pools one batch may need."""

    def __init__(self, fn, items, workers, threads, progress, max_attempts, unpack):
        self.fn, self.items, self.workers, self.threads, self.unpack = fn, items, workers, threads, unpack
        self.progress, self.max_attempts = progress, max_attempts
        self.pending: deque[int] = deque(range(len(items)))
        self.attempts = [0] * len(items)
        self.outcomes: dict[int, Outcome] = {}

    def finish(self, o: Outcome) -> None:
        self.outcomes[o.index] = o
        if self.progress:
            self.progress(len(self.outcomes), len(self.items), o)

    def lost(self, i: int, why: str) -> None:
        """Its worker died while it ran: again, or given up after max_attempts starts."""
        if self.attempts[i] < self.max_attempts:
            self.pending.appendleft(i)
        else:
            self.finish(Outcome(i, False, error=f"worker lost {self.attempts[i]} times ({why})", lost=True,
                                attempts=self.attempts[i]))

    def run_one_pool(self) -> None:
        ctx = multiprocessing.get_context("spawn")
        inflight: dict[Future, int] = {}
        pool = ProcessPoolExecutor(self.workers, mp_context=ctx, initializer=_init_worker, initargs=(self.threads,))
        try:
            broken = False
            while (self.pending or inflight) and not broken:
                broken = self._submit(pool, inflight)
                if inflight:
                    done, _ = wait(inflight, return_when=FIRST_COMPLETED)
                    broken = self._collect(done, inflight) or broken
            for i in sorted(inflight.values(), reverse=True):  # the pool broke: these ran on it
                self.lost(i, "the pool broke")
        finally:
            pool.shutdown(wait=True, cancel_futures=True)

    def _submit(self, pool: ProcessPoolExecutor, inflight: dict[Future, int]) -> bool:
        while self.pending and len(inflight) < self.workers:
            i = self.pending.popleft()
            try:
                future = pool.submit(call, self.fn, self.items[i], self.threads, self.unpack)
            except BrokenProcessPool:
                self.pending.appendleft(i)
                return True
            self.attempts[i] += 1
            inflight[future] = i
        return False

    def _collect(self, done, inflight: dict[Future, int]) -> bool:
        broken = False
        for future in done:
            i = inflight.pop(future)
            try:
                self.finish(Outcome(i, True, future.result(), attempts=self.attempts[i]))
            except BrokenProcessPool as e:
                broken = True
                self.lost(i, describe(e))
            except Exception as e:
                self.finish(Outcome(i, False, error=describe(e), attempts=self.attempts[i]))
        return broken


def run_local(fn: Callable[..., Any], items: list[Any], workers: int, threads: int | None,
              progress: Done | None, max_attempts: int, unpack: bool = False) -> list[Outcome]:
    state = _Pool(fn, items, min(workers, len(items)), threads, progress, max_attempts, unpack)
    while state.pending:
        state.run_one_pool()
    return [state.outcomes[i] for i in range(len(items))]
