"""RenderReport: what the renderer wrote and how good it is (``render.json``).

The quality figures need no model weights, so every render carries them:

* motion fidelity -- the rendered object's centroid per frame against the trajectory (px of
  the photo), i.e. does the picture go where physics said;
* background preservation -- PSNR of the encoded video against the photo outside the region
  any moving object, its shadow or its hole ever touched;
* temporal flicker on that static region -- VBench's ``temporal_flickering`` score,
  ``(255 - mean |frame_t - frame_t+1|) / 255`` (1 = no flicker);
* flow warping error -- frame t+1 warped onto frame t with OpenCV DIS optical flow, mean
  squared colour error (colours in 0..1) over pixels that pass a forward-backward check.
"""

from __future__ import annotations

from pydantic import Field

from .common import SCHEMA_VERSION, Model

__all__ = ["ObjectFidelity", "QualityFigures", "RenderOutputs", "RenderReport"]


class ObjectFidelity(Model):
    id: str
    frames: int = Field(ge=0, description="Frames where the object was wholly inside the picture and measured.")
    mean_px: float | None = Field(default=None, ge=0, description="Mean centroid error, photo px.")
    max_px: float | None = Field(default=None, ge=0)
    origin_offset_px: float | None = Field(default=None, ge=0, description="Distance of the cut-out's alpha centroid "
                                           "from the track's origin at t=0 (photo px): a constant part of the error "
                                           "when physics' centre of mass is not the mask's centroid.")


class QualityFigures(Model):
    measured_on: str = Field(default="video", description="video (the decoded mp4) | frames (the composed frames)")
    motion_mean_px: float | None = Field(default=None, ge=0, description="Mean centroid error over moving objects and frames, photo px.")
    motion_max_px: float | None = Field(default=None, ge=0)
    motion: list[ObjectFidelity] = Field(default_factory=list)
    background_psnr_db: float | None = Field(default=None, description="PSNR vs the photo outside the swept region; null when nothing is static.")
    static_fraction: float = Field(default=0.0, ge=0, le=1, description="Share of the picture outside the swept region.")
    temporal_flicker: float | None = Field(default=None, le=1, description="VBench temporal_flickering score on the static region (1 = none).")
    flow_warping_error: float | None = Field(default=None, ge=0, description="Mean squared colour error (0..1 colours) after DIS-flow warping of frame t+1 onto t.")
    flow_pairs: int = Field(default=0, ge=0, description="Consecutive frame pairs the flow error was measured on.")
    ghost_max: float | None = Field(
        default=None, ge=0, le=1,
        description="GHOST: the largest share, over moved or removed objects, of the place an object left "
                    "that is still unchanged from the photo in the last frame (target <= 0.10).")
    ghosts: dict[str, float] = Field(default_factory=dict, description="Object id -> its ghost share.")
    smear_min: float | None = Field(
        default=None, ge=0,
        description="SMEAR: the lowest, over filled holes, mean |Laplacian| inside the hole over the ring "
                    "around it in the background (target >= 0.30; a blur is near 0).")
    smears: dict[str, float] = Field(default_factory=dict, description="Object id -> its hole's texture ratio.")


class RenderOutputs(Model):
    """Files written, relative to the run folder; None where not written."""

    video: str = "video.mp4"
    gif: str | None = "preview.gif"
    sheet: str | None = "sheet.png"
    frames: str | None = Field(default=None, description="Folder of frames/NNNN.png when asked for.")
    report: str = "render.json"


class RenderReport(Model):
    version: str = SCHEMA_VERSION
    outputs: RenderOutputs = Field(default_factory=RenderOutputs)
    width: int = Field(ge=1, description="Frame width, px.")
    height: int = Field(ge=1)
    video_width: int = Field(ge=2, description="mp4 width: the frame width rounded up to even (yuv420p).")
    video_height: int = Field(ge=2)
    fps: float = Field(gt=0)
    frame_count: int = Field(ge=1)
    duration_s: float = Field(ge=0)
    codec: str = "h264"
    pix_fmt: str = "yuv420p"
    gif_fps: float | None = None
    gif_frames: int | None = None
    gif_width: int | None = None
    gif_height: int | None = None
    backend: str = Field(default="opencv", description="opencv | torch")
    device: str = "cpu"
    relight: bool = True
    shadows: bool = True
    objects: list[str] = Field(default_factory=list, description="Tracked objects drawn (removed ones excluded).")
    moving: list[str] = Field(default_factory=list, description="Objects that moved in some frame.")
    bytes: dict[str, int] = Field(default_factory=dict, description="Size of each output file.")
    quality: QualityFigures | None = None
    warnings: list[str] = Field(default_factory=list)
    timings_ms: dict[str, float] = Field(default_factory=dict)
