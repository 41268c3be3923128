"""A job's key: a content hash of everything its result depends on.

The photo's bytes (not its name or date), every file an option names (a depth map, ONNX
models), the instruction, objects, surfaces, options and the package version. Two jobs with
the same key make the same video, so a batch runs one of them; a run folder recorded under
the current key is a result that need not be made again, and a new version or a changed
setting gives a new key, so it is re-run.
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import physlayer_agent

from .jobs import _PATH_OPTIONS, Job

__all__ = ["job_key", "file_digest"]

_CHUNK = 1 << 20


def file_digest(path: str | Path, cache: dict[str, str] | None = None) -> str:
    """sha256 of a file's bytes; ``"missing"`` when it cannot be read (the job itself then
    fails with the reader's own message)."""
    key = str(path)
    if cache is not None and key in cache:
        return cache[key]
    h = hashlib.sha256()
    try:
        with open(path, "rb") as f:
            while chunk := f.read(_CHUNK):
                h.update(chunk)
        digest = h.hexdigest()
    except OSError:
        digest = "missing"
    if cache is not None:
        cache[key] = digest
    return digest


def job_key(job: Job, cache: dict[str, str] | None = None, version: str | None = None) -> str:
    """Hex sha256 of the job's inputs, options and the package version.

    Pinning threads is not part of it: it changes the speed, not the video.
    """
    spec = job.spec()
    files = {"photo": file_digest(job.photo, cache)}
    for name in _PATH_OPTIONS:
        value = getattr(job.options, name)
        if value:
            files[name] = file_digest(value, cache)
    spec.pop("photo")  # where the photo lies does not change the result; its bytes do
    for name in _PATH_OPTIONS:
        spec["options"].pop(name, None)
    doc = {"physlayer": version or physlayer_agent.__version__, "files": files, "spec": spec}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, separators=(",", ":")).encode()).hexdigest()
