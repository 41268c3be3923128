"""Opening user ONNX models (SAM, depth, LaMa) with errors that name the file.

onnxruntime is imported here, lazily, so the CLI starts fast and a machine without a model
never pays for it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..errors import InputFileError

__all__ = ["load_session", "input_names", "static_hw"]


def load_session(path: str | Path, what: str, needs: tuple[set[str], ...] = ()) -> Any:
    """An onnxruntime CPU session for ``path``.

    ``needs``: alternatives of required input-name sets (any one must be present), e.g.
    ``({"image"}, {"pixel_values"})``; a model with none of them is refused up front with
    the names it does have, rather than failing on the first inference.
    """
    p = Path(path)
    if not p.is_file():
        raise InputFileError(p, f"no such {what} model file")
    if p.stat().st_size == 0:
        raise InputFileError(p, f"{what} model file is empty (0 bytes)")
    import onnxruntime as ort

    opts = ort.SessionOptions()
    opts.log_severity_level = 3  # keep onnxruntime's warnings out of the CLI output
    try:
        sess = ort.InferenceSession(str(p), sess_options=opts, providers=["CPUExecutionProvider"])
    except Exception as e:  # onnxruntime raises its own Fail/InvalidProtobuf/... types
        msg = str(e).splitlines()[0][:200]
        raise InputFileError(p, f"is not a loadable ONNX {what} model ({msg})") from None
    have = set(input_names(sess))
    if needs and not any(n <= have for n in needs):
        want = " or ".join("{" + ", ".join(sorted(n)) + "}" for n in needs)
        raise InputFileError(p, f"{what} model inputs are {sorted(have)}; expected {want}")
    return sess


def input_names(sess) -> list[str]:
    return [i.name for i in sess.get_inputs()]


def static_hw(sess, name: str) -> tuple[int, int] | None:
    """The fixed (H, W) of a [B, C, H, W] input, or None when the export is dynamic."""
    for i in sess.get_inputs():
        if i.name == name and len(i.shape) == 4:
            h, w = i.shape[2], i.shape[3]
            if isinstance(h, int) and isinstance(w, int) and h > 0 and w > 0:
                return h, w
    return None
