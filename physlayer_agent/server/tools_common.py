"""What every tool module shares: the typed context, the guard, result parts, run helpers.

No ``from __future__ import annotations`` in the tool modules: the SDK builds each tool's
input and output schema from its real annotations. The server's state reaches a tool
through the SDK's lifespan (``ctx.request_context.lifespan_context``), typed by :data:`Ctx`.

Every tool is wrapped by :func:`guard`: a :class:`UserError` (bad input, named field and
allowed range) becomes an ``isError`` result with that message; anything unexpected is
logged with its traceback and also becomes an ``isError`` result that says what failed, so
no input can take the server down.
"""

import base64
import functools
import json
import logging
import re
from collections.abc import Callable
from typing import Annotated, Any, Literal

from mcp.server.mcpserver import Context
from mcp_types import ToolAnnotations
from pydantic import Field, ValidationError

from ..errors import InvalidPlan, PhysLayerError, UserError
from .app import ServerState
from .models import ObjectHint, SurfaceHint
from .work import Cancelled

log = logging.getLogger("physlayer.server")

Ctx = Context[ServerState, Any]
"""A tool's typed context: ``state_of(ctx)`` is the server's :class:`ServerState`."""

RunId = Annotated[str, Field(min_length=1, max_length=64, description="A run id from analyze_scene.")]
ImagePath = Annotated[
    str | None,
    Field(
        default=None,
        max_length=4096,
        description=("Path of a photo under the server's roots (relative paths resolve against the first root)."),
    ),
]
ImageB64 = Annotated[
    str | None,
    Field(default=None, description=("The photo's file bytes in base64 (or a data: URL), instead of a path.")),
]
Hints = Annotated[
    list[ObjectHint] | None,
    Field(
        default=None,
        max_length=64,
        description=("Objects you can see: label plus a box, a point (image px, x right, y down) or a mask file "
                     "of the photo's size."),
    ),
]
Surfaces = Annotated[list[SurfaceHint] | None, Field(default=None, max_length=64, description=(
    "Surfaces you can see (shelf, table, floor, wall) by box; they win over detected ones."))]
Provider = Literal["canonical", "openai", "anthropic", "gemini", "json"]

READONLY = ToolAnnotations(read_only_hint=True, destructive_hint=False, idempotent_hint=True, open_world_hint=False)
WRITES = ToolAnnotations(read_only_hint=False, destructive_hint=False, idempotent_hint=False, open_world_hint=False)


def client_samples(ctx: Any) -> bool:
    """The client offers sampling (its model answers the server's requests)."""
    caps = ctx.client_capabilities
    return caps is not None and caps.sampling is not None


def state_of(ctx: Any) -> ServerState:
    """The server's state, from the SDK's lifespan context of this request."""
    state = ctx.request_context.lifespan_context
    if not isinstance(state, ServerState):
        raise PhysLayerError("this server was started without its lifespan state (use build_server)")
    return state


# What a CLI message calls a flag is a parameter here (a client has no command line).
_FLAGS = {
    "--object": "objects",
    "--horizon": "horizon_row",
    "--depth-model": "the server's depth model",
    "--depth": "depth_file",
    "--max-pixels": "the server's pixel limit",
    "--frames": "simulation.frames",
    "--steps": "simulation.steps",
    "--size": "size",
    "--view": "view",
    "--provider": "the server's provider",
    "--max-attempts": "max_attempts",
    "--wait": "a later call",
}
_FLAG = re.compile("|".join(sorted(map(re.escape, _FLAGS), key=len, reverse=True)) + r"(?![A-Za-z-])")
MAX_MESSAGE = 2000


def client_message(text: str) -> str:
    """A stage's message as a client should read it: parameter names, bounded length."""
    text = _FLAG.sub(lambda m: _FLAGS[m.group(0)], text)
    if len(text) > MAX_MESSAGE:
        text = text[: MAX_MESSAGE - 60] + f"... (message cut; {len(text)} characters)"
    return text


def _check_text(value: Any, where: str = "") -> None:
    """JSON can carry lone surrogates ("\\udcff") that no file or log can hold: refuse them by name."""
    if isinstance(value, str):
        try:
            value.encode("utf-8")
        except UnicodeEncodeError as e:
            raise UserError(
                f"{where or 'argument'}: not valid UTF-8 (character {e.start} of {len(value)}); allowed: UTF-8 text"
            ) from None
    elif isinstance(value, dict):
        for k, v in value.items():
            _check_text(v, f"{where}.{k}" if where else str(k))
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            _check_text(v, f"{where}[{i}]")
    elif hasattr(value, "model_dump") and not hasattr(value, "session"):
        _check_text(value.model_dump(), where)


def guard(fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` as a tool body: its files confined to the server's roots, every failure an ``isError``."""
    name = fn.__name__

    @functools.wraps(fn)
    async def wrapper(*args, **kwargs):
        from mcp.server.mcpserver.exceptions import ToolError
        from mcp.shared.exceptions import MCPError

        from ..roots import using_roots

        ctx = next((v for v in kwargs.values() if isinstance(v, Context)), None)
        try:
            _check_text(kwargs)
            if ctx is None:
                return await fn(*args, **kwargs)
            with using_roots(state_of(ctx).roots):  # every file a stage reads in this call is confined to them
                return await fn(*args, **kwargs)
        except (ToolError, MCPError):
            raise
        except InvalidPlan as e:
            raise ToolError(client_message(str(e))) from None
        except UserError as e:
            raise ToolError(client_message(str(e))) from None
        except RecursionError:
            raise ToolError("input is nested too deeply; allowed: at most 64 levels of JSON nesting") from None
        except ValidationError as e:
            from ..schema.validate import pydantic_problems

            probs = "; ".join(str(p) for p in pydantic_problems(e)[:8])
            raise ToolError(client_message(f"invalid input: {probs}")) from None
        except Cancelled as e:
            raise ToolError(str(e)) from None
        except PhysLayerError as e:
            raise ToolError(client_message(str(e))) from None
        except MemoryError:
            raise ToolError("ran out of memory; use a smaller image or fewer steps/frames") from None
        except Exception as e:  # a bug: keep the traceback in the server log, tell the client what failed
            log.exception("tool %s failed", name)
            raise ToolError(
                f"internal error ({type(e).__name__}: {str(e)[:300]}); the server is still running. "
                "This is a bug in PhysLayer; the server log has the traceback."
            ) from e

    return wrapper


def text_part(text: str):
    from mcp_types import TextContent

    return TextContent(type="text", text=text)


def image_part(data: bytes, mime: str):
    from mcp_types import ImageContent

    return ImageContent(type="image", data=base64.b64encode(data).decode("ascii"), mime_type=mime)


def link_part(uri: str, name: str, mime: str, description: str | None = None):
    from mcp_types import ResourceLink

    return ResourceLink(type="resource_link", uri=uri, name=name, mime_type=mime, description=description)


def tool_result(model, content: list):
    from mcp_types import CallToolResult

    data = model.model_dump(mode="json", by_alias=True)
    return CallToolResult(
        content=[*content, text_part(json.dumps(data, indent=1, default=str))], structured_content=data
    )


def stage_fn(module: str, attr: str):
    """Import a stage function on first use; a clear error while the stage is missing."""
    import importlib

    try:
        mod = importlib.import_module(f"physlayer_agent.{module}")
    except ImportError as e:
        raise PhysLayerError(f"the {module} stage is not available in this installation ({e})") from None
    fn = getattr(mod, attr, None)
    if fn is None:
        raise PhysLayerError(f"the {module} stage has no {attr}() in this installation")
    return fn


# -- run helpers ------------------------------------------------------------------------------


def load_scene(run: Any) -> Any:
    from ..schema.scene import Scene

    if not run.exists("scene.json"):
        raise UserError(f"run {run.id!r} has no scene.json yet; call analyze_scene first")
    return run.read_model("scene.json", Scene)


def in_tx(run: Any, stage: str, fn: Callable[..., Any]) -> Callable[..., Any]:
    """``fn`` inside a transaction on ``run``, opened in the worker thread: a cancelled or
    refused call leaves the run's results as they were, and the lock is held until the
    thread really stops (a cancel returns to the client at once)."""

    def call(*args: Any, **kwargs: Any) -> Any:
        with run.transaction(stage, wait=0, command=f"mcp {stage}"):
            return fn(*args, **kwargs)

    return call


def check_plan_limits(limits: Any, plan: Any) -> None:
    sim = plan.simulation
    limits.check_count("simulation.steps", sim.steps, limits.max_steps)
    frames = sim.frames if sim.frames is not None else sim.steps + 1
    limits.check_count("simulation.frames", frames, limits.max_frames)
    if sim.size is not None:
        limits.check_count("simulation.size", sim.size, limits.max_video_size)
    limits.check_count("objects", len(plan.objects), limits.max_objects)


def hints_from(scene: Any) -> list[ObjectHint]:
    return [ObjectHint(label=o.label, box=o.box, movable=None if o.movable else False) for o in scene.objects]
