"""Log messages to the client: stage messages and warnings as ``notifications/message``.

Protocol eras:

- handshake era (<= 2025-11-25): the client sets a threshold with ``logging/setLevel``
  (per connection; ``info`` until it does); messages below it are not sent.
- 2026-07-28: ``logging/setLevel`` is gone; a client opts in per request with the
  ``io.modelcontextprotocol/logLevel`` ``_meta`` key, and the SDK drops what is below it
  (and everything when the key is absent). The same call sites serve both eras.

What is logged: each stage's progress messages (``debug``; the first and last of a stage at
``info``), and what a careful user should know about a result -- a guessed horizon or
support, an object made static at t=0, a failed physics check, a render warning -- at
``notice`` or ``warning`` (:func:`stage_notes`).
"""

from __future__ import annotations

import logging
import warnings
import weakref
from typing import Any

from .subscriptions import connection_key

__all__ = ["ClientLog", "LEVELS", "stage_notes", "register_logging"]

log = logging.getLogger("physlayer.server")

LEVELS = ("debug", "info", "notice", "warning", "error", "critical", "alert", "emergency")
DEFAULT_LEVEL = "info"
LOGGER = "physlayer"


class ClientLog:
    """The handshake-era thresholds per connection, and the one way to send a log message."""

    def __init__(self) -> None:
        self.levels: dict[int, str] = {}

    def set_level(self, session: Any, level: str) -> None:
        key = connection_key(session)
        if key is None:
            return
        if key not in self.levels:
            weakref.finalize(session.client_params, self.levels.pop, key, None)
        self.levels[key] = level

    def wanted(self, session: Any, level: str) -> bool:
        """Handshake era: at or above the connection's threshold. 2026-07-28: the SDK decides."""
        from mcp_types.version import MODERN_PROTOCOL_VERSIONS

        if getattr(session, "protocol_version", None) in MODERN_PROTOCOL_VERSIONS:
            return True
        threshold = self.levels.get(connection_key(session) or -1, DEFAULT_LEVEL)
        return LEVELS.index(level) >= LEVELS.index(threshold)

    async def send(self, ctx: Any, level: str, message: str, logger: str = LOGGER) -> None:
        """Send one message on the request's stream; never fails the work."""
        if ctx is None:
            return
        try:
            session = ctx.session
            if not self.wanted(session, level):
                return
            from mcp.shared.exceptions import MCPDeprecationWarning

            with warnings.catch_warnings():  # deprecated in 2026-07-28; still how both eras log
                warnings.simplefilter("ignore", MCPDeprecationWarning)
                await session.send_log_message(level, message, logger=logger, related_request_id=ctx.request_id)
        except Exception:  # a client that went away must not fail the work
            log.debug("log message not delivered", exc_info=True)


def register_logging(app: Any, client_log: ClientLog) -> None:
    """Serve ``logging/setLevel`` (handshake era; the 2026-07-28 wire never routes it here)."""
    from mcp_types import EmptyResult, SetLevelRequestParams

    async def set_level(ctx: Any, params: SetLevelRequestParams) -> EmptyResult:
        client_log.set_level(ctx.session, params.level)
        return EmptyResult()

    # MCPServer has no public hook for a removed-in-2026 method; the SDK's extension docs
    # point at the lowlevel server's add_request_handler for exactly this.
    app._lowlevel_server.add_request_handler("logging/setLevel", SetLevelRequestParams, set_level)


def stage_notes(result: Any) -> list[tuple[str, str]]:
    """(level, message) for what a stage result says a user should know."""
    from ..schema.scene import Scene

    items = result if isinstance(result, tuple) else (result,)
    notes: list[tuple[str, str]] = []
    for item in items:
        if isinstance(item, Scene):
            notes += _scene_notes(item)
        elif hasattr(item, "attempts") and hasattr(item, "report"):  # planning.PlanResult
            notes.append(("info", f"plan: {item.status} after {item.attempts} attempt(s) ({item.provider})"))
            if item.unsupported:
                notes.append(("warning", f"plan: {item.unsupported}"))
            if item.plan is not None:
                notes += [("notice", f"object {o.object_id} made static at t=0 (plan: static=true)")
                          for o in item.plan.objects if o.static]
            if item.report is not None:
                notes += stage_notes(item.report)
        elif hasattr(item, "violations") and hasattr(item, "passed"):
            notes += [("warning", f"check {v.check} {v.object_id or ''}: observed {v.observed}, allowed {v.allowed}")
                      for v in item.violations]
        elif hasattr(item, "warnings") and isinstance(item.warnings, list):
            notes += [("warning", f"render: {w}") for w in item.warnings]
        elif hasattr(item, "frames") and hasattr(item, "tracks"):
            notes += _trajectory_notes(item)
    return notes


def _scene_notes(scene: Any) -> list[tuple[str, str]]:
    notes = [("info", f"analyze: {len(scene.objects)} object(s) in {len(scene.layers)} layer(s), {scene.view} view")]
    cam = scene.camera
    if cam.horizon_source == "default":
        notes.append(("notice", f"horizon guessed at row {cam.horizon_row:.0f} (no vanishing lines or ground fit); "
                                "pass horizon_row if you know it"))
    for s in scene.surfaces:
        if s.source == "guessed":
            notes.append(("notice", f"support {s.id} ({s.kind}) guessed: nothing in the photo showed it"))
    if scene.settle is not None:
        for r in scene.settle.repairs:
            level = "warning" if r.action == "hold_static" else "notice"
            what = "made static at t=0" if r.action == "hold_static" else r.action.replace("_", " ")
            notes.append((level, f"object {r.object_id} {what}: {r.detail}"))
    for o in scene.objects:
        if not o.movable:
            notes.append(("notice", f"object {o.id} is fixed in place (movable=false)"))
    return notes


def _trajectory_notes(traj: Any) -> list[tuple[str, str]]:
    notes = []
    for t in traj.tracks:
        path = [st for f in traj.frames for st in f.objects if st.id == t.id]
        if not t.removed and path and all((s.x, s.y, s.angle) == (path[0].x, path[0].y, path[0].angle) for s in path):
            notes.append(("notice", f"object {t.id} did not move (static from t=0)"))
    return notes
