"""The run folder: one folder per animation, every stage's artifacts plus a manifest.

``manifest.json`` is the single source of truth: it lists the result artifacts, which stage
wrote each, and whether a run is in progress. A run changes the folder only through a
transaction::

    with run.transaction("animate", wait=0) as tx:   # takes the folder's lock
        run.write_json("plan.json", plan, stage="plan")   # staged, not yet visible
        ...
    # committed: staged files swapped in with the new manifest; downstream artifacts that this
    # run made stale (an old trajectory after a new plan) are deleted and unlisted.

An exception inside the block (a refused input, a cancel) discards the staging area, so
the result artifacts are exactly as before; the refusal goes to ``history.jsonl``, an
append-only log that is not a result. A process killed mid-run leaves the previous complete
state plus a ``running`` mark in the manifest (``status() == "interrupted"``); the next run
recognises the dead holder's lock as stale, takes it over, finishes a half-done commit from
its journal and removes the debris.

Writes outside a transaction (tests, tools) are still atomic one by one.

>>> import tempfile
>>> run = RunDir(tempfile.mkdtemp())
>>> with run.transaction("doc"):
...     _ = run.write_text("hello.txt", "hi", stage="doc")
>>> run.manifest()["artifacts"]["hello.txt"]["stage"]
'doc'
"""

from __future__ import annotations

import contextlib
import json
import os
import re
import secrets
import shutil
import socket
import tempfile
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from .errors import InputFileError, UserError

__all__ = ["RunDir", "Transaction", "RunBusy", "atomic_path", "MANIFEST", "HISTORY", "LOCK", "STAGE_RANK",
           "max_run_bytes", "file_mode"]

MANIFEST = "manifest.json"
HISTORY = "history.jsonl"
LOCK = ".lock"
STAGING = ".staging"
M = TypeVar("M", bound=BaseModel)
_lock = threading.Lock()

# Upstream to downstream. A transaction that writes at rank r makes every artifact of a
# higher rank that it did not rewrite stale. Stages not listed (previews, uploads, tests)
# add files without invalidating anything.
STAGE_RANK = {"analyze": 1, "import-physgen": 1, "demo": 1, "layering": 1, "plan": 2, "simulate": 3, "render": 4,
              "animate": 5}
_MAX_RUN_BYTES_ENV = "PHYSLAYER_MAX_RUN_BYTES"
DEFAULT_MAX_RUN_BYTES = 1024 * 1024 * 1024  # 1 GiB: far above a normal run (~5-60 MB)
# A temp file of atomic_path or of an older version of it ('.video.ab12cd.mp4').
_DEBRIS = re.compile(r"^\.(tmp-.+|[A-Za-z0-9_-]+\.[A-Za-z0-9_]{6,}(\.[A-Za-z0-9]+)?|frames\..+|frames\.old-\d+)$")
_KEEP = {MANIFEST, HISTORY, LOCK}


def _read_umask() -> int:
    try:  # Linux exposes it without the os.umask set-and-restore race
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("Umask:"):
                return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    old = os.umask(0o022)
    os.umask(old)
    return old


def file_mode() -> int:
    """The mode a new file gets under the current umask (mkstemp makes 0600 whatever it is)."""
    return 0o666 & ~_read_umask()


def max_run_bytes() -> int:
    try:
        return int(os.environ.get(_MAX_RUN_BYTES_ENV, DEFAULT_MAX_RUN_BYTES))
    except ValueError:
        return DEFAULT_MAX_RUN_BYTES


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it over ``target`` on success.

    For writers that need a file name (ffmpeg, cv2.imwrite). On error the temp file is
    removed and ``target`` is untouched. The file gets the umask's mode, like ``open``.
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".tmp-{target.stem[:40]}.", suffix=target.suffix[:16] or ".tmp",
                               dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        if tmp_path.exists():
            os.chmod(tmp_path, file_mode())
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


def _now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def _rank(stage: str | None) -> int | None:
    return STAGE_RANK.get(stage or "")


class RunBusy(UserError):
    """Another run holds the folder's lock."""


@dataclass
class Transaction:
    """What one run has staged: files by relative path, the stages that wrote them."""

    id: str
    stage: str
    staging: Path
    entries: dict[str, dict[str, Any]] = field(default_factory=dict)
    bytes: int = 0

    @property
    def min_rank(self) -> int | None:
        ranks = [r for r in (_rank(e["stage"]) for e in self.entries.values()) if r is not None]
        return min(ranks) if ranks else None

    def stale(self, rel: str, entry: dict[str, Any]) -> bool:
        """Does committing this transaction make the committed artifact ``rel`` stale?"""
        if rel in self.entries:
            return False
        low, mine = self.min_rank, _rank(entry.get("stage"))
        if low is not None and mine is not None and mine > low:
            return True
        written = {e["stage"] for e in self.entries.values() if _rank(e["stage"]) is not None}
        return entry.get("stage") in written  # the stage's outputs are replaced as a whole


class RunDir:
    """A run folder. Paths given to methods are relative to it."""

    def __init__(self, path: str | Path, create: bool = True, max_bytes: int | None = None):
        self.path = Path(path)
        self.max_bytes = max_bytes if max_bytes is not None else max_run_bytes()
        self._tx: Transaction | None = None
        self._lock_fd: int | None = None
        self._lock_depth = 0
        self.created = not self.path.exists()  # a refused first run removes the folder again
        if self.path.exists() and not self.path.is_dir():
            raise InputFileError(self.path, "exists and is not a folder; choose another output folder")
        if create:
            try:
                self.path.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise InputFileError(self.path, f"cannot create the output folder ({e.strerror})") from None
            if not os.access(self.path, os.W_OK):
                raise InputFileError(self.path, "output folder is not writable")
        elif not self.path.is_dir():
            raise InputFileError(self.path, "no such run folder")

    def __repr__(self) -> str:
        return f"RunDir({str(self.path)!r})"

    @property
    def id(self) -> str:
        return self.path.name

    def file(self, rel: str | Path) -> Path:
        """Where ``rel`` is now: the staged copy inside a transaction that wrote it."""
        key = Path(rel).as_posix()
        if self._tx is not None and key in self._tx.entries:
            return self._tx.staging / key
        return self.path / rel

    def exists(self, rel: str | Path) -> bool:
        key = Path(rel).as_posix()
        if self._tx is not None:
            if key in self._tx.entries:
                return True
            entry = self.manifest().get("artifacts", {}).get(key)
            if entry is not None and self._tx.stale(key, entry):
                return False  # this run made it stale: it will be gone at commit
        return (self.path / rel).exists()

    # -- writing ------------------------------------------------------------------------
    def write_bytes(self, rel: str | Path, data: bytes, stage: str | None = None) -> Path:
        self._check_cap(rel, len(data))
        target = self._target(rel)
        try:
            with atomic_path(target) as tmp:
                tmp.write_bytes(data)
        except OSError as e:
            raise InputFileError(self.path / rel, f"cannot write ({e.strerror})") from None
        self._record(rel, stage, len(data))
        return target

    def write_text(self, rel: str | Path, text: str, stage: str | None = None) -> Path:
        return self.write_bytes(rel, text.encode("utf-8"), stage)

    def write_json(self, rel: str | Path, obj: Any, stage: str | None = None) -> Path:
        if isinstance(obj, BaseModel):
            text = obj.model_dump_json(indent=2)
        else:
            text = json.dumps(obj, indent=2, default=str)
        return self.write_text(rel, text + "\n", stage)

    def write_npy(self, rel: str | Path, array, stage: str | None = None) -> Path:
        import io

        import numpy as np

        buf = io.BytesIO()
        np.save(buf, array, allow_pickle=False)
        return self.write_bytes(rel, buf.getvalue(), stage)

    def write_image(self, rel: str | Path, image, stage: str | None = None) -> Path:
        """Write an image (RGB/RGBA/grey uint8 or uint16 array, RGB order) as PNG/JPEG."""
        from .imageio import encode_image

        return self.write_bytes(rel, encode_image(image, Path(rel).suffix or ".png", str(self.path / rel)), stage)

    @contextlib.contextmanager
    def writing(self, rel: str | Path, stage: str | None = None) -> Iterator[Path]:
        """A temp path for external writers (video encoders); renamed into place on success."""
        target = self._target(rel)
        with atomic_path(target) as tmp:
            yield tmp
        size = target.stat().st_size
        self._check_cap(rel, size)
        self._record(rel, stage, size)

    def _target(self, rel: str | Path) -> Path:
        if self._tx is not None:
            return self._tx.staging / rel
        return self.path / rel

    def _check_cap(self, rel: str | Path, size: int) -> None:
        cap = self.max_bytes
        arts = self.manifest().get("artifacts", {})
        key = Path(rel).as_posix()
        total = sum(int(a.get("bytes") or 0) for k, a in arts.items() if k != key)
        if self._tx is not None:
            total += sum(int(e["bytes"]) for k, e in self._tx.entries.items() if k != key)
        if total + size > cap:
            raise UserError(f"run folder {self.path}: writing {key} ({size} bytes) would bring it to "
                            f"{total + size} bytes, "
                            f"over the cap of {cap} bytes per run")

    # -- reading ------------------------------------------------------------------------
    def read_json(self, rel: str | Path) -> Any:
        from .schema.validate import load_json

        return load_json(self.file(rel))

    def read_model(self, rel: str | Path, model: type[M]) -> M:
        data = self.read_json(rel)
        try:
            return model.model_validate(data)
        except ValidationError as e:
            from .schema.validate import pydantic_problems

            probs = "; ".join(str(p) for p in pydantic_problems(e)[:5])
            raise InputFileError(self.path / rel, f"is not a valid {model.__name__}: {probs}") from None

    def manifest(self) -> dict[str, Any]:
        p = self.path / MANIFEST
        if not p.exists():
            return {"version": "2", "created": None, "artifacts": {}}
        try:
            data = json.loads(p.read_text())
        except (OSError, json.JSONDecodeError, UnicodeDecodeError):
            return {"version": "2", "created": None, "artifacts": {}}
        return data if isinstance(data, dict) and isinstance(data.get("artifacts"), dict) else \
            {"version": "2", "created": None, "artifacts": {}}

    def status(self) -> str:
        """``empty``, ``complete``, ``running`` (its holder is alive) or ``interrupted``."""
        m = self.manifest()
        if "running" in m or "commit" in m:
            return "running" if self.busy() else "interrupted"
        return "complete" if m.get("artifacts") else "empty"

    def total_bytes(self) -> int:
        total = 0
        for root, _, files in os.walk(self.path):
            for f in files:
                with contextlib.suppress(OSError):
                    total += os.lstat(os.path.join(root, f)).st_size
        return total

    # -- manifest -------------------------------------------------------------------------
    def _write_manifest(self, m: dict[str, Any]) -> None:
        data = (json.dumps(m, indent=2) + "\n").encode()
        with atomic_path(self.path / MANIFEST) as tmp:
            tmp.write_bytes(data)

    def _record(self, rel: str | Path, stage: str | None, size: int) -> None:
        rel = Path(rel).as_posix()
        if rel == MANIFEST:
            return
        entry = {"stage": stage, "bytes": size, "written": _now()}
        if self._tx is not None:
            self._tx.entries[rel] = entry
            return
        with _lock:
            m = self.manifest()
            m["created"] = m.get("created") or entry["written"]
            m["updated"] = entry["written"]
            m.setdefault("artifacts", {})[rel] = entry
            self._write_manifest(m)

    # -- history --------------------------------------------------------------------------
    def log(self, event: dict[str, Any]) -> None:
        """Append one event to ``history.jsonl`` (never rewritten; not a result artifact)."""
        line = json.dumps({"time": _now(), **event}, default=str, ensure_ascii=False)
        fd = os.open(self.path / HISTORY, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o666)
        try:
            os.write(fd, (line + "\n").encode("utf-8"))
        finally:
            os.close(fd)

    def history(self) -> list[dict[str, Any]]:
        p = self.path / HISTORY
        if not p.exists():
            return []
        out = []
        for line in p.read_text(encoding="utf-8", errors="replace").splitlines():
            with contextlib.suppress(json.JSONDecodeError):
                out.append(json.loads(line))
        return out

    # -- the lock -------------------------------------------------------------------------
    def holder(self) -> dict[str, Any] | None:
        """Who holds (or last held without releasing) the lock: host, pid, started, command."""
        try:
            text = (self.path / LOCK).read_text()
            return json.loads(text) if text.strip() else None
        except (OSError, json.JSONDecodeError, UnicodeDecodeError):
            return None

    def busy(self) -> bool:
        """Is the lock held by a live process (this one included)?"""
        if self._lock_fd is not None:
            return True
        import fcntl

        try:
            fd = os.open(self.path / LOCK, os.O_RDWR)
        except OSError:
            return False
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            fcntl.flock(fd, fcntl.LOCK_UN)
            return False
        except OSError:
            return True
        finally:
            os.close(fd)

    @contextlib.contextmanager
    def lock(self, wait: float | None = 0, command: str = "") -> Iterator[dict[str, Any]]:
        """Hold the folder's lock. ``wait``: seconds to wait for a busy folder (None: forever).

        The kernel releases the lock when its holder dies (``kill -9`` included), so a lock
        file whose holder is gone is stale by construction: the next run takes it over and
        cleans up after the dead one. The file records host, pid and start time for the
        message a refused run prints.
        """
        if self._lock_fd is not None:  # re-entrant within one RunDir
            self._lock_depth += 1
            try:
                yield self.holder() or {}
            finally:
                self._lock_depth -= 1
            return
        fd = self._acquire(wait)
        previous = self.holder()
        me = {"host": socket.gethostname(), "pid": os.getpid(), "started": _now(), "command": command}
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps(me).encode(), 0)
        self._lock_fd, self._lock_depth = fd, 1
        try:
            self._recover(previous)
            yield me
        finally:
            import fcntl

            self._lock_fd = None
            with contextlib.suppress(OSError):
                os.ftruncate(fd, 0)  # released cleanly: a waiter that got this inode sees no dead holder
                (self.path / LOCK).unlink()  # while still held; a waiter re-checks the inode it locked
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)

    def _acquire(self, wait: float | None) -> int:
        import fcntl

        path = self.path / LOCK
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
        deadline = None if wait is None else time.monotonic() + max(0.0, wait)
        while True:
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
                try:
                    same = os.fstat(fd).st_ino == os.stat(path).st_ino
                except FileNotFoundError:
                    same = False
                if same:
                    return fd
                # The holder removed the file as it let go: lock the file that is there now.
                os.close(fd)
                fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o666)
                continue
            except OSError:
                if deadline is not None and time.monotonic() >= deadline:
                    os.close(fd)
                    h = self.holder() or {}
                    who = (f"host {h.get('host')} pid {h.get('pid')} since {h.get('started')} "
                           f"({h.get('command') or 'physlayer'})") if h else "another process"
                    raise RunBusy(f"run folder {self.path} is busy: held by {who}; wait for it to finish "
                                  "or ask to wait (--wait SECONDS), or choose another folder") from None
                time.sleep(0.05)

    def _recover(self, previous: dict[str, Any] | None) -> None:
        """With the lock held: finish a journaled commit, note an interrupted run, clean debris."""
        m = self.manifest()
        if "commit" in m:
            self._apply_commit(m["commit"])
            m = self.manifest()
        if "running" in m or previous:
            info = m.pop("running", None) or previous
            if (self.path / MANIFEST).exists():
                self._write_manifest(m)
            self.log({"event": "interrupted", "holder": info,
                      "note": "the run holding this folder died; its staged files were discarded"})
        self.clean_debris()

    def clean_debris(self) -> list[str]:
        """Remove staging areas and temp files a killed run left (call with the lock held)."""
        removed = []
        staging = self.path / STAGING
        if staging.exists():
            shutil.rmtree(staging, ignore_errors=True)
            removed.append(STAGING)
        for root, dirs, files in os.walk(self.path):
            dirs[:] = [d for d in dirs if d != "history"]
            for name in [*files, *dirs]:
                if name in _KEEP or not _DEBRIS.match(name):
                    continue
                p = Path(root) / name
                if p.is_dir():
                    shutil.rmtree(p, ignore_errors=True)
                else:
                    with contextlib.suppress(OSError):
                        p.unlink()
                removed.append(p.relative_to(self.path).as_posix())
        return removed

    # -- transactions ---------------------------------------------------------------------
    @contextlib.contextmanager
    def transaction(self, stage: str, wait: float | None = 0, command: str = "") -> Iterator[Transaction]:
        """Lock the folder, stage every write, and swap them in with the manifest on success.

        Nested calls join the open transaction. On an exception nothing of the results
        changes; a :class:`UserError` is logged to the history as a refused run.
        """
        if self._tx is not None:
            yield self._tx
            return
        with self.lock(wait, command or stage):
            tx_id = f"{time.strftime('%Y%m%d-%H%M%S')}-{secrets.token_hex(3)}"
            tx = Transaction(id=tx_id, stage=stage, staging=self.path / STAGING / tx_id)
            tx.staging.mkdir(parents=True, exist_ok=True)
            m = self.manifest()
            m["running"] = {**(self.holder() or {}), "stage": stage, "tx": tx.id}
            self._write_manifest(m)
            self._tx = tx
            try:
                yield tx
            except BaseException as e:
                self._tx = None
                self._rollback(tx, e)
                raise
            self._tx = None
            self._commit(tx)

    def _rollback(self, tx: Transaction, error: BaseException) -> None:
        kept = None
        transcript = tx.staging / "transcript.jsonl"
        if isinstance(error, UserError) and transcript.exists():  # a declined turn's conversation is kept
            dest = self.path / "history" / f"{tx.id}-transcript.jsonl"
            dest.parent.mkdir(exist_ok=True)
            os.replace(transcript, dest)
            kept = dest.relative_to(self.path).as_posix()
        shutil.rmtree(tx.staging, ignore_errors=True)
        with contextlib.suppress(OSError):
            (self.path / STAGING).rmdir()
        m = self.manifest()
        if self.created and not m.get("artifacts") and kept is None:
            shutil.rmtree(self.path, ignore_errors=True)  # it did not exist before this run: leave nothing
            return
        m.pop("running", None)
        self._write_manifest(m)
        status = "refused" if isinstance(error, UserError) else ("cancelled" if not isinstance(error, Exception) or
                                                                  type(error).__name__ == "Cancelled" else "failed")
        msg = str(error)
        self.log({"event": status, "stage": tx.stage, "tx": tx.id,
                  "message": msg if len(msg) <= 500 else msg[:500] + f"... ({len(msg)} chars)",
                  "transcript": kept})

    def _commit(self, tx: Transaction) -> None:
        m = self.manifest()
        arts = dict(m.get("artifacts", {}))
        removes = [rel for rel, e in arts.items() if tx.stale(rel, e)]
        for rel in removes:
            del arts[rel]
        arts.update(tx.entries)
        final = {"version": "2", "created": m.get("created") or _now(), "updated": _now(), "tx": tx.id,
                 "artifacts": dict(sorted(arts.items()))}
        journal = {"staging": tx.staging.relative_to(self.path).as_posix(), "moves": sorted(tx.entries),
                   "removes": removes, "final": final}
        m["commit"] = journal  # written first: a kill from here on is finished by the next run
        self._write_manifest(m)
        self._apply_commit(journal)
        self.log({"event": "committed", "stage": tx.stage, "tx": tx.id, "wrote": sorted(tx.entries),
                  "removed": removes})

    def _apply_commit(self, journal: dict[str, Any]) -> None:
        staging = self.path / journal["staging"]
        for rel in journal["moves"]:
            src, dst = staging / rel, self.path / rel
            if src.exists():
                dst.parent.mkdir(parents=True, exist_ok=True)
                os.replace(src, dst)
        for rel in journal["removes"]:
            with contextlib.suppress(FileNotFoundError, IsADirectoryError):
                (self.path / rel).unlink()
        self._write_manifest(journal["final"])
        shutil.rmtree(staging, ignore_errors=True)
        with contextlib.suppress(OSError):
            (self.path / STAGING).rmdir()  # only when no other staging area is in it
