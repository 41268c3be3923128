"""Which files an input may name: one root resolution for every path from every source.

The photo, a depth file, masks, sprites and any file a plan names (``insert.image_file``,
whether the plan came from a person, an LLM provider or the client's model by sampling)
are resolved here. A path must land, symlinks followed, inside one of the roots; a path
outside and a missing path get the same message, so an answer never tells whether a file
exists where it may not be read.

The server sets its ``--root`` folders for the duration of a call (:func:`using_roots`);
the CLI allows the working folder and the run folder. Stages ask :func:`current_roots`.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from .errors import InputFileError, UserError

__all__ = ["Roots", "current_roots", "using_roots", "shorten", "MAX_COMPONENT"]

MAX_COMPONENT = 255  # bytes in one path component on Linux/macOS file systems
MAX_PATH = 4096


def shorten(value: object, limit: int = 120) -> str:
    """``repr(value)`` cut to ``limit`` characters, saying how long it was."""
    text = repr(value)
    if len(text) <= limit:
        return text
    return f"{text[:limit]}... ({len(str(value))} characters)"


@dataclass
class Roots:
    """The folders whose files an input may name. Relative paths resolve against the first."""

    folders: list[Path] = field(default_factory=lambda: [Path.cwd()])
    max_pixels: int = 40_000_000

    def __post_init__(self) -> None:
        if not self.folders:
            self.folders = [Path.cwd()]
        resolved = []
        for f in self.folders:
            p = Path(f).expanduser()
            if not p.is_dir():
                raise InputFileError(p, "is not a folder; --root must name an existing folder")
            resolved.append(p.resolve())
        self.folders = resolved

    def describe(self) -> str:
        return ", ".join(str(f) for f in self.folders)

    def _syntax(self, path: object, what: str) -> str:
        if not isinstance(path, str) or not path.strip():
            raise UserError(f"{what}: expected a file path, got {shorten(path, 60)}")
        if "\x00" in path:
            raise UserError(f"{what}: the path contains a NUL byte; allowed: a file path under {self.describe()}")
        if len(path) > MAX_PATH:
            raise UserError(f"{what}: the path is {len(path)} characters long; allowed: at most {MAX_PATH}")
        long = [c for c in Path(path).parts if len(c.encode("utf-8", "surrogateescape")) > MAX_COMPONENT]
        if long:
            raise UserError(f"{what}: a path component is {len(long[0].encode('utf-8', 'surrogateescape'))} bytes "
                            f"long ({shorten(long[0], 40)}); allowed: at most {MAX_COMPONENT} bytes per component")
        return path

    def resolve(self, path: object, what: str = "image", relative_to: Sequence[Path] = ()) -> Path:
        """The real path of ``path`` if it is an existing regular file under a root, else UserError.

        ``relative_to``: extra folders (a run folder) that are searched first for a relative
        path and count as roots.
        """
        text = self._syntax(path, what)
        raw = Path(os.path.expanduser(text))
        if ".." in raw.parts:
            raise UserError(f"{what}: {shorten(text)} contains '..'; give a path under the allowed roots "
                            f"({self.describe()}) without '..'")
        allowed = [Path(r).resolve() for r in relative_to] + self.folders
        candidates = [raw] if raw.is_absolute() else [base / raw for base in allowed]
        for candidate in candidates:
            try:
                real = candidate.resolve()
            except (OSError, RuntimeError):  # a symlink loop, a component the OS refuses
                continue
            inside = any(real == r or r in real.parents for r in allowed)
            if inside and real.is_file():
                return real
        # One message for outside, missing, a folder or a device: nothing about what exists.
        raise UserError(f"{what}: {shorten(text)} is not a readable file under the allowed roots; allowed: regular "
                        f"files under {', '.join(str(a) for a in allowed)}")


_CURRENT: contextvars.ContextVar[Roots | None] = contextvars.ContextVar("physlayer_roots", default=None)


def current_roots() -> Roots:
    """The roots of the call in progress; outside a server call, the working folder."""
    roots = _CURRENT.get()
    return roots if roots is not None else Roots([Path.cwd()])


@contextlib.contextmanager
def using_roots(roots: Roots) -> Iterator[Roots]:
    token = _CURRENT.set(roots)
    try:
        yield roots
    finally:
        _CURRENT.reset(token)
