"""Every CLI input checked before a run folder is touched: text, ranges, labels, keys.

argparse checks types; this checks sense. ``--horizon 99999`` on a 400-row photo parses as
a float but means a 3 mm camera; an instruction with invalid UTF-8 parses as a str with
surrogates. Each refusal names the flag, the value (cut when huge) and what is allowed.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ..errors import UserError
from ..roots import shorten

__all__ = ["check_text", "check_range", "check_args", "check_provider", "check_label", "horizon_range",
           "add_wait_argument", "MAX_INSTRUCTION"]

MAX_INSTRUCTION = 2000
MAX_LABEL = 100

# flag attribute -> (flag, low, high, unit). The highs are what a photo animation can use.
RANGES: dict[str, tuple[str, float, float, str]] = {
    "fov": ("--fov", 1, 170, "degrees"),
    "focal": ("--focal", 1, 1_000_000, "px"),
    "camera_height": ("--camera-height", 0.01, 1000, "m"),
    "max_pixels": ("--max-pixels", 64, 1_000_000_000, "pixels"),
    "frames": ("--frames", 2, 20000, "frames"),
    "steps": ("--steps", 1, 20000, "steps"),
    "size": ("--size", 16, 4096, "px"),
    "fps": ("--fps", 1, 240, "frames/s"),
    "max_attempts": ("--max-attempts", 1, 20, "attempts"),
    "temperature": ("--temperature", 0, 2, ""),
    "wait": ("--wait", 0, 86400, "s"),
}
KEYS = {"openai": (["OPENAI_API_KEY"], "OPENAI_BASE_URL"), "anthropic": (["ANTHROPIC_API_KEY"], "ANTHROPIC_BASE_URL"),
        "gemini": (["GEMINI_API_KEY", "GOOGLE_API_KEY"], "GEMINI_BASE_URL")}


def check_text(name: str, value: str, limit: int) -> str:
    """Valid UTF-8 (argv decodes bad bytes to surrogates), no control characters, bounded."""
    try:
        value.encode("utf-8")
    except UnicodeEncodeError as e:
        raise UserError(f"{name}: not valid UTF-8 (byte {e.start} of {len(value)}); allowed: UTF-8 text") from None
    if len(value) > limit:
        raise UserError(f"{name}: {len(value)} characters ({shorten(value, 60)}); allowed: at most {limit}")
    bad = [c for c in value if ord(c) < 32 and c not in "\t\n"]
    if bad:
        raise UserError(f"{name}: contains the control character {bad[0]!r}; allowed: printable text")
    return value


def check_label(label: str, flag: str = "--object") -> str:
    check_text(f"{flag} label", label, MAX_LABEL)
    if "/" in label or "\\" in label:
        raise UserError(f"{flag} label {shorten(label, 60)}: contains a slash; allowed: a name without '/' or '\\' "
                        "(it becomes the object id and a file name)")
    return label


def check_range(flag: str, value: float | None, low: float, high: float, unit: str = "") -> None:
    if value is None:
        return
    if not (isinstance(value, (int, float)) and math.isfinite(value) and low <= value <= high):
        raise UserError(f"{flag} {_fmt(value)}: outside the allowed range {_fmt(low)} to {_fmt(high)}"
                        f"{' ' + unit if unit else ''}")


def _fmt(v: float) -> str:
    if isinstance(v, float) and math.isfinite(v) and v.is_integer() and abs(v) < 1e16:
        return str(int(v))
    return f"{v:g}" if isinstance(v, float) else str(v)


def horizon_range(height: int) -> tuple[float, float]:
    """Rows a horizon can be at: far above a photo looking down, a little below one looking up."""
    return -5.0 * height, 2.0 * height


def check_args(args: argparse.Namespace, image: str | None = None) -> None:
    """Range-check every option ``args`` has; with ``image``, the ones that depend on its size."""
    for attr, (flag, low, high, unit) in RANGES.items():
        check_range(flag, getattr(args, attr, None), low, high, unit)
    if getattr(args, "instruction", None) is not None:
        check_text("INSTRUCTION", args.instruction, MAX_INSTRUCTION)
        if not args.instruction.strip():
            raise UserError("INSTRUCTION: empty; say what should happen, e.g. \"push the cup to the left\"")
    for text in getattr(args, "objects", None) or []:
        check_text("--object", text, 400)
    for flag in ("out", "run_dir", "image", "depth", "supports", "plan"):
        value = getattr(args, flag, None)
        if isinstance(value, str):
            _check_path(f"--{flag}" if flag in ("out", "depth", "supports") else flag.upper(), value)
    if getattr(args, "horizon", None) is not None:
        check_range("--horizon", args.horizon, -1e6, 1e6, "rows")
        if image is not None:
            from ..imageio import read_header

            h = read_header(image)
            low, high = horizon_range(h.height)
            check_range("--horizon", args.horizon, low, high, f"rows for a {h.width}x{h.height} photo")
    if getattr(args, "provider", None) in KEYS:
        check_provider(args.provider, getattr(args, "base_url", None))


def _check_path(flag: str, value: str) -> None:
    check_text(flag, value, 4096)
    for part in Path(value).parts:
        if len(part.encode("utf-8")) > 255:
            raise UserError(f"{flag}: a path component is {len(part.encode('utf-8'))} bytes ({shorten(part, 40)}); "
                            "allowed: at most 255 bytes per component")


def check_provider(provider: str, base_url: str | None) -> None:
    """The provider's key is there (or a compatible server is named) before any work starts."""
    from ..planning.providers.base import Settings, credentials

    envs, base_env = KEYS[provider]
    credentials(Settings(base_url=base_url), envs, base_env,
                f"--provider {provider} needs {' or '.join(envs)} in the environment"
                f"{' (or --base-url for a compatible server)' if provider != 'gemini' else ''}")


def add_wait_argument(p) -> None:
    p.add_argument("--wait", type=float, default=0.0, metavar="SECONDS",
                   help="when another run holds the run folder, wait up to SECONDS for it (default: refuse at once)")
