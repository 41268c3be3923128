"""Which run folders to keep: list the runs under a folder and prune by count, bytes or age.

A run folder is a folder with a ``manifest.json`` (or one a killed run left with only its
lock). Pruning deletes the oldest runs first until every limit holds, and never touches a
run whose lock is held (one still being written). A run's history and per-turn files are
part of it: pruning keeps or deletes a run as a whole.
"""

from __future__ import annotations

import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from .rundir import LOCK, MANIFEST, RunDir

__all__ = ["Retention", "RunInfo", "list_runs", "prune"]


@dataclass(frozen=True)
class Retention:
    """Limits for a folder of runs; ``None`` means no limit of that kind."""

    max_runs: int | None = None
    max_bytes: int | None = None
    max_age_s: float | None = None

    def describe(self) -> str:
        bits = [f"at most {self.max_runs} runs" if self.max_runs is not None else "",
                f"at most {self.max_bytes} bytes" if self.max_bytes is not None else "",
                f"none older than {self.max_age_s / 3600:g} h" if self.max_age_s is not None else ""]
        return ", ".join(b for b in bits if b) or "keep everything"


@dataclass(frozen=True)
class RunInfo:
    id: str
    path: Path
    bytes: int
    modified: float
    status: str
    artifacts: int

    def to_dict(self) -> dict:
        when = time.strftime("%Y-%m-%dT%H:%M:%S", time.localtime(self.modified))
        return {"id": self.id, "path": str(self.path), "bytes": self.bytes, "status": self.status,
                "artifacts": self.artifacts, "modified": when}


def list_runs(folder: str | Path) -> list[RunInfo]:
    """The run folders directly under ``folder``, oldest first (symlinks are not followed)."""
    base = Path(folder)
    out: list[RunInfo] = []
    if not base.is_dir():
        return out
    for entry in sorted(base.iterdir()):
        if entry.is_symlink() or not entry.is_dir():
            continue
        if not ((entry / MANIFEST).exists() or (entry / LOCK).exists()):
            continue
        run = RunDir(entry, create=False)
        m = run.manifest()
        modified = max((p.stat().st_mtime for p in (entry / MANIFEST, entry / LOCK) if p.exists()), default=0.0)
        out.append(RunInfo(entry.name, entry, run.total_bytes(), modified, run.status(), len(m.get("artifacts", {}))))
    out.sort(key=lambda r: (r.modified, r.id))
    return out


def prune(folder: str | Path, policy: Retention, dry_run: bool = False, now: float | None = None,
          keep: set[str] | None = None) -> list[RunInfo]:
    """Delete the oldest runs until ``policy`` holds; returns what was (or would be) deleted."""
    now = time.time() if now is None else now
    runs = [r for r in list_runs(folder) if r.status != "running" and r.id not in (keep or set())]
    total = sum(r.bytes for r in list_runs(folder))
    count = len(list_runs(folder))
    doomed = []
    for r in runs:  # oldest first
        too_old = policy.max_age_s is not None and now - r.modified > policy.max_age_s
        too_many = policy.max_runs is not None and count > policy.max_runs
        too_big = policy.max_bytes is not None and total > policy.max_bytes
        if not (too_old or too_many or too_big):
            continue
        doomed.append(r)
        count -= 1
        total -= r.bytes
    if not dry_run:
        for r in doomed:
            shutil.rmtree(r.path, ignore_errors=True)
    return doomed
