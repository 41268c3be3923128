"""scene_sheet.png: one picture to check an analysis at a glance.

Left: the photo with every mask tinted by its layer, outlines, ids, the surfaces, the
support graph (an arrow from each object to what holds it; airborne / held marks) and the
estimated horizon (dashed when it lies outside the picture, with its row written).
Middle: the depth map (near = bright). Right: the inpainted background.
"""

from __future__ import annotations

import numpy as np

from ..schema.scene import Scene

__all__ = ["LAYER_COLOURS", "scene_sheet"]

LAYER_COLOURS = [(230, 60, 60), (60, 160, 230), (80, 200, 90), (240, 190, 40), (180, 90, 220), (40, 200, 200),
                 (240, 120, 180), (150, 150, 150)]
_SUPPORT_COLOURS = {"floor": (255, 255, 0), "ground": (255, 255, 0), "table": (255, 140, 0), "shelf": (255, 140, 0),
                    "wall": (0, 255, 255),
                    "frame": (160, 160, 160), "edge": (255, 0, 255)}


def _base(o) -> tuple[float, float]:
    return o.centroid.x, o.box.y1


def _draw_support_graph(over: np.ndarray, scene: Scene, s: float) -> None:
    """What holds what: a white arrow from each object's base to each holder (an object's
    centre, or the surface right under it); 'airborne' where nothing does, '[held]' for an
    object the t=0 settle holds still."""
    import cv2

    objs = {o.id: o for o in scene.objects}
    surfs = {x.id: x for x in scene.surfaces}
    for o in scene.objects:
        bx, by = _base(o)
        start = (int(bx * s), int(by * s))
        for hid in o.held_by:
            if hid in objs:
                end = (int(objs[hid].centroid.x * s), int(objs[hid].centroid.y * s))
            elif hid in surfs:
                sf = surfs[hid]
                lo, hi = sorted((sf.segment.a.x, sf.segment.b.x))
                x = min(max(bx, lo), hi)
                y = sf.y_at(x)
                end = (int(x * s), int((y if y is not None else by) * s) + 6)
            else:
                continue
            cv2.arrowedLine(over, start, end, (0, 0, 0), 3, cv2.LINE_AA, tipLength=0.25)
            cv2.arrowedLine(over, start, end, (255, 255, 255), 1, cv2.LINE_AA, tipLength=0.25)
        note = ("airborne " if not o.held_by and scene.view == "side" else "") + ("[held]" if o.held_static else "")
        if note:
            org = (int(o.box.x0 * s), min(over.shape[0] - 4, int(by * s) + 12))
            cv2.putText(over, note, org, cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 3, cv2.LINE_AA)
            cv2.putText(over, note, org, cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 230, 80), 1, cv2.LINE_AA)


def scene_sheet(rgb: np.ndarray, scene: Scene, masks: dict[str, np.ndarray], depth: np.ndarray,
                background: np.ndarray, panel_side: int = 384) -> np.ndarray:
    import cv2

    h, w = rgb.shape[:2]
    s = min(1.0, panel_side / max(h, w))
    pw, ph = max(1, round(w * s)), max(1, round(h * s))

    def small(a, interp=cv2.INTER_AREA):
        return cv2.resize(a, (pw, ph), interpolation=interp) if s < 1 else a.copy()

    over = small(rgb).astype(np.float32)
    for o in scene.objects:
        m = masks.get(o.id)
        if m is None:
            continue
        ms = small(m.astype(np.uint8), cv2.INTER_NEAREST).astype(bool)
        col = np.array(LAYER_COLOURS[o.layer % len(LAYER_COLOURS)], np.float32)
        over[ms] = 0.55 * over[ms] + 0.45 * col
    over = over.astype(np.uint8)
    for o in scene.objects:
        m = masks.get(o.id)
        if m is None:
            continue
        ms = small(m.astype(np.uint8), cv2.INTER_NEAREST)
        cs, _ = cv2.findContours(ms, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
        col = LAYER_COLOURS[o.layer % len(LAYER_COLOURS)]
        cv2.drawContours(over, cs, -1, col, 1)
        org = (int(o.box.x0 * s), max(10, int(o.box.y0 * s) - 3))
        cv2.putText(over, f"{o.id} L{o.layer}", org, cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 3, cv2.LINE_AA)
        cv2.putText(over, f"{o.id} L{o.layer}", org, cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    for sp in scene.surfaces:
        a = (int(round(sp.segment.a.x * s)), int(round(sp.segment.a.y * s)))
        b = (int(round(sp.segment.b.x * s)), int(round(sp.segment.b.y * s)))
        a = (min(max(a[0], 0), pw - 1), min(max(a[1], 0), ph - 1))
        b = (min(max(b[0], 0), pw - 1), min(max(b[1], 0), ph - 1))
        cv2.line(over, a, b, _SUPPORT_COLOURS.get(sp.kind, (255, 255, 255)), 2)
    _draw_support_graph(over, scene, s)
    hr = scene.camera.horizon_row * s
    label = f"horizon {scene.camera.horizon_row:.0f} ({scene.camera.horizon_source})"
    if 0 <= hr < ph:
        for x in range(0, pw, 12):
            cv2.line(over, (x, int(hr)), (min(pw - 1, x + 7), int(hr)), (255, 0, 255), 1)
        cv2.putText(over, label, (4, max(10, int(hr) - 4)), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 0, 255), 1, cv2.LINE_AA)
    else:
        cv2.putText(over, label, (4, 12 if hr < 0 else ph - 4), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 0, 255), 1, cv2.LINE_AA)

    d = small(depth.astype(np.float32), cv2.INTER_LINEAR)
    inv = 1.0 / np.maximum(d, 1e-6)
    lo, hi = np.percentile(inv, [1, 99])
    dn = (np.clip((inv - lo) / max(hi - lo, 1e-9), 0, 1) * 255).astype(np.uint8)
    dcol = cv2.cvtColor(cv2.applyColorMap(dn, cv2.COLORMAP_INFERNO), cv2.COLOR_BGR2RGB)
    cv2.putText(dcol, f"depth ({scene.depth_source})", (4, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    bg = small(background)
    cv2.putText(bg, "background", (4, 12), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
    gap = np.full((ph, 4, 3), 255, np.uint8)
    return np.concatenate([over, gap, dcol, gap, bg], axis=1)
