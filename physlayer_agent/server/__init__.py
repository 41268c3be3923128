"""The MCP server: every stage as a tool, artifacts as resources, one guiding prompt.

>>> from physlayer_agent.server import ServerConfig, build_server
>>> app = build_server(ServerConfig())           # doctest: +SKIP
>>> app.run()                                    # stdio  # doctest: +SKIP

Modules: ``app`` (config, state, transports), ``tools``, ``resources``, ``prompts``,
``safety`` (roots and limits), ``runs`` (run ids -> run folders), ``work`` (stage calls off
the event loop), ``models`` (tool inputs and results), ``previews`` (thumbnails).
"""

from __future__ import annotations

from .app import ServerConfig, ServerState, build_server, http_app, serve_http, serve_stdio
from .safety import Limits, Roots

__all__ = ["ServerConfig", "ServerState", "build_server", "serve_stdio", "serve_http", "http_app", "Limits", "Roots"]
