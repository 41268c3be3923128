"""Encoding through imageio-ffmpeg's bundled ffmpeg, fed raw RGB frames through a pipe.

* video.mp4: H.264 (libx264), yuv420p (plays everywhere), ``+faststart``. yuv420p needs even
  sides, so an odd-sized frame is padded by repeating its last row/column.
* preview.gif: one shared palette for the whole clip (``palettegen`` over every frame, then
  ``paletteuse``): far faster than a palette per frame and no palette flicker. A preview:
  at most ``gif_size`` px and ``gif_fps`` frames per second (every k-th frame; the default
  10 fps gives whole-centisecond frame times, which is all GIF can store).

The encoders run in their own processes while Python composes the next frame, so encoding
overlaps composition. Each writes to a temporary file renamed into place only on success.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

import numpy as np

from ..errors import PhysLayerError, UserError

__all__ = ["FfmpegPipe", "Mp4Writer", "GifWriter", "Background", "gif_plan", "probe_video", "probe_gif", "ffmpeg_exe"]


def ffmpeg_exe() -> str:
    import imageio_ffmpeg

    return imageio_ffmpeg.get_ffmpeg_exe()


def _rate(fps: float) -> str:
    return f"{fps:.6g}"


def _threads(args: list[str]) -> list[str]:
    """``-threads N`` before the output file when a batch worker pins its threads."""
    import os

    n = os.environ.get("PHYSLAYER_FFMPEG_THREADS", "")
    return [*args[:-1], "-threads", n, args[-1]] if n.isdigit() and args else args


class FfmpegPipe:
    def __init__(self, args: list[str], what: str):
        self.what = what
        try:
            self.proc = subprocess.Popen([ffmpeg_exe(), "-nostdin", "-y", "-loglevel", "error", *_threads(args)],
                                         stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        except OSError as e:
            raise PhysLayerError(f"cannot start ffmpeg for {what}: {e}") from e

    def write(self, data) -> None:
        try:
            self.proc.stdin.write(data)
        except (BrokenPipeError, OSError):
            self._fail()

    def close(self) -> None:
        try:
            self.proc.stdin.close()
        except OSError:
            pass
        rc = self.proc.wait()
        if rc != 0:
            self._fail()

    def abort(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()

    def _fail(self):
        self.abort()
        err = (self.proc.stderr.read() or b"").decode("utf-8", "replace").strip()[-800:]
        raise PhysLayerError(f"ffmpeg failed writing {self.what}: {err or 'no message'}")


class Mp4Writer:
    def __init__(self, path: Path, width: int, height: int, fps: float, crf: int = 18, preset: str = "ultrafast"):
        self.width, self.height = width, height
        self.vw, self.vh = width + width % 2, height + height % 2
        self.pipe = FfmpegPipe(["-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{width}x{height}",
                                "-r", _rate(fps), "-i", "-", "-an", "-c:v", "libx264", "-preset", preset,
                                "-crf", str(crf), "-pix_fmt", "yuv420p",
                                # pad odd sides by repeating the edge (a filter, so frames stay exact)
                                "-vf", f"pad={self.vw}:{self.vh}:0:0,fillborders=right={self.vw - width}:"
                                f"bottom={self.vh - height}:mode=smear" if (self.vw, self.vh) != (width, height)
                                else "null",
                                "-movflags", "+faststart", "-f", "mp4", str(path)], "video.mp4")

    def write(self, frame: np.ndarray) -> None:
        self.pipe.write(memoryview(np.ascontiguousarray(frame)))  # no copy into bytes

    def close(self) -> None:
        self.pipe.close()

    def abort(self) -> None:
        self.pipe.abort()


class Background:
    """Feeds a writer from its own thread, so composing the next frame does not wait while
    a pipe is full (the write blocks in the OS, without the GIL). Errors surface on the
    next ``write`` or on ``close``."""

    def __init__(self, writer, depth: int = 8):
        import queue
        import threading

        self.writer = writer
        self._q: queue.Queue = queue.Queue(maxsize=depth)
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="physlayer-encode", daemon=True)
        self._thread.start()

    def __getattr__(self, name):  # gw, gh, fps, frames of the wrapped writer
        return getattr(self.writer, name)

    def _run(self) -> None:
        while True:
            frame = self._q.get()
            if frame is None:
                break
            if self._error is None:
                try:
                    self.writer.write(frame)
                except BaseException as e:  # kept for the caller's thread
                    self._error = e
        if self._error is None:  # the final encode runs here too, so the caller can still stop it
            try:
                self.writer.close()
            except BaseException as e:
                self._error = e

    def write(self, frame: np.ndarray) -> None:
        if self._error is not None:
            raise self._error
        self._q.put(frame)

    def close(self, poll=None) -> None:
        """Finish the video. ``poll()`` is called while waiting for the encoder; it may raise
        (a cancelled request), and the caller then aborts the writer."""
        self._q.put(None)
        while self._thread.is_alive():
            self._thread.join(0.05)
            if poll is not None and self._thread.is_alive():
                poll()
        if self._error is not None:
            raise self._error

    def abort(self) -> None:
        self._error = self._error or PhysLayerError("aborted")
        self.writer.abort()  # unblocks a write stuck on a full pipe
        self._q.put(None)
        self._thread.join(timeout=5)


def gif_plan(width: int, height: int, fps: float, gif_size: int, gif_fps: float) -> tuple[int, int, int, float]:
    """(gif width, gif height, frame step, gif fps)."""
    s = min(1.0, gif_size / max(width, height))
    step = max(1, math.ceil(fps / gif_fps - 1e-9))
    return max(1, round(width * s)), max(1, round(height * s)), step, fps / step


class GifWriter:
    def __init__(self, path: Path, width: int, height: int, fps: float, gif_size: int = 256, gif_fps: float = 10.0):
        self.gw, self.gh, self.step, self.fps = gif_plan(width, height, fps, gif_size, gif_fps)
        self.frames = 0
        self._i = 0
        self._scale = (self.gw, self.gh) != (width, height)
        graph = ("split[a][b];[a]palettegen=max_colors=256:stats_mode=full[p];"
                 "[b][p]paletteuse=dither=bayer:bayer_scale=3:diff_mode=rectangle")
        self.pipe = FfmpegPipe(["-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{self.gw}x{self.gh}",
                                "-r", _rate(self.fps), "-i", "-", "-filter_complex", graph, "-loop", "0",
                                "-f", "gif", str(path)], "preview.gif")

    def write(self, frame: np.ndarray) -> None:
        if self._i % self.step == 0:
            if self._scale:  # shrink here: less to pipe, and INTER_AREA is cheap
                import cv2

                frame = cv2.resize(frame, (self.gw, self.gh), interpolation=cv2.INTER_AREA)
            self.pipe.write(memoryview(np.ascontiguousarray(frame)))
            self.frames += 1
        self._i += 1

    def close(self) -> None:
        self.pipe.close()

    def abort(self) -> None:
        self.pipe.abort()


def probe_video(path: str | Path, decode: bool = True) -> dict:
    """Codec, pixel format, size, fps and (decoding every frame) the frame count of a video."""
    import imageio_ffmpeg

    p = Path(path)
    if not p.is_file():
        raise UserError(f"{p}: no such video")
    gen = imageio_ffmpeg.read_frames(str(p))
    meta = next(gen)
    n = 0
    if decode:
        for _ in gen:  # imageio reports n_images=inf for mp4: count by decoding
            n += 1
    gen.close()
    err = subprocess.run([ffmpeg_exe(), "-hide_banner", "-i", str(p)], capture_output=True, text=True).stderr
    line = next((ln for ln in err.splitlines() if "Video:" in ln), "")
    codec = line.split("Video:")[1].split()[0].strip(",") if line else meta.get("codec", "")
    pix = "yuv420p" if "yuv420p" in line else meta.get("pix_fmt", "").split("(")[0]
    return {"codec": codec, "pix_fmt": pix, "size": tuple(meta["size"]), "fps": float(meta["fps"]),
            "frames": n, "duration_s": float(meta.get("duration") or 0.0)}


def probe_gif(path: str | Path) -> dict:
    from PIL import Image

    with Image.open(path) as im:
        durations = []
        for i in range(im.n_frames):
            im.seek(i)
            durations.append(im.info.get("duration", 0))
        return {"format": im.format, "size": im.size, "frames": im.n_frames, "durations_ms": durations,
                "loop": im.info.get("loop")}
