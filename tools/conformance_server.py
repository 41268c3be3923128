"""The PhysLayer MCP server plus the conformance suite's fixtures, over streamable HTTP.

The official conformance suite (npm ``@modelcontextprotocol/conformance``) calls fixture
tools, resources and prompts by fixed names (``test_image_content``, ``test://static-text``,
``test_simple_prompt``, ...). This script adds them to the *real* PhysLayer server -- same
``build_server``, same HTTP app with DNS-rebinding protection -- so the scenarios that
exercise what PhysLayer relies on (image content, progress, sampling, embedded resources,
binary resources and templates, prompts with images, logging, elicitation) run against our
configuration, not a separate toy. ``tools/conformance_fixture_baseline.yml`` lists what it
still does not do (nothing in the active suite).

    python tools/conformance_server.py --port 8799 [--root DIR]
"""

# No ``from __future__ import annotations``: the SDK reads the fixtures' real annotations,
# and the types are imported inside add_fixtures.
import argparse
import base64
import json
import sys
import tempfile
from pathlib import Path
from typing import Annotated

# A 1x1 red PNG and a 1-sample WAV: the suite only checks type, data and mimeType.
RED_PNG = base64.b64decode(
    "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mP8z8DwHwAFBQIAX8jx0gAAAABJRU5ErkJggg==")
WAV = (b"RIFF" + (38).to_bytes(4, "little") + b"WAVEfmt " + (16).to_bytes(4, "little") + (1).to_bytes(2, "little")
       + (1).to_bytes(2, "little") + (8000).to_bytes(4, "little") + (16000).to_bytes(4, "little")
       + (2).to_bytes(2, "little") + (16).to_bytes(2, "little") + b"data" + (2).to_bytes(4, "little") + b"\x00\x00")


def add_fixtures(app) -> None:
    import anyio
    from mcp.server.mcpserver import Context, Resolve, Sample
    from mcp.server.mcpserver.exceptions import ToolError
    from mcp.server.mcpserver.prompts.base import UserMessage
    from mcp_types import (
        AudioContent,
        CallToolResult,
        CreateMessageResult,
        EmbeddedResource,
        ImageContent,
        SamplingMessage,
        TextContent,
        TextResourceContents,
    )

    png = base64.b64encode(RED_PNG).decode()

    @app.tool(structured_output=False)
    def test_simple_text() -> str:
        """Fixture: plain text."""
        return "This is a simple text response for testing."

    @app.tool()
    def test_image_content() -> CallToolResult:
        """Fixture: one PNG image."""
        return CallToolResult(content=[ImageContent(type="image", data=png, mime_type="image/png")])

    @app.tool()
    def test_audio_content() -> CallToolResult:
        """Fixture: one WAV clip."""
        return CallToolResult(content=[AudioContent(type="audio", data=base64.b64encode(WAV).decode(), mime_type="audio/wav")])

    @app.tool()
    def test_embedded_resource() -> CallToolResult:
        """Fixture: an embedded text resource."""
        return CallToolResult(content=[EmbeddedResource(type="resource", resource=TextResourceContents(
            uri="test://embedded-resource", mime_type="text/plain", text="This is an embedded resource content."))])

    @app.tool()
    def test_multiple_content_types() -> CallToolResult:
        """Fixture: text, image and an embedded resource."""
        return CallToolResult(content=[
            TextContent(type="text", text="Multiple content types test:"),
            ImageContent(type="image", data=png, mime_type="image/png"),
            EmbeddedResource(type="resource", resource=TextResourceContents(
                uri="test://mixed-content-resource", mime_type="application/json", text=json.dumps({"test": "data", "value": 123}))),
        ])

    @app.tool(structured_output=False)
    def test_error_handling() -> str:
        """Fixture: always an isError result."""
        raise ToolError("This tool intentionally returns an error for testing")

    @app.tool(structured_output=False)
    async def test_tool_with_progress(ctx: Context) -> str:
        """Fixture: progress 0, 50, 100 of 100."""
        for p in (0, 50, 100):
            await ctx.report_progress(p, 100)
            await anyio.sleep(0.05)
        return "Progress test completed"

    def ask(prompt: str, ctx: Context):
        caps = ctx.client_capabilities
        if caps is None or caps.sampling is None:
            raise ToolError("this client does not support sampling")
        return Sample([SamplingMessage(role="user", content=TextContent(type="text", text=prompt))], max_tokens=100)

    @app.tool(structured_output=False)
    async def test_sampling(prompt: str, reply: Annotated[CreateMessageResult, Resolve(ask)]) -> str:
        """Fixture: asks the client's model."""
        text = reply.content.text if hasattr(reply.content, "text") else str(reply.content)
        return f"LLM response: {text}"

    _add_logging_and_elicitation(app)
    _add_json_schema_2020_12(app)

    @app.resource("test://static-text", mime_type="text/plain")
    def static_text() -> str:
        return "This is the content of the static text resource."

    @app.resource("test://static-binary", mime_type="image/png")
    def static_binary() -> bytes:
        return RED_PNG

    @app.resource("test://template/{id}/data", mime_type="application/json")
    def template_data(id: str) -> str:
        return json.dumps({"id": id, "templateTest": True, "data": f"Data for ID: {id}"})

    @app.prompt(name="test_simple_prompt")
    def simple_prompt() -> str:
        """Fixture: a prompt without arguments."""
        return "This is a simple prompt for testing."

    @app.prompt(name="test_prompt_with_arguments")
    def prompt_with_arguments(arg1: str, arg2: str) -> str:
        """Fixture: a prompt with two arguments."""
        return f"Prompt with arguments: arg1='{arg1}', arg2='{arg2}'"

    @app.prompt(name="test_prompt_with_embedded_resource")
    def prompt_with_embedded_resource(resourceUri: str) -> list:
        """Fixture: a prompt embedding a resource."""
        return [UserMessage(content=EmbeddedResource(type="resource", resource=TextResourceContents(
                    uri=resourceUri, mime_type="text/plain", text="Embedded resource content for testing."))),
                UserMessage(content=TextContent(type="text", text="Please process the embedded resource above."))]

    @app.prompt(name="test_prompt_with_image")
    def prompt_with_image() -> list:
        """Fixture: a prompt with an image."""
        return [UserMessage(content=ImageContent(type="image", data=png, mime_type="image/png")),
                UserMessage(content=TextContent(type="text", text="Please analyze the image above."))]


def _add_logging_and_elicitation(app) -> None:
    """The logging and elicitation fixtures, through PhysLayer's own log path and the SDK's
    portable ``Resolve`` elicitation (mid-call up to 2025-11-25, a resolve round after)."""
    from typing import Any, Literal

    import anyio
    from mcp.server.mcpserver import Context, Elicit, ElicitationResult, Resolve
    from mcp.server.mcpserver.exceptions import ToolError
    from pydantic import BaseModel, Field, WithJsonSchema

    from physlayer_agent.server.elicitation import can_elicit

    client_log = app.physlayer_state.client_log

    @app.tool(structured_output=False)
    async def test_tool_with_logging(ctx: Context) -> str:
        """Fixture: three info log messages ~50 ms apart."""
        for i, text in enumerate(("Tool execution started", "Tool processing data", "Tool execution completed")):
            if i:
                await anyio.sleep(0.05)
            await client_log.send(ctx, "info", text)
        return "Logging test completed"

    class UserInfo(BaseModel):
        username: str = Field(description="User's response")
        email: str = Field(description="User's email address")

    def ask_user(message: str, ctx: Context):
        if not can_elicit(ctx):
            raise ToolError("this client does not support elicitation")
        return Elicit(message, UserInfo)

    @app.tool(structured_output=False)
    async def test_elicitation(message: str, answer: Annotated[ElicitationResult[UserInfo], Resolve(ask_user)]) -> str:
        """Fixture: asks the user for a name and an email."""
        content = answer.data.model_dump() if answer.action == "accept" else None
        return f"User response: action={answer.action}, content={json.dumps(content)}"

    class Defaults(BaseModel):
        name: str = "John Doe"
        age: int = 30
        score: float = 95.5
        status: Literal["active", "inactive", "pending"] = "active"
        verified: bool = True

    def ask_defaults(ctx: Context):
        return Elicit("Please review your information", Defaults)

    @app.tool(structured_output=False)
    async def test_elicitation_sep1034_defaults(
            answer: Annotated[ElicitationResult[Defaults], Resolve(ask_defaults)]) -> str:
        """Fixture: a form whose fields carry defaults (SEP-1034)."""
        content = answer.data.model_dump() if answer.action == "accept" else None
        return f"Elicitation completed: action={answer.action}, content={json.dumps(content)}"

    def titled(items: list[tuple[str, str]]) -> list[dict[str, Any]]:
        return [{"const": v, "title": t} for v, t in items]

    class Enums(BaseModel):
        untitledSingle: Literal["option1", "option2", "option3"]
        titledSingle: Annotated[str, WithJsonSchema({"type": "string", "oneOf": titled(
            [("value1", "First Option"), ("value2", "Second Option"), ("value3", "Third Option")])})]
        legacyEnum: Annotated[str, WithJsonSchema({"type": "string", "enum": ["opt1", "opt2", "opt3"],
                                                   "enumNames": ["Option One", "Option Two", "Option Three"]})]
        untitledMulti: list[Literal["option1", "option2", "option3"]]
        titledMulti: Annotated[list[str], WithJsonSchema({"type": "array", "items": {"anyOf": titled(
            [("value1", "First Choice"), ("value2", "Second Choice"), ("value3", "Third Choice")])}})]

    def ask_enums(ctx: Context):
        return Elicit("Please select options", Enums)

    @app.tool(structured_output=False)
    async def test_elicitation_sep1330_enums(answer: Annotated[ElicitationResult[Enums], Resolve(ask_enums)]) -> str:
        """Fixture: the five enum shapes of SEP-1330."""
        content = answer.data.model_dump() if answer.action == "accept" else None
        return f"Elicitation completed: action={answer.action}, content={json.dumps(content)}"


def _add_json_schema_2020_12(app) -> None:
    """Fixture (pending suite, SEP-1613): a tool whose listed input schema is hand-written
    2020-12 with ``$schema``, ``$defs`` and ``additionalProperties`` kept as written."""

    @app.tool(name="json_schema_2020_12_tool", description="Tool with JSON Schema 2020-12 features",
              structured_output=False)
    def json_schema_tool(name: str | None = None, address: dict | None = None) -> str:
        return json.dumps({"name": name, "address": address})

    # MCPServer derives a tool's schema from its signature; the listing is what the suite
    # checks, so the fixture replaces it (arguments are still validated by the signature).
    app._tool_manager.get_tool("json_schema_2020_12_tool").parameters = {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "type": "object",
        "$defs": {"address": {"type": "object", "properties": {"street": {"type": "string"},
                                                                "city": {"type": "string"}}}},
        "properties": {"name": {"type": "string"}, "address": {"$ref": "#/$defs/address"}},
        "additionalProperties": False,
    }


def main(argv: list[str] | None = None) -> int:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
    from physlayer_agent.server.app import ServerConfig, build_server, serve_http

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--host", default="127.0.0.1")
    ap.add_argument("--port", type=int, default=8799)
    ap.add_argument("--root", default=None)
    args = ap.parse_args(argv)
    config = ServerConfig(roots=[Path(args.root or tempfile.mkdtemp(prefix="physlayer-conformance-"))])
    app = build_server(config)
    add_fixtures(app)
    serve_http(config, host=args.host, port=args.port, app=app)
    return 0


if __name__ == "__main__":
    sys.exit(main())
