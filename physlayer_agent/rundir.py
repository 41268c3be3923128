"""The run folder: one folder per animation, every stage's artifacts plus a manifest.

Every write is atomic -- the bytes go to a temporary file in the same folder and are then
renamed over the target -- so a crash or a bad input never leaves a half-written artifact in
place of a good one. ``manifest.json`` lists what each stage wrote.

>>> import tempfile
>>> run = RunDir(tempfile.mkdtemp())
>>> _ = run.write_text("hello.txt", "hi", stage="doc")
>>> run.manifest()["artifacts"]["hello.txt"]["stage"]
'doc'
"""

from __future__ import annotations

import contextlib
import json
import os
import tempfile
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from .errors import InputFileError, UserError

__all__ = ["RunDir", "atomic_path", "MANIFEST"]

MANIFEST = "manifest.json"
M = TypeVar("M", bound=BaseModel)
_lock = threading.Lock()


@contextlib.contextmanager
def atomic_path(target: str | Path) -> Iterator[Path]:
    """Yield a temporary path beside ``target``; rename it over ``target`` on success.

    For writers that need a file name (ffmpeg, cv2.imwrite). On error the temp file is
    removed and ``target`` is untouched.
    """
    target = Path(target)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.stem}.", suffix=target.suffix or ".tmp", dir=target.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.replace(tmp_path, target)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp_path.unlink()
        raise


class RunDir:
    """A run folder. Paths given to methods are relative to it."""

    def __init__(self, path: str | Path, create: bool = True):
        self.path = Path(path)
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
        return self.path / rel

    def exists(self, rel: str | Path) -> bool:
        return (self.path / rel).exists()

    # -- writing ------------------------------------------------------------------------
    def write_bytes(self, rel: str | Path, data: bytes, stage: str | None = None) -> Path:
        target = self.path / rel
        try:
            with atomic_path(target) as tmp:
                tmp.write_bytes(data)
        except OSError as e:
            raise InputFileError(target, f"cannot write ({e.strerror})") from None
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
        import cv2
        import numpy as np

        img = np.asarray(image)
        if img.ndim == 3 and img.shape[2] == 3:
            img = cv2.cvtColor(img, cv2.COLOR_RGB2BGR)
        elif img.ndim == 3 and img.shape[2] == 4:
            img = cv2.cvtColor(img, cv2.COLOR_RGBA2BGRA)
        ext = Path(rel).suffix or ".png"
        ok, buf = cv2.imencode(ext, img)
        if not ok:
            raise UserError(f"{self.path / rel}: cannot encode an image of shape {img.shape} as {ext}")
        return self.write_bytes(rel, buf.tobytes(), stage)

    @contextlib.contextmanager
    def writing(self, rel: str | Path, stage: str | None = None) -> Iterator[Path]:
        """A temp path for external writers (video encoders); renamed into place on success."""
        target = self.path / rel
        with atomic_path(target) as tmp:
            yield tmp
        self._record(rel, stage, target.stat().st_size)

    # -- reading ------------------------------------------------------------------------
    def read_json(self, rel: str | Path) -> Any:
        from .schema.validate import load_json

        return load_json(self.path / rel)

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
            return {"version": "1", "created": None, "artifacts": {}}
        try:
            return json.loads(p.read_text())
        except (OSError, json.JSONDecodeError):
            return {"version": "1", "created": None, "artifacts": {}}

    # -- manifest -------------------------------------------------------------------------
    def _record(self, rel: str | Path, stage: str | None, size: int) -> None:
        rel = Path(rel).as_posix()
        if rel == MANIFEST:
            return
        with _lock:
            m = self.manifest()
            now = time.strftime("%Y-%m-%dT%H:%M:%S%z")
            m["created"] = m.get("created") or now
            m["updated"] = now
            m.setdefault("artifacts", {})[rel] = {"stage": stage, "bytes": size, "written": now}
            data = (json.dumps(m, indent=2) + "\n").encode()
            with atomic_path(self.path / MANIFEST) as tmp:
                tmp.write_bytes(data)
