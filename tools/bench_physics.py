"""Benchmark the layered physics: 160 steps with 5 polygon objects, and a scaling table.

    python tools/bench_physics.py            # headline case + table (markdown)
    python tools/bench_physics.py --quick    # headline case only

Headline target: 160 steps (dt 1/30, 8 sub-steps) with 5 polygon objects <= 20 ms for the time
loop (``step`` in Trajectory.timings_ms). The table runs 1..128 objects on 1..8 layers (objects
dealt round-robin to layers, falling onto a shared ground and onto each other) and prints the
median wall time of the loop and of the whole ``simulate()`` call.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from physlayer_agent.physics import simulate  # noqa: E402
from physlayer_agent.schema.plan import AnimationPlan  # noqa: E402
from physlayer_agent.schema.scene import Scene  # noqa: E402

W, H = 1024, 768


def _poly_mask(kind: int, x: int, y: int, s: int) -> np.ndarray:
    import cv2

    m = np.zeros((H, W), np.uint8)
    if kind % 3 == 0:  # L shape (two convex pieces)
        m[y:y + s, x:x + s // 3] = 255
        m[y + 2 * s // 3:y + s, x:x + s] = 255
    elif kind % 3 == 1:  # triangle
        cv2.fillPoly(m, [np.array([[x, y + s], [x + s, y + s], [x + s // 2, y]], np.int32)], 255)
    else:  # box
        m[y:y + s * 2 // 3, x:x + s] = 255
    return m


def build(n_objects: int, n_layers: int) -> tuple[Scene, dict, AnimationPlan]:
    objects, masks = [], {}
    cols = max(1, int(np.ceil(np.sqrt(n_objects * 2))))
    s = max(12, min(60, int(W / (cols * 1.6))))
    for i in range(n_objects):
        r, c = divmod(i, cols)
        x = 20 + c * int(s * 1.5) + (r % 2) * s // 3
        y = 40 + r * int(s * 1.3)
        m = _poly_mask(i, x, y, s)
        ys, xs = np.nonzero(m)
        oid = f"o{i}"
        masks[oid] = m
        layer = i % n_layers
        objects.append({"id": oid, "label": "block", "box": {"x0": int(xs.min()), "y0": int(ys.min()), "x1": int(xs.max()) + 1,
                        "y1": int(ys.max()) + 1}, "mask": f"masks/{oid}.png", "area_px": int((m > 0).sum()),
                        "centroid": {"x": float(xs.mean()), "y": float(ys.mean())}, "depth": 2.0 + 0.5 * layer,
                        "layer": layer, "material": "wood"})
    layers = [{"index": k, "depth_min": 1.75 + 0.5 * k if k else 0.0, "depth_max": 2.25 + 0.5 * k,
               "object_ids": [o["id"] for o in objects if o["layer"] == k]} for k in range(n_layers)]
    layers[-1]["depth_max"] = 1e6
    scene = Scene.model_validate({
        "image": {"path": "image.png", "width": W, "height": H},
        "camera": {"focal_px": 800.0, "horizon_row": 200.0},
        "objects": objects, "layers": layers,
        "supports": [{"id": "ground", "kind": "ground", "segment": {"a": {"x": -100, "y": H - 20}, "b": {"x": W + 100, "y": H - 20}}}],
    })
    plan = AnimationPlan.model_validate({
        "task_type": "control", "targets": ["o0"], "simulation": {"bounds": True},
        "control": {"actions": [{"object_id": "o0", "kind": "impulse", "vector": {"x": 1.0, "y": -1.0, "z": 0}}]},
    })
    return scene, masks, plan


def measure(n_objects: int, n_layers: int, repeat: int) -> tuple[float, float, float]:
    scene, masks, plan = build(n_objects, n_layers)
    simulate(scene, plan, masks)  # warm-up: imports, schema validators
    loops, totals, builds = [], [], []
    for _ in range(repeat):
        t = time.perf_counter()
        traj = simulate(scene, plan, masks).trajectory
        totals.append((time.perf_counter() - t) * 1000)
        loops.append(traj.timings_ms["step"])
        builds.append(traj.timings_ms["prepare"] + traj.timings_ms["build"])
    return statistics.median(loops), statistics.median(totals), statistics.median(builds)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="headline case only")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    loop, total, setup = measure(5, 1, args.repeat)
    verdict = "meets" if loop <= 20.0 else "misses"
    print(f"headline: 160 steps, 5 polygon objects: loop {loop:.1f} ms (target <= 20 ms: {verdict}), "
          f"simulate() total {total:.1f} ms (of which masks -> shapes + world {setup:.1f} ms)")
    if args.quick:
        return 0
    sizes, layer_counts = [1, 2, 4, 8, 16, 32, 64, 128], [1, 2, 4, 8]
    print()
    print("160 steps x 8 sub-steps; loop / whole simulate() in ms (median of %d)" % max(1, args.repeat // 2))
    print()
    print("| objects | " + " | ".join(f"{k} layer{'s' if k > 1 else ''}" for k in layer_counts) + " |")
    print("|---:|" + "---:|" * len(layer_counts))
    for n in sizes:
        cells = []
        for k in layer_counts:
            lp, tt, _ = measure(n, k, max(1, args.repeat // 2))
            cells.append(f"{lp:.0f} / {tt:.0f}")
        print(f"| {n} | " + " | ".join(cells) + " |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
