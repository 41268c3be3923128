"""Running a stage function off the event loop, with progress and cancellation.

Stage functions are synchronous (numpy, OpenCV, pymunk) and take a ``progress(stage,
fraction, message)`` callback. They run in a worker thread so the server keeps answering;
their progress is forwarded to the client as MCP progress notifications; and a cancelled
request sets a flag that makes the *next* progress call raise, so the stage unwinds
(its writes are atomic, so nothing is left half-written) instead of running to the end.
"""

from __future__ import annotations

import functools
import threading
import time
from collections.abc import Callable
from typing import Any

__all__ = ["Cancelled", "Span", "run_stage", "report", "log_notes"]


class Cancelled(Exception):
    """Raised inside a worker thread whose request was cancelled."""


class Span:
    """Maps a stage's 0..1 onto a slice [lo, hi] of the tool's overall progress."""

    def __init__(self, lo: float = 0.0, hi: float = 1.0):
        self.lo, self.hi = lo, hi

    def at(self, fraction: float) -> float:
        f = min(max(float(fraction), 0.0), 1.0) if fraction == fraction else 0.0
        return self.lo + (self.hi - self.lo) * f


def _client_log(ctx: Any) -> Any:
    """The server's ClientLog from the lifespan state (None outside a request)."""
    try:
        return getattr(ctx.request_context.lifespan_context, "client_log", None)
    except (AttributeError, ValueError):
        return None


async def report(ctx: Any, fraction: float, message: str, level: str | None = None) -> None:
    """Progress to the client, and the same message as a log entry (a stage's first and
    last at ``info``, the steps between at ``debug``)."""
    if ctx is None:
        return
    try:
        await ctx.report_progress(round(100 * fraction, 1), 100.0, message)
    except Exception:  # a client that went away must not fail the work
        pass
    client_log = _client_log(ctx)
    if client_log is not None:
        await client_log.send(ctx, level or ("info" if fraction in (0.0, 1.0) else "debug"), message)


async def log_notes(ctx: Any, result: Any) -> None:
    """What a stage's result says a user should know, as log messages at their level."""
    client_log = _client_log(ctx)
    if client_log is None:
        return
    from .logs import stage_notes

    for level, message in stage_notes(result):
        await client_log.send(ctx, level, message)


async def run_stage(ctx: Any, limiter: Any, fn: Callable[..., Any], *args: Any, span: Span | None = None,
                    progress_kw: str | None = "progress", **kwargs: Any) -> Any:
    """``fn(*args, progress=..., **kwargs)`` in a worker thread; returns its result."""
    import anyio
    import anyio.from_thread
    import anyio.to_thread

    span = span or Span()
    cancelled = threading.Event()
    last = [0.0]

    def progress(stage: str, fraction: float, message: str = "") -> None:
        if cancelled.is_set():
            raise Cancelled(f"{stage}: cancelled by the client")
        now = time.monotonic()
        if fraction < 1.0 and now - last[0] < 0.1:  # at most ~10 notifications a second
            return
        last[0] = now
        level = "info" if fraction <= 0.0 or fraction >= 1.0 else "debug"
        try:
            anyio.from_thread.run(report, ctx, span.at(fraction), f"{stage}: {message}" if message else stage, level)
        except Exception:
            pass

    call = functools.partial(fn, *args, **({progress_kw: progress} if progress_kw else {}), **kwargs)

    def guarded() -> Any:
        if cancelled.is_set():
            raise Cancelled("cancelled before it started")
        return call()

    try:
        # abandon_on_cancel: the request returns at once on cancel; the flag stops the thread.
        result = await anyio.to_thread.run_sync(guarded, abandon_on_cancel=True, limiter=limiter)
    except anyio.get_cancelled_exc_class():
        cancelled.set()
        raise
    await log_notes(ctx, result)
    return result
