"""Resource subscriptions: clients hear when a run's artifacts change and when runs come and go.

Two protocol eras, one source of truth (the run folders' manifests):

- handshake era (<= 2025-11-25): ``resources/subscribe`` / ``resources/unsubscribe`` record
  the URI per connection; a change is sent as ``notifications/resources/updated`` on that
  connection's standalone channel, and a new or pruned run as
  ``notifications/resources/list_changed`` to every connection seen.
- 2026-07-28: ``subscriptions/listen`` (served by the SDK) streams the events published on
  the :class:`~mcp.server.subscriptions.InMemorySubscriptionBus` this module owns.

What changed is found by comparing each run's manifest (artifact -> bytes, time written)
with the last snapshot, so a change is noticed whoever made it (a tool, the CLI). The
middleware compares after every request and every ``POLL_S`` while a tool call runs,
so a long ``animate`` announces scene, plan, trajectory and video as each lands.

Subscribing to ``physlayer://runs/{id}/manifest.json`` is subscribing to the whole run: it
changes with every artifact.
"""

from __future__ import annotations

import logging
import os
import weakref
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from .resources import SCHEME, run_uri

__all__ = ["Subscriptions", "connection_key", "register_subscriptions", "RUNS_URI", "POLL_S"]

log = logging.getLogger("physlayer.server")

RUNS_URI = f"{SCHEME}://runs"
POLL_S = 0.5  # while a tool call runs, how often the manifests are compared
_WATCHED = {"tools/call", "resources/subscribe", "resources/unsubscribe", "subscriptions/listen", "logging/setLevel"}


def connection_key(session: Any) -> int | None:
    """A key for the connection a request came on, or None when it cannot be told apart.

    The SDK hands each request its own session proxy; the client's ``initialize`` params
    object is the one thing all of them share for one connection. Its entry is dropped
    when the connection (and so that object) goes away.
    """
    params = getattr(session, "client_params", None)
    return None if params is None else id(params)


@dataclass
class _Peer:
    session: Any  # a handshake-era session proxy: its standalone channel outlives the request
    uris: set[str] = field(default_factory=set)


class Subscriptions:
    """Who listens to what, and the last seen state of every run."""

    def __init__(self, runs: Any, bus: Any):
        self.runs = runs  # RunRegistry
        self.bus = bus  # the SDK's SubscriptionBus (2026-07-28 listen streams)
        self.peers: dict[int, _Peer] = {}
        self.snapshot: dict[str, dict[str, tuple[Any, Any]]] | None = None
        self._read: dict[str, tuple[tuple[int, int], dict[str, tuple[Any, Any]]]] = {}  # manifest cache

    # -- who is connected ------------------------------------------------------------
    def seen(self, session: Any) -> _Peer | None:
        """Remember a handshake-era connection (list-changed notifications go to all of them)."""
        from mcp_types.version import MODERN_PROTOCOL_VERSIONS

        key = connection_key(session)
        if key is None or getattr(session, "protocol_version", None) in MODERN_PROTOCOL_VERSIONS:
            return None
        peer = self.peers.get(key)
        if peer is None:
            peer = self.peers[key] = _Peer(session)
            weakref.finalize(session.client_params, self.peers.pop, key, None)
        return peer

    def subscribe(self, session: Any, uri: str) -> None:
        peer = self.seen(session)
        if peer is not None:
            peer.uris.add(str(uri))
        if self.snapshot is None:
            self.snapshot = self._scan()

    def unsubscribe(self, session: Any, uri: str) -> None:
        peer = self.peers.get(connection_key(session) or -1)
        if peer is not None:
            peer.uris.discard(str(uri))

    # -- what changed ----------------------------------------------------------------
    def _scan(self) -> dict[str, dict[str, tuple[Any, Any]]]:
        """Every run's artifacts -> (bytes, written); a manifest is re-read only when its file changed."""
        out = {}
        for rid in self.runs.ids():
            try:
                st = os.stat(self.runs.root / rid / "manifest.json")
                sig: tuple[int, int] = (st.st_mtime_ns, st.st_size)
            except OSError:
                sig = (0, 0)  # no manifest yet
            cached = self._read.get(rid)
            if cached is None or cached[0] != sig:
                try:
                    arts = self.runs.get(rid).manifest().get("artifacts", {})
                except Exception:  # a run folder removed while scanning
                    continue
                cached = self._read[rid] = (sig, {rel: (a.get("bytes"), a.get("written")) for rel, a in arts.items()})
            out[rid] = cached[1]
        for gone in set(self._read) - set(out):
            del self._read[gone]
        return out

    def changes(self) -> tuple[bool, list[str]]:
        """(the run list changed, URIs of artifacts that changed) since the last call."""
        new = self._scan()
        old, self.snapshot = self.snapshot, new
        if old is None:
            return False, []
        listed = set(new) != set(old)
        uris: list[str] = []
        for rid, arts in new.items():
            before = old.get(rid, {})
            changed = [rel for rel, sig in arts.items() if before.get(rel) != sig]
            if changed:
                uris += [run_uri(rid, rel) for rel in sorted(changed)] + [run_uri(rid, "manifest.json")]
        if listed or uris:  # the runs listing shows every run's artifacts
            uris.append(RUNS_URI)
        return listed, uris

    async def publish(self) -> None:
        """Compare the manifests and tell every listener what changed."""
        from mcp.server.subscriptions import ResourcesListChanged, ResourceUpdated

        listed, uris = self.changes()
        if listed:
            await self.bus.publish(ResourcesListChanged())
            await self._each_peer(lambda p: p.session.send_resource_list_changed())
        for uri in uris:
            await self.bus.publish(ResourceUpdated(uri=uri))
            await self._each_peer(_updated(uri))

    async def watch(self, ctx: Any, call_next: Callable[[Any], Any]) -> Any:
        """Server middleware: publish what a request changed, and poll while a tool call runs."""
        import anyio

        if ctx.method not in _WATCHED:
            return await call_next(ctx)
        self.seen(ctx.session)
        if self.snapshot is None:
            self.snapshot = self._scan()
        if ctx.method != "tools/call":
            return await call_next(ctx)
        outcome: list[Any] = []

        async def call() -> None:
            try:  # kept, not raised here: a task group would wrap an MCPError in an ExceptionGroup
                outcome.append(await call_next(ctx))
            except Exception as e:
                outcome.append(e)
            tg.cancel_scope.cancel()

        async with anyio.create_task_group() as tg:
            tg.start_soon(call)
            while True:
                await anyio.sleep(POLL_S)
                await self.publish()
        await self.publish()
        if isinstance(outcome[0], Exception):
            raise outcome[0]
        return outcome[0]

    async def _each_peer(self, send: Callable[[_Peer], Any]) -> None:
        for key, peer in list(self.peers.items()):
            try:
                pending = send(peer)
                if pending is not None:
                    await pending
            except Exception:  # the connection went away: forget it
                log.debug("dropping subscriber %s", key, exc_info=True)
                self.peers.pop(key, None)


def _updated(uri: str) -> Callable[[_Peer], Any]:
    def send(peer: _Peer) -> Any:
        return peer.session.send_resource_updated(uri) if uri in peer.uris else None

    return send


def register_subscriptions(app: Any, subs: Subscriptions) -> None:
    """Serve ``resources/subscribe`` / ``resources/unsubscribe`` (handshake era) and say so."""
    from mcp.server.lowlevel import NotificationOptions
    from mcp_types import EmptyResult, SubscribeRequestParams, UnsubscribeRequestParams

    async def subscribe(ctx: Any, params: SubscribeRequestParams) -> EmptyResult:
        subs.subscribe(ctx.session, str(params.uri))
        return EmptyResult()

    async def unsubscribe(ctx: Any, params: UnsubscribeRequestParams) -> EmptyResult:
        subs.unsubscribe(ctx.session, str(params.uri))
        return EmptyResult()

    # Removed-in-2026 methods have no MCPServer decorator: the lowlevel server serves them.
    low: Any = app._lowlevel_server
    low.add_request_handler("resources/subscribe", SubscribeRequestParams, subscribe)
    low.add_request_handler("resources/unsubscribe", UnsubscribeRequestParams, unsubscribe)
    # The handshake-era resources.listChanged flag only comes from NotificationOptions passed
    # to create_initialization_options, which MCPServer calls with none (the SDK's TODO L53).
    base = low.create_initialization_options

    def init_options(notification_options=None, experimental_capabilities=None, extensions=None):
        return base(notification_options or NotificationOptions(resources_changed=True), experimental_capabilities,
                    extensions)

    low.create_initialization_options = init_options
