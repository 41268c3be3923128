"""What analyze can be told: object hints (boxes, points) and the choice of backends."""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..errors import UserError
from ..schema.scene import Support
from .io import DEFAULT_MAX_PIXELS
from .surfaces import SurfaceHint

__all__ = ["ObjectHint", "AnalyzeOptions", "parse_object_hint"]


@dataclass(frozen=True)
class ObjectHint:
    """An object the user points at: a label plus a box (x0, y0, x1, y1), a point (x, y), or
    a mask image of the photo's size (SAM output, a painted mask: non-zero = the object)."""

    label: str
    box: tuple[float, float, float, float] | None = None
    point: tuple[float, float] | None = None
    mask: str | Path | None = None

    def __post_init__(self) -> None:
        if not self.label or not self.label.strip():
            raise UserError("object hint: the label is empty; write LABEL=x0,y0,x1,y1, LABEL@x,y or LABEL=mask.png")
        if "/" in self.label or "\\" in self.label or len(self.label) > 100:
            # The label becomes the object id and a file name: a slash would change what it names.
            shown = self.label if len(self.label) <= 60 else f"{self.label[:60]}... ({len(self.label)} characters)"
            raise UserError(f"object label {shown!r}: allowed at most 100 characters without '/' or '\\'")
        if sum(v is not None for v in (self.box, self.point, self.mask)) != 1:
            raise UserError(f"object {self.label!r}: give exactly one of a box, a point or a mask file")
        if self.box is not None:
            x0, y0, x1, y1 = self.box
            if not all(math.isfinite(v) for v in self.box):
                raise UserError(f"object {self.label!r}: box {self.box} has a non-finite value")
            if not (x1 > x0 and y1 > y0):
                raise UserError(f"object {self.label!r}: box ({x0:g},{y0:g},{x1:g},{y1:g}) needs x1 > x0 and y1 > y0")
        if self.point is not None and not all(math.isfinite(v) for v in self.point):
            raise UserError(f"object {self.label!r}: point {self.point} has a non-finite value")

    def check_inside(self, width: int, height: int) -> None:
        """Refuse a box/point outside the image, naming both (1 px of slack, as detectors
        round box edges outwards; the segmenter clips). Masks are checked when read."""
        if self.mask is not None:
            return
        if self.box is not None:
            x0, y0, x1, y1 = self.box
            if x0 < -1 or y0 < -1 or x1 > width + 1 or y1 > height + 1 or x0 >= width or y0 >= height or x1 <= 0 or y1 <= 0:
                raise UserError(
                    f"--object {self.label}: box ({x0:g},{y0:g},{x1:g},{y1:g}) lies outside the image; "
                    f"allowed 0 <= x0 < x1 <= {width}, 0 <= y0 < y1 <= {height}")
        else:
            x, y = self.point  # type: ignore[misc]
            if not (0 <= x < width and 0 <= y < height):
                raise UserError(f"--object {self.label}: point ({x:g},{y:g}) lies outside the image; "
                                f"allowed 0 <= x < {width}, 0 <= y < {height}")


_NUM = r"[-+]?\d+(?:\.\d*)?"


def parse_object_hint(text: str) -> ObjectHint:
    """``"cup=10,20,110,140"`` (a box) or ``"cup@60,80"`` (a point) -> ObjectHint.

    >>> parse_object_hint("red cup=10,20,110,140").box
    (10.0, 20.0, 110.0, 140.0)
    >>> parse_object_hint("ball@5,6").point
    (5.0, 6.0)
    >>> parse_object_hint("cup=masks/cup.png").mask
    'masks/cup.png'
    """
    t = text.strip()
    m = re.fullmatch(rf"(.+?)=\s*({_NUM})\s*,\s*({_NUM})\s*,\s*({_NUM})\s*,\s*({_NUM})", t)
    if m:
        return ObjectHint(label=m.group(1).strip(), box=tuple(float(m.group(i)) for i in range(2, 6)))  # type: ignore[arg-type]
    m = re.fullmatch(rf"(.+?)@\s*({_NUM})\s*,\s*({_NUM})", t)
    if m:
        return ObjectHint(label=m.group(1).strip(), point=(float(m.group(2)), float(m.group(3))))
    m = re.fullmatch(r"(.+?)=\s*(.+\.(?:png|jpe?g|bmp|tiff?|webp))", t, flags=re.IGNORECASE)
    if m:
        return ObjectHint(label=m.group(1).strip(), mask=m.group(2).strip())
    raise UserError(f"--object {text!r}: expected LABEL=x0,y0,x1,y1 (a box), LABEL@x,y (a point), in image pixels, "
                    "or LABEL=mask.png (a mask of the photo's size)")


@dataclass
class AnalyzeOptions:
    """Choices for :func:`physlayer_agent.perception.analyze`; every field has a default.

    Camera: ``focal_px`` wins over ``fov_deg`` (horizontal field of view, default 60).
    ``horizon_row`` given skips the estimate. ``camera_height_m`` scales ground-plane depth
    (None: estimated from objects of a standard size -- a mug, a bottle, a person -- else 1 m).
    Backends: ``depth_file`` or ``depth_model`` (not both), else the ground plane; SAM when both
    ``sam_encoder`` and ``sam_decoder`` are given, else GrabCut; ``inpaint_model`` (LaMa)
    over ``inpaint`` (patch | shiftmap | telea | ns | fsr). ``supports`` replaces the estimated supports.
    """

    objects: list[ObjectHint] = field(default_factory=list)
    depth_file: str | Path | None = None
    depth_model: str | Path | None = None
    depth_normalize: str = "auto"
    depth_output: str = "inverse"
    depth_input_size: int = 518
    sam_encoder: str | Path | None = None
    sam_decoder: str | Path | None = None
    inpaint_model: str | Path | None = None
    inpaint: str = "patch"
    horizon_row: float | None = None
    fov_deg: float = 60.0
    focal_px: float | None = None
    camera_height_m: float | None = None  # None: from objects of a standard size, else 1 m
    z_max: float = 100.0
    view: str = "auto"  # auto: side unless the side view cannot stand (perception/view.py)
    max_pixels: int = DEFAULT_MAX_PIXELS
    max_proposals: int = 3
    work_side: int = 192
    grabcut_iters: int = 3
    supports: list[Support] | None = None  # replaces every estimated surface
    surfaces: list[SurfaceHint] = field(default_factory=list)  # user/planner surfaces, beside the detected ones
    surface_masks: dict[int, Any] = field(default_factory=dict)  # surfaces[i] given as an array (MCP, tests)
    settle: bool = True  # simulate the scene with no action at t=0 and repair what moves
    sheet: bool = True

    def validate(self) -> None:
        if not (1.0 <= self.fov_deg <= 170.0):
            raise UserError(f"--fov {self.fov_deg:g}: allowed 1..170 degrees")
        if self.focal_px is not None and not (self.focal_px > 0 and math.isfinite(self.focal_px)):
            raise UserError(f"focal_px {self.focal_px!r}: must be a finite number > 0")
        if self.horizon_row is not None and not math.isfinite(self.horizon_row):
            raise UserError(f"--horizon {self.horizon_row!r}: must be a finite row number")
        if self.camera_height_m is not None and not (self.camera_height_m > 0 and math.isfinite(self.camera_height_m)):
            raise UserError(f"camera height {self.camera_height_m!r} m: must be > 0")
        if self.view not in ("side", "top", "auto"):
            raise UserError(f"--view {self.view!r}: allowed side, top, auto")
        if self.inpaint not in ("patch", "shiftmap", "telea", "ns", "fsr"):
            raise UserError(f"--inpaint {self.inpaint!r}: allowed patch, shiftmap, telea, ns, fsr")
        if self.max_pixels < 1:
            raise UserError(f"--max-pixels {self.max_pixels}: must be >= 1")
        if self.depth_file is not None and self.depth_model is not None:
            raise UserError("give either --depth FILE or --depth-model M.onnx, not both")
        if (self.sam_encoder is None) != (self.sam_decoder is None):
            raise UserError("SAM needs both --sam-encoder and --sam-decoder")
        if not (0 <= self.max_proposals <= 32):
            raise UserError(f"max_proposals {self.max_proposals}: allowed 0..32")
        if not (32 <= self.work_side <= 2048):
            raise UserError(f"work_side {self.work_side}: allowed 32..2048")
