"""Artifacts as resources: ``physlayer://runs/{run_id}/...`` and the JSON schemas.

One template per kind of artifact, so each carries its MIME type in
``resources/templates/list`` and a client knows what it will get before reading. Every read
goes through the run registry, which confines the path to the run folder.
"""

from __future__ import annotations

import json
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # pragma: no cover
    from mcp.server.mcpserver import MCPServer

    from .app import ServerState

__all__ = ["run_uri", "schema_uri", "part_uris", "register_resources", "PART_BYTES"]

SCHEME = "physlayer"
# The official client's legacy HTTP mode refuses SSE events over 1 MiB (max_sse_event_size);
# a 512 KiB part is ~700 KB of base64 and fits with the JSON around it.
PART_BYTES = 512 * 1024


def run_uri(run_id: str, rel: str) -> str:
    return f"{SCHEME}://runs/{run_id}/{rel}"


def schema_uri(name: str, provider: str | None = None) -> str:
    return f"{SCHEME}://schemas/{name}.json" if not provider else f"{SCHEME}://schemas/{provider}/{name}.json"


def part_uris(run_id: str, rel: str, size: int) -> list[str]:
    """Links to ``rel`` in parts a default client can read on every transport (empty when one read fits)."""
    if size <= PART_BYTES:
        return []
    return [run_uri(run_id, f"part/{i}/{rel}") for i in range((size + PART_BYTES - 1) // PART_BYTES)]


def _bytes(state: ServerState, run_id: str, rel: str) -> bytes:
    from mcp.server.mcpserver.exceptions import ResourceError

    from ..errors import UserError

    try:
        return state.runs.artifact(run_id, rel).read_bytes()
    except UserError as e:  # a clean resource error, not an internal one
        raise ResourceError(str(e)) from None


def _read_part(state: ServerState, run_id: str, index: str, name: str) -> bytes:
    from mcp.server.mcpserver.exceptions import ResourceError

    from ..errors import UserError

    if not index.isdigit() or len(index) > 6:
        raise ResourceError(f"part index {index[:20]!r}: expected a number 0, 1, 2, ...")
    try:
        path = state.runs.artifact(run_id, name)
    except UserError as e:
        raise ResourceError(str(e)) from None
    size = path.stat().st_size
    count = max(1, (size + PART_BYTES - 1) // PART_BYTES)
    if int(index) >= count:
        raise ResourceError(f"part {int(index)} of {name!r}: allowed 0 to {count - 1} ({size} bytes, {count} parts)")
    with path.open("rb") as f:
        f.seek(int(index) * PART_BYTES)
        return f.read(PART_BYTES)


def register_resources(app: MCPServer, state: ServerState) -> None:
    from mcp.server.mcpserver.exceptions import ResourceError

    from ..errors import UserError

    @app.resource(f"{SCHEME}://runs", name="runs", mime_type="application/json",
                  description="The runs on this server, newest last, with the artifacts each holds.")
    def list_runs() -> str:
        out = []
        for rid in state.runs.ids()[-50:]:
            arts = state.runs.get(rid).manifest().get("artifacts", {})
            out.append({"run_id": rid, "artifacts": sorted(arts)})
        return json.dumps({"runs_dir": str(state.runs.root), "runs": out}, indent=2)

    # Specific names before the generic '{name}.png' so they win the match.
    @app.resource(run_uri("{run_id}", "depth_preview.png"), name="depth-preview", mime_type="image/png",
                  description="Colour view of the run's depth map (near = warm).")
    def depth_png(run_id: str) -> bytes:
        from .previews import depth_preview

        try:
            return depth_preview(state.runs.get(run_id)).read_bytes()
        except UserError as e:
            raise ResourceError(str(e)) from None

    @app.resource(run_uri("{run_id}", "video.mp4"), name="video", mime_type="video/mp4",
                  description="The rendered H.264 video.")
    def video(run_id: str) -> bytes:
        return _bytes(state, run_id, "video.mp4")

    @app.resource(run_uri("{run_id}", "part/{index}/{name}"), name="artifact-part",
                  mime_type="application/octet-stream",
                  description=f"Bytes [index*{PART_BYTES}, (index+1)*{PART_BYTES}) of a large artifact (video.mp4, "
                  "preview.gif): concatenate the parts in order. Every part fits a default client's 1 MiB SSE event.")
    def part(run_id: str, index: str, name: str) -> bytes:
        return _read_part(state, run_id, index, name)

    @app.resource(run_uri("{run_id}", "preview.gif"), name="preview-gif", mime_type="image/gif",
                  description="The rendered animation as a GIF.")
    def gif(run_id: str) -> bytes:
        return _bytes(state, run_id, "preview.gif")

    @app.resource(run_uri("{run_id}", "{name}.json"), name="run-json", mime_type="application/json",
                  description="A JSON artifact: scene, plan, trajectory, checks, render, manifest.")
    def run_json(run_id: str, name: str) -> str:
        return _bytes(state, run_id, f"{name}.json").decode("utf-8")

    @app.resource(run_uri("{run_id}", "{name}.png"), name="run-image", mime_type="image/png",
                  description="A picture: image (the photo), background (inpainted), albedo, scene_sheet, sheet.")
    def run_png(run_id: str, name: str) -> bytes:
        return _bytes(state, run_id, f"{name}.png")

    @app.resource(run_uri("{run_id}", "masks/{object_id}.png"), name="mask", mime_type="image/png",
                  description="An object's mask (255 = object), full image size.")
    def mask(run_id: str, object_id: str) -> bytes:
        return _bytes(state, run_id, f"masks/{object_id}.png")

    @app.resource(run_uri("{run_id}", "sprites/{object_id}.png"), name="sprite", mime_type="image/png",
                  description="An inserted object's RGBA sprite.")
    def sprite(run_id: str, object_id: str) -> bytes:
        return _bytes(state, run_id, f"sprites/{object_id}.png")

    @app.resource(run_uri("{run_id}", "frames/{frame}.png"), name="frame", mime_type="image/png",
                  description="One rendered frame (when the render wrote frames).")
    def frame(run_id: str, frame: str) -> bytes:
        return _bytes(state, run_id, f"frames/{frame}.png")

    from importlib import resources as files

    # The committed schema files name the schemas without importing every model at start.
    folder = files.files("physlayer_agent.schema").joinpath("json")
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(".json"):
            _register_schema(app, entry.name[: -len(".json")])


def _register_schema(app: MCPServer, name: str) -> None:
    from mcp.server.mcpserver.resources import FunctionResource

    def read() -> str:
        from ..schema.registry import json_schema

        return json.dumps(json_schema(name), indent=2)

    app.add_resource(FunctionResource.from_function(
        fn=read, uri=schema_uri(name), name=f"schema-{name}", mime_type="application/schema+json",
        description=f"JSON Schema (Draft 2020-12) of {name}.json.",
    ))
