"""The run registry: run ids a client passes between tools -> run folders under one root.

Tools hand each other run ids, never arrays; the id is the folder's name under the runs
root. Ids are checked against a strict pattern before they touch the file system, and an
artifact path inside a run must stay inside that run folder (no ``..``, no symlink out).
"""

from __future__ import annotations

import os
import re
import secrets
import time
from pathlib import Path, PurePosixPath

from ..errors import UserError
from ..retention import Retention, prune
from ..rundir import RunDir

__all__ = ["RunRegistry", "RUN_ID_PATTERN"]

RUN_ID_PATTERN = r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,63}$"
_RUN_ID = re.compile(RUN_ID_PATTERN)
_ARTIFACT = re.compile(r"^[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)*$")


class RunRegistry:
    """Creates and finds run folders under ``root``."""

    def __init__(self, root: str | Path, retention: Retention | None = None, max_run_bytes: int | None = None):
        self.root = Path(root).expanduser().resolve()
        self.root.mkdir(parents=True, exist_ok=True)
        self.retention = retention or Retention()
        self.max_run_bytes = max_run_bytes

    def new(self, prefix: str = "run") -> RunDir:
        # Retention first: the disk never holds more than the policy plus the runs in progress.
        prune(self.root, self.retention)
        # Sortable by time, unguessable enough that two clients never collide.
        stamp = time.strftime("%Y%m%d-%H%M%S")
        run_id = f"{prefix}-{stamp}-{secrets.token_hex(3)}"
        return RunDir(self.root / run_id, max_bytes=self.max_run_bytes)

    def get(self, run_id: str) -> RunDir:
        if not isinstance(run_id, str) or not _RUN_ID.match(run_id) or run_id in (".", ".."):
            raise UserError(f"run_id {run_id!r} is not a run id; ids look like 'run-20261213-120000-a1b2c3' "
                            "(letters, digits, '_', '.', '-'); call analyze_scene to make one")
        path = self.root / run_id
        if path.is_symlink() or (path.exists() and path.resolve().parent != self.root):
            # A link would let reads and writes escape the runs folder.
            raise UserError(f"run_id {run_id!r}: not a run folder of this server (a symbolic link is not accepted); "
                            "call analyze_scene to make a run")
        if not path.is_dir():
            known = self.ids()[-5:]
            hint = f"; recent runs: {', '.join(known)}" if known else "; call analyze_scene first to create one"
            raise UserError(f"run_id {run_id!r}: no such run on this server{hint}")
        return RunDir(path, create=False, max_bytes=self.max_run_bytes)

    def ids(self) -> list[str]:
        """Run ids, oldest first."""
        try:
            entries = [e for e in os.scandir(self.root)
                       if e.is_dir(follow_symlinks=False) and _RUN_ID.match(e.name)]
        except OSError:
            return []
        entries.sort(key=lambda e: (e.stat().st_mtime, e.name))
        return [e.name for e in entries]

    def artifact(self, run_id: str, rel: str, must_exist: bool = True) -> Path:
        """The file ``rel`` inside run ``run_id``, confined to that run folder."""
        run = self.get(run_id)
        if not isinstance(rel, str) or not _ARTIFACT.match(rel) or ".." in PurePosixPath(rel).parts:
            raise UserError(f"artifact {rel!r}: expected a relative path inside the run like 'scene.json' or 'masks/cup.png'")
        real = (run.path / rel).resolve()
        base = run.path.resolve()
        if base not in real.parents or base.parent != self.root:
            raise UserError(f"artifact {rel!r} leaves run {run_id!r}")
        if must_exist and not real.is_file():
            have = sorted(run.manifest().get("artifacts", {}))[:20]
            raise UserError(f"run {run_id!r} has no artifact {rel!r}; it has: {', '.join(have) or 'nothing yet'}")
        return real
