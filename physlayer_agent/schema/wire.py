"""Wire schemas: the canonical JSON Schema reshaped for what each provider accepts.

Every provider gets the same rules first -- objects closed, every property required,
optional means nullable, no ``allOf``/``not``/``if``, no numeric or length bounds (the range
moves into the description and is enforced after the reply by jsonschema and pydantic) --
then its own quirks, in one class each. Each transform records what it stripped, so a
reviewer can see exactly what the model was not told by the schema itself.

>>> w = wire_schema("plan", "openai")
>>> w.schema["additionalProperties"]
False
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
from typing import Any, ClassVar

from .registry import json_schema

__all__ = ["Stripped", "WireSchema", "WIRE_PROVIDERS", "wire_schema", "normalize_reply"]

_BOUNDS = ("minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "multipleOf")
_LENGTHS = ("minLength", "maxLength", "minItems", "maxItems", "pattern", "minProperties", "maxProperties")
_LOGIC = ("allOf", "not", "if", "then", "else", "dependentSchemas", "dependentRequired")
_SYMBOL = {
    "minimum": ">=",
    "maximum": "<=",
    "exclusiveMinimum": ">",
    "exclusiveMaximum": "<",
    "multipleOf": "multiple of",
    "minLength": "at least chars:",
    "maxLength": "at most chars:",
    "minItems": "at least items:",
    "maxItems": "at most items:",
    "pattern": "matches",
}


@dataclass(frozen=True)
class Stripped:
    path: str  # JSON pointer in the canonical schema
    keyword: str
    value: Any


@dataclass
class WireSchema:
    provider: str
    name: str
    schema: dict[str, Any]
    stripped: list[Stripped] = field(default_factory=list)


class _Transformer:
    """Common rules; subclasses set flags and override ``finish`` for their quirks."""

    provider: ClassVar[str] = "json"
    inline_refs: ClassVar[bool] = False
    drop: ClassVar[tuple[str, ...]] = ("default", "title", "examples", "format")

    def __init__(self) -> None:
        self.stripped: list[Stripped] = []

    def __call__(self, name: str) -> WireSchema:
        schema = json_schema(name)
        schema.pop("$id", None)
        schema.pop("$schema", None)
        defs = schema.pop("$defs", {})
        root = self._node(schema, "", defs)
        if self.inline_refs:
            root = self._inline(root, {k: self._node(v, f"/$defs/{k}", defs) for k, v in defs.items()})
        elif defs:
            root["$defs"] = {k: self._node(v, f"/$defs/{k}", defs) for k, v in defs.items()}
        root = self.finish(root)
        return WireSchema(self.provider, name, root, self.stripped)

    # -- the shared rules -------------------------------------------------------------
    def _node(self, node: Any, path: str, defs: dict) -> Any:
        if not isinstance(node, dict):
            return node
        node = self._strip(dict(node), path)
        if "properties" in node:
            self._object(node, path, defs)
        for key in ("items", "additionalItems"):
            if key in node:
                node[key] = self._node(node[key], f"{path}/{key}", defs)
        if "anyOf" in node:
            node["anyOf"] = [self._node(s, f"{path}/anyOf/{i}", defs) for i, s in enumerate(node["anyOf"])]
        return node

    def _strip(self, node: dict, path: str) -> dict:
        """Remove the keywords the provider rejects, recording each; bounds stay readable in the
        description (``[enforced: >= 0]``) and are checked after parsing."""
        notes = []
        for kw in _BOUNDS + _LENGTHS:
            if kw in node:
                val = node.pop(kw)
                self.stripped.append(Stripped(path, kw, val))
                if kw != "pattern":
                    notes.append(f"{_SYMBOL[kw]} {val}")
        for kw in _LOGIC:
            if kw in node:
                val = node.pop(kw)
                if kw == "allOf" and len(val) == 1:  # pydantic's wrapper around a $ref
                    node.update(val[0])
                else:
                    self.stripped.append(Stripped(path, kw, val))
        for kw in self.drop:
            if kw in node:
                self.stripped.append(Stripped(path, kw, node.pop(kw)))
        if notes:
            desc = node.get("description", "")
            node["description"] = (desc + " " if desc else "") + f"[enforced: {', '.join(notes)}]"
        return node

    def _object(self, node: dict, path: str, defs: dict) -> None:
        """Strict objects: every property required (an optional one becomes nullable), no others."""
        req = set(node.get("required", []))
        props = {}
        for key, sub in node["properties"].items():
            sub = self._node(sub, f"{path}/properties/{key}", defs)
            if key not in req and not self._nullable(sub):
                sub = self.make_nullable(sub)
            props[key] = sub
        node["properties"] = props
        node["required"] = list(props)
        node["additionalProperties"] = False
        node["type"] = "object"

    @staticmethod
    def _nullable(node: dict) -> bool:
        t = node.get("type")
        if t == "null" or (isinstance(t, list) and "null" in t):
            return True
        return any(isinstance(s, dict) and s.get("type") == "null" for s in node.get("anyOf", []))

    def make_nullable(self, node: dict) -> dict:
        t = node.get("type")
        if isinstance(t, str) and "$ref" not in node and "enum" not in node:
            return {**node, "type": [t, "null"]}
        desc = node.pop("description", None)
        out: dict[str, Any] = {"anyOf": [node, {"type": "null"}]}
        if desc:
            out["description"] = desc
        return out

    def _inline(self, node: Any, defs: dict) -> Any:
        if isinstance(node, list):
            return [self._inline(n, defs) for n in node]
        if not isinstance(node, dict):
            return node
        if "$ref" in node:
            target = copy.deepcopy(defs[node["$ref"].rsplit("/", 1)[-1]])
            extra = {k: v for k, v in node.items() if k != "$ref"}
            if "description" in extra and "description" in target:
                extra["description"] = f"{extra['description']} {target['description']}"
            target.update(extra)
            return self._inline(target, defs)
        return {k: self._inline(v, defs) for k, v in node.items()}

    def finish(self, root: dict) -> dict:
        return root


class OpenAIStrict(_Transformer):
    """OpenAI ``response_format={"type": "json_schema", "strict": true}``.

    Strict mode needs a closed object at the root with every key required; it accepts
    ``$defs``/``$ref`` and ``anyOf`` but rejects ``allOf``/``not`` and ignores defaults.
    """

    provider = "openai"


class Anthropic(_Transformer):
    """Anthropic structured outputs / strict tool input: closed objects, no bounds."""

    provider = "anthropic"


class Gemini(_Transformer):
    """Gemini ``response_json_schema``: no references, so every ``$ref`` is inlined,
    and ``propertyOrdering`` keeps the output in the schema's order."""

    provider = "gemini"
    inline_refs = True

    def finish(self, root: dict) -> dict:
        def order(node: Any) -> Any:
            if isinstance(node, list):
                return [order(n) for n in node]
            if not isinstance(node, dict):
                return node
            node = {k: order(v) for k, v in node.items()}
            if "properties" in node:
                node["propertyOrdering"] = list(node["properties"])
            return node

        return order(root)


class JSONMode(_Transformer):
    """Plain JSON mode fallback (local servers' grammars, any model): references inlined
    because many grammar compilers do not follow them."""

    provider = "json"
    inline_refs = True


WIRE_PROVIDERS: dict[str, type[_Transformer]] = {
    "openai": OpenAIStrict,
    "anthropic": Anthropic,
    "gemini": Gemini,
    "json": JSONMode,
}


def wire_schema(name: str, provider: str) -> WireSchema:
    try:
        cls = WIRE_PROVIDERS[provider]
    except KeyError:
        from ..errors import UserError

        raise UserError(f"unknown wire provider {provider!r}; known: {', '.join(WIRE_PROVIDERS)}") from None
    return cls()(name)


def normalize_reply(data: Any, name: str = "plan") -> Any:
    """Undo the wire's 'optional = nullable': drop nulls where the canonical schema has no
    null, so pydantic applies the field's default instead of rejecting ``None``."""
    schema = json_schema(name)
    defs = schema.get("$defs", {})

    def resolve(node: dict) -> dict:
        while "$ref" in node:
            node = defs[node["$ref"].rsplit("/", 1)[-1]]
        return node

    def allows_null(node: dict) -> bool:
        node = resolve(node)
        if node.get("type") == "null":
            return True
        return any(allows_null(s) for s in node.get("anyOf", []))

    def walk(value: Any, node: dict) -> Any:
        node = resolve(node)
        if isinstance(value, dict) and "properties" in node:
            req = set(node.get("required", []))
            out = {}
            for k, v in value.items():
                sub = node["properties"].get(k)
                if sub is None:
                    out[k] = v
                elif v is None and k not in req and not allows_null(sub):
                    continue
                else:
                    out[k] = walk(v, sub)
            return out
        if isinstance(value, list) and "items" in node:
            return [walk(v, node["items"]) for v in value]
        if isinstance(value, (dict, list)) and "anyOf" in node:
            for alt in node["anyOf"]:
                alt_r = resolve(alt)
                if alt_r.get("type") != "null":
                    return walk(value, alt_r)
        return value

    return walk(data, schema)
