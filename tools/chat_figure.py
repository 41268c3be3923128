"""The README's chat figure: one conversation on scikit-image's coffee photo, turn by turn.

Runs ``physlayer animate`` and then each follow-up through ``physlayer refine`` (the CLI
itself, in this process), exactly as the README shows them, and draws every turn's video as
a row of frames taken where the motion happens (0 to 1 s), labelled with what was said and
how it was read. Also writes an animated GIF of the turns side by side.

    python tools/chat_figure.py                     # docs/images/chat_coffee.jpg + chat_coffee.gif
    python tools/chat_figure.py -o /tmp/chat --keep # elsewhere; keep the run folder
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

OBJECTS = ["cup=170,15,415,305", "saucer=75,90,485,392"]  # the boxes of tests/data/real_scenes.yaml
FIRST = "push the cup to the left"
FOLLOW_UPS = ["slower", "the other way", "a bit further", "undo", "also drop a tennis ball on the saucer"]
TIMES = (0.0, 0.1, 0.2, 0.35, 0.5, 1.0)  # s: where a push happens
TILE_W = 220
GIF_TURNS = (1, 2, 3, 6)  # the turns the GIF plays side by side
GIF_FPS, GIF_S = 10, 2.0


def _frames(video: Path) -> list:
    import imageio.v3 as iio

    return list(iio.imiter(video))


def _label(img, text: str, scale: float = 0.45):
    import cv2

    out = img.copy()
    width = cv2.getTextSize(text, cv2.FONT_HERSHEY_SIMPLEX, scale, 1)[0][0]
    scale = min(scale, scale * (out.shape[1] - 8) / max(width, 1))  # the whole label, smaller if need be
    cv2.rectangle(out, (0, 0), (out.shape[1], 18), (20, 20, 20), -1)
    cv2.putText(out, text, (4, 13), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, cv2.LINE_AA)
    return out


def _row(frames: list, fps: float, heading: str):
    import cv2
    import numpy as np

    tiles = []
    for t in TIMES:
        f = frames[min(len(frames) - 1, round(t * fps))]
        h = round(f.shape[0] * TILE_W / f.shape[1])
        tiles.append(_label(cv2.resize(f, (TILE_W, h), interpolation=cv2.INTER_AREA), f"t={t:.2f}s", 0.4))
    row = np.hstack([np.pad(t, ((0, 0), (0, 3), (0, 0)), constant_values=255) for t in tiles])
    band = np.full((22, row.shape[1], 3), 255, np.uint8)
    cv2.putText(band, heading, (4, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (0, 0, 0), 1, cv2.LINE_AA)
    return np.vstack([band, row])


def _run(run: Path) -> list[dict]:
    import skimage.data

    from physlayer_agent.cli import main
    from physlayer_agent.imageio import encode_image

    photo = run.parent / "coffee.png"
    photo.write_bytes(encode_image(skimage.data.coffee(), ".png"))
    args = ["animate", str(photo), FIRST, "--view", "top", "-o", str(run), "--quiet"]
    for o in OBJECTS:
        args += ["--object", o]
    codes = [main(args)]
    codes += [main(["refine", str(run), text, "--quiet"]) for text in FOLLOW_UPS]
    if any(c not in (0, 3) for c in codes):
        raise SystemExit(f"a turn was refused: exit codes {codes}")
    return json.loads((run / "conversation.json").read_text())["turns"]


def build(out: Path, keep: bool) -> list[Path]:
    import imageio.v3 as iio
    import numpy as np

    work = Path(tempfile.mkdtemp(prefix="chat-"))
    run = work / "run"
    turns = _run(run)
    rows, clips = [], {}
    for turn in turns:
        folder = run / turn["folder"]
        fps = json.loads((folder / "render.json").read_text()).get("fps") or 30.0
        frames = _frames(folder / "video.mp4")
        said = "first instruction" if turn["number"] == 1 else turn["read_as"]
        rows.append(_row(frames, fps, f"turn {turn['number']}: \"{turn['instruction']}\"  ->  {said}"))
        clips[turn["number"]] = (frames, fps)
    out.mkdir(parents=True, exist_ok=True)
    strip = out / "chat_coffee.jpg"
    iio.imwrite(strip, np.vstack(rows), quality=85)
    gif = out / "chat_coffee.gif"
    iio.imwrite(gif, _gif_frames(clips, turns), duration=1000 / GIF_FPS, loop=0)
    if keep:
        print(f"run folder: {run}")
    else:
        shutil.rmtree(work, ignore_errors=True)
    return [strip, gif]


def _gif_frames(clips: dict, turns: list[dict]) -> list:
    import cv2
    import numpy as np

    w = 200
    said = {t["number"]: t["instruction"] for t in turns}
    out = []
    for i in range(round(GIF_S * GIF_FPS)):
        tiles = []
        for n in GIF_TURNS:
            frames, fps = clips[n]
            f = frames[min(len(frames) - 1, round(i / GIF_FPS * fps))]
            f = cv2.resize(f, (w, round(f.shape[0] * w / f.shape[1])), interpolation=cv2.INTER_AREA)
            tiles.append(_label(f, f"{n}: {said[n]}", 0.33))
        out.append(np.hstack(tiles))
    return out


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("-o", "--out", type=Path, default=ROOT / "docs" / "images")
    p.add_argument("--keep", action="store_true", help="keep the run folder (its path is printed)")
    args = p.parse_args()
    for path in build(args.out, args.keep):
        print(f"{path} ({path.stat().st_size // 1024} KB)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
