"""sheet.png: keyframes side by side with each moving object's trajectory drawn on them.

On every tile the whole path is drawn thin, the part travelled so far thick, and the
object's position at that keyframe as a dot, so a reader sees at once where things went.
"""

from __future__ import annotations

import numpy as np

__all__ = ["keyframe_indices", "contact_sheet", "PALETTE"]

PALETTE = [(255, 64, 64), (64, 160, 255), (255, 200, 0), (80, 220, 100), (220, 90, 255), (0, 220, 220),
           (255, 140, 40), (255, 255, 255)]


def keyframe_indices(n: int, k: int = 5) -> list[int]:
    if n <= k:
        return list(range(n))
    return sorted(set(np.linspace(0, n - 1, k).round().astype(int).tolist()))


def contact_sheet(keyframes: dict[int, np.ndarray], times: list[float], paths: dict[str, np.ndarray],
                  tile: int = 320, title: str = "") -> np.ndarray:
    """``paths``: id -> (n_frames x 2) output-px positions (NaN where absent)."""
    import cv2

    idx = sorted(keyframes)
    h0, w0 = next(iter(keyframes.values())).shape[:2]
    s = min(1.0, tile / max(w0, h0))
    tw, th = max(1, round(w0 * s)), max(1, round(h0 * s))
    bar = 22
    tiles = []
    for i in idx:
        img = cv2.resize(keyframes[i], (tw, th), interpolation=cv2.INTER_AREA) if s < 1 else keyframes[i].copy()
        for j, (oid, pts) in enumerate(paths.items()):
            col = PALETTE[j % len(PALETTE)]
            p = (pts + 0.5) * s - 0.5
            ok = np.isfinite(p).all(1)
            full = np.round(p[ok] * 16).astype(np.int32)
            if len(full) > 1:
                cv2.polylines(img, [full], False, col, 1, cv2.LINE_AA, 4)
            done = np.round(p[: i + 1][ok[: i + 1]] * 16).astype(np.int32)
            if len(done) > 1:
                cv2.polylines(img, [done], False, col, 2, cv2.LINE_AA, 4)
            if i < len(p) and ok[i]:
                c = tuple(int(v) for v in np.round(p[i] * 16))
                cv2.circle(img, c, 4 * 16, col, -1, cv2.LINE_AA, 4)
                cv2.circle(img, c, 4 * 16, (0, 0, 0), 1, cv2.LINE_AA, 4)
        label = np.full((bar, tw, 3), 24, np.uint8)
        cv2.putText(label, f"frame {i}  t={times[i]:.2f}s", (6, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45,
                    (235, 235, 235), 1, cv2.LINE_AA)
        tiles.append(np.vstack([label, img]))
    gap = np.full((th + bar, 4, 3), 24, np.uint8)
    row = tiles[0]
    for t in tiles[1:]:
        row = np.hstack([row, gap, t])
    legend = np.full((bar, row.shape[1], 3), 24, np.uint8)
    x = 6
    for j, oid in enumerate(paths):
        col = PALETTE[j % len(PALETTE)]
        cv2.rectangle(legend, (x, 6), (x + 10, 16), col, -1)
        cv2.putText(legend, oid, (x + 14, 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (235, 235, 235), 1, cv2.LINE_AA)
        x += 24 + 9 * len(oid)
    if title:
        cv2.putText(legend, title, (max(x + 10, 6), 16), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (180, 180, 180), 1,
                    cv2.LINE_AA)
    return np.vstack([row, legend])
