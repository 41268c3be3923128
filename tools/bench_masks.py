"""Benchmark: masks and fills on real photos against hand-drawn truth.

1. Joint segmentation from boxes (the tight box plus 5%) of the 26 hand-drawn objects on 8
   photos (tests/data/ground_truth.json): IoU outside a 2 px band along the drawn outline,
   against the box's own IoU. Targets: mean >= 0.92, none below 0.80, each >= its box.
2. Fills of 22 object-shaped holes cut into background regions (tests/_holes.py): PSNR and
   SSIM over the hole, and the smear figure (mean |Laplacian| inside over the ring around),
   for the default fill, Telea and xphoto shift-map. Targets: default - Telea >= 6 dB on holes
   that cross a straight edge, >= 2 dB overall.

    python tools/bench_masks.py [--sheet docs/images/fills.png]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))


def iou_table() -> list[tuple[str, str, float, float]]:
    import _ground_truth as G

    from physlayer_agent.perception.joint import segment_objects
    from physlayer_agent.perception.options import ObjectHint

    rows = []
    print("| photo | object | IoU | box IoU |\n|---|---|---:|---:|")
    for name, objs in G.load().items():
        rgb = G.photo(name)
        truth = G.masks_of(name, objs, rgb.shape[:2])
        boxes = {k: G.truth_box(m) for k, m in truth.items()}
        t = time.perf_counter()
        segs = segment_objects(rgb, [ObjectHint(k, box=b) for k, b in boxes.items()])
        dt = time.perf_counter() - t
        for (k, m), s in zip(truth.items(), segs, strict=True):
            rows.append((name, k, G.banded_iou(s.mask, m), G.banded_iou(G.box_mask(boxes[k], m.shape), m)))
            print(f"| {name} | {k} | {rows[-1][2]:.3f} | {rows[-1][3]:.3f} |")
        print(f"|  | *{len(truth)} objects segmented in {dt * 1000:.0f} ms* |  |  |")
    ious = np.array([r[2] for r in rows])
    box = np.array([r[3] for r in rows])
    print(f"\nmean IoU {ious.mean():.3f} (target 0.92), min {ious.min():.3f} (target 0.80), "
          f"at or above the box {(ious >= box).sum()}/{len(ious)}; box mean {box.mean():.3f}")
    return rows


def fill_table(sheet: str | None) -> None:
    import _ground_truth as G
    from _holes import HOLES, hole_for, psnr, ssim

    from physlayer_agent.perception.inpaint import inpaint
    from physlayer_agent.synthesis.quality import smear_ratio

    methods = ["patch", "telea", "shiftmap"]
    res = {m: [] for m in methods}
    times = {m: 0.0 for m in methods}
    tiles = []
    edge = np.array([h[5] for h in HOLES])
    for photo, src, cx, cy, size, _ in HOLES:
        rgb = G.photo(photo)
        hole = hole_for(rgb.shape[:2], src, cx, cy, size)
        row = [_tile(rgb, hole, cx, cy, outline=True)]
        for m in methods:
            t = time.perf_counter()
            out = inpaint(rgb, hole, m)
            times[m] += time.perf_counter() - t
            res[m].append((psnr(out, rgb, hole), ssim(out, rgb, hole), smear_ratio(out, hole) or 0.0))
            if m != "shiftmap":
                row.append(_tile(out, hole, cx, cy, label=f"{m} {res[m][-1][0]:.1f} dB"))
        tiles.append(np.hstack(row))
    print("\n| method | PSNR all | PSNR edge holes | SSIM all | smear mean (min) | ms per hole |")
    print("|---|---:|---:|---:|---:|---:|")
    for m in methods:
        r = np.array(res[m])
        print(f"| {m} | {r[:, 0].mean():.1f} | {r[edge, 0].mean():.1f} | {r[:, 1].mean():.3f} | "
              f"{r[:, 2].mean():.2f} ({r[:, 2].min():.2f}) | {times[m] / len(HOLES) * 1000:.0f} |")
    d = np.array(res["patch"])[:, 0] - np.array(res["telea"])[:, 0]
    print(f"\ndefault - Telea: {d.mean():+.1f} dB overall (target +2), {d[edge].mean():+.1f} dB on the "
          f"{edge.sum()} holes crossing a straight edge (target +6)")
    if sheet:
        _write_sheet(tiles, sheet)


def _tile(img: np.ndarray, hole: np.ndarray, cx: float, cy: float, outline: bool = False,
          label: str = "") -> np.ndarray:
    import cv2

    r = 40
    h, w = hole.shape
    x0, y0 = int(min(max(0, cx - r), w - 2 * r)), int(min(max(0, cy - r), h - 2 * r))
    c = img[y0:y0 + 2 * r, x0:x0 + 2 * r].copy()
    if outline:
        part = hole[y0:y0 + 2 * r, x0:x0 + 2 * r].astype(np.uint8)
        cs, _ = cv2.findContours(part, cv2.RETR_LIST, cv2.CHAIN_APPROX_NONE)
        cv2.drawContours(c, cs, -1, (0, 255, 0), 1)
    c = cv2.resize(c, (96, 96), interpolation=cv2.INTER_NEAREST)
    if label:
        cv2.putText(c, label, (2, 10), cv2.FONT_HERSHEY_PLAIN, 0.7, (255, 255, 0), 1)
    return c


def _write_sheet(tiles: list[np.ndarray], path: str) -> None:
    """Before (hole outlined) / default / Telea, for the first 12 holes, in two columns."""
    half = tiles[:12]
    left, right = np.vstack(half[:6]), np.vstack(half[6:12])
    gap = np.zeros((left.shape[0], 6, 3), np.uint8)
    from PIL import Image

    Path(path).parent.mkdir(parents=True, exist_ok=True)
    # A 128-colour palette keeps the sheet small enough for the repository.
    Image.fromarray(np.hstack([left, gap, right])).quantize(128, dither=Image.Dither.NONE).save(path, optimize=True)
    print(f"\nsheet: {path}")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sheet", help="write a before/after sheet of the fills (PNG)")
    args = ap.parse_args(argv)
    rows = iou_table()
    fill_table(args.sheet)
    ious = np.array([r[2] for r in rows])
    return 0 if ious.mean() >= 0.92 and ious.min() >= 0.80 else 1


if __name__ == "__main__":
    sys.exit(main())
