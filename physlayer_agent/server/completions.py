"""Argument completion (``completion/complete``) for the prompts and resource templates.

- ``run_id`` of every ``physlayer://runs/{run_id}/...`` template and of the prompts that take
  one: the runs on this server, newest first.
- ``object_id`` of the mask and sprite templates, ``object`` of the ``animate-object``
  prompt: the ids and labels of that run's objects (the run comes from the context
  arguments the client has already filled in).
- ``image`` of the ``animate-photo`` prompt: photo files under the server's roots, relative to
  the first root as the tools accept them.

MCP completion is defined for prompts and resource templates only (tools have no ``ref``);
a tool's ``run_id`` error lists the recent runs instead. At most 100 values go back, with
``total`` and ``hasMore`` when there are more.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

__all__ = ["register_completions", "IMAGE_SUFFIXES"]

IMAGE_SUFFIXES = (".png", ".jpg", ".jpeg", ".bmp", ".tif", ".tiff", ".webp")
MAX_VALUES = 100  # the spec's cap per response
_SCAN_LIMIT = 5000  # files looked at per root: a huge root must not stall the client


def _matching(values: list[str], prefix: str) -> list[str]:
    low = prefix.lower()
    seen: set[str] = set()
    out = []
    for v in values:
        if v not in seen and v.lower().startswith(low):
            seen.add(v)
            out.append(v)
    return out


def run_ids(state: Any, prefix: str) -> list[str]:
    return _matching(list(reversed(state.runs.ids())), prefix)


def object_names(state: Any, run_id: str | None, prefix: str, labels: bool) -> list[str]:
    """Object ids (and labels, for prompts that take words) of one run."""
    from ..errors import UserError
    from ..schema.scene import Scene

    if not run_id:
        return []
    try:
        run = state.runs.get(run_id)
        if not run.exists("scene.json"):
            return []
        scene = run.read_model("scene.json", Scene)
    except UserError:
        return []
    names = [o.id for o in scene.objects] + ([o.label for o in scene.objects] if labels else [])
    return _matching(names, prefix)


def image_paths(state: Any, prefix: str) -> list[str]:
    """Photos under the roots whose path (relative to the first root, else absolute) starts with prefix."""
    first = state.roots.folders[0]
    out: list[str] = []
    for root in state.roots.folders:
        seen = 0
        for dirpath, dirnames, filenames in os.walk(root):
            # Run folders hold the server's own copies and masks: not photos a user means.
            dirnames[:] = sorted(d for d in dirnames if not d.startswith(".") and Path(dirpath, d) != state.runs.root)
            for name in sorted(filenames):
                seen += 1
                if not name.lower().endswith(IMAGE_SUFFIXES):
                    continue
                path = Path(dirpath, name)
                rel = str(path.relative_to(first)) if path.is_relative_to(first) else str(path)
                if rel.lower().startswith(prefix.lower()):
                    out.append(rel)
            if seen > _SCAN_LIMIT or len(out) > MAX_VALUES:
                break
    return _matching(out, prefix)


def complete(state: Any, ref: Any, name: str, value: str, context: dict[str, str]) -> list[str]:
    """The candidate values of argument ``name`` of ``ref`` (a prompt or a resource template)."""
    is_template = getattr(ref, "type", "") == "ref/resource"
    target = ref.uri if is_template else ref.name
    if name == "run_id" and (not is_template or "/runs/" in target):
        return run_ids(state, value)
    if name in ("object_id", "object"):
        return object_names(state, context.get("run_id"), value, labels=not is_template)
    if name == "image" and not is_template:
        return image_paths(state, value)
    return []


def register_completions(app: Any, state: Any) -> None:
    from mcp_types import Completion

    @app.completion()
    async def handle(ref, argument, context) -> Completion:
        import anyio.to_thread

        args = dict(context.arguments or {}) if context is not None else {}
        values = await anyio.to_thread.run_sync(complete, state, ref, argument.name, argument.value or "", args)
        more = len(values) > MAX_VALUES
        return Completion(values=values[:MAX_VALUES], total=len(values) if more else None, has_more=more or None)
