"""Batch progress on stderr: a live bar in a terminal, one plain line per job otherwise (CI
logs, files, pipes)."""

from __future__ import annotations

import sys
import time
from typing import Any, TextIO

from .executor import Outcome

__all__ = ["BatchProgress"]


class BatchProgress:
    """A :data:`~physlayer_agent.batch.executor.Done` callback."""

    def __init__(self, stream: TextIO | None = None, enabled: bool = True, live: bool | None = None):
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.live = self.stream.isatty() if live is None else live
        self.t0 = time.perf_counter()
        self.failed = 0

    def __call__(self, done: int, total: int, outcome: Outcome) -> None:
        if not self.enabled:
            return
        rec: dict[str, Any] = outcome.value if outcome.ok and isinstance(outcome.value, dict) else {}
        status = rec.get("status", "ok" if outcome.ok else ("lost" if outcome.lost else "error"))
        self.failed += status != "ok"
        name = rec.get("id", f"#{outcome.index}")
        elapsed = time.perf_counter() - self.t0
        if self.live:
            width = 30
            fill = round(width * done / total)
            eta = elapsed / done * (total - done)
            print(f"\r[batch] [{'#' * fill}{'.' * (width - fill)}] {done}/{total} ({self.failed} not ok) "
                  f"{elapsed:.0f} s, ~{eta:.0f} s left  ", end="" if done < total else "\n",
                  file=self.stream, flush=True)
        else:
            secs = rec.get("seconds")
            took = f" in {secs:.1f} s" if isinstance(secs, float | int) else ""
            msg = rec.get("message") or outcome.error or ""
            tail = f": {' '.join(str(msg).split())[:160]}" if status != "ok" and msg else ""
            print(f"[batch] {done}/{total} {status} {name}{took}{tail}", file=self.stream, flush=True)
