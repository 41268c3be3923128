"""Reference trajectories from PhysGen's own, unmodified simulation (writes tests/data/physgen_reference.json).

This script fetches nothing and ships none of PhysGen's code. It documents, and automates,
how the committed numbers were made:

1. Get PhysGen's public repository (stevenlsw/physgen) into a folder OUTSIDE this repository,
   e.g. ``/tmp/physgen_ref`` (only ``simulation/animate.py``, ``animate_utils.py`` and
   ``sim_utils.py`` are used, unmodified).
2. Make a Python with what they import: ``python -m venv /tmp/pgvenv`` and
   ``/tmp/pgvenv/bin/pip install pymunk torch kornia omegaconf imantics pygame matplotlib opencv-python-headless``
   (2026-12-16: pymunk 7.4.0, kornia 0.9.2, imantics 0.1.12, pygame 2.6.1, omegaconf 2.4).
3. ``python tools/physgen_reference.py --physgen /tmp/physgen_ref --python /tmp/pgvenv/bin/python``

For each scene of ``tests/_physgen_scenes.py`` it writes the PhysGen folder, runs PhysGen's
``simulation/animate.py --config <scene>/sim.yaml`` as its README says (the physics and its
composite video), and, with the same unmodified ``AnimateUni`` class, reads the state at t=0
(before ``run``). PhysGen records, per step, each object's ``(center, angle)``: the mean of a
polygon's hull vertices or a circle's centre. The file stores, per object and step (0..N),
where that transform takes the object's initial *mask centroid* (the point PhysGen's renderer
warps about), ``c(t) = center(t) + R(angle(t)) (c_mask - center(0))``, and the angle.

Then ``python tools/physgen_reference.py --compare`` prints, per scene, the mean and maximum
distance between those points and the same points of ``physlayer import-physgen`` +
``simulate`` (every step), which is what tests/test_physgen_reference.py asserts.
"""

from __future__ import annotations

import argparse
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT))

OUT = ROOT / "tests" / "data" / "physgen_reference.json"

# Runs inside PhysGen's simulation/ folder with its interpreter: PhysGen's main() as its
# __main__ block calls it, then the t=0 state from the same class. Only PhysGen's code moves things.
DRIVER = r"""
import json, os, pickle, sys
sys.path.insert(0, os.getcwd())  # PhysGen's simulation/ folder
import numpy as np
from omegaconf import OmegaConf
import animate
from sim_utils import list_to_numpy

config_path, data_root, save_root, out = sys.argv[1:5]
config = list_to_numpy(OmegaConf.load(config_path))
animate.main(config, data_root=data_root, save_root=save_root)
anim = animate.AnimateUni(mask_path=f"{data_root}/{config.cat}/mask.png", save_dir=f"{save_root}/t0",
                          obj_info=config.obj_info, edge_list=config.edge_list, init_velocity=config.init_velocity,
                          init_acc=config.init_acc, num_steps=config.num_steps, gravity=config.gravity,
                          ground_elasticity=getattr(config, "ground_elasticity", 0),
                          ground_friction=getattr(config, "ground_friction", 1), size=config.size, display=False)
with open(f"{save_root}/{config.cat.lower()}/history.pkl", "rb") as f:
    history = pickle.load(f)
def pack(state):
    return {str(k): [float(c[0]), float(c[1]), float(a)] for k, (c, a) in state.items()}
json.dump({"t0": pack(anim.get_transform()), "history": [pack(s) for s in history]}, open(out, "w"))
"""


def run_physgen(name: str, physgen: Path, python: str, work: Path) -> dict:
    from _physgen_scenes import write_scene

    data = work / "data"
    folder = write_scene(name, data)
    driver = work / "driver.py"
    driver.write_text(DRIVER)
    out = work / f"{name}.json"
    subprocess.run(
        [python, str(driver), str(folder / "sim.yaml"), str(data), str(work / "outputs"), str(out)],
        cwd=physgen / "simulation",
        check=True,
    )
    return {"folder": folder, **json.loads(out.read_text())}


def centroid_tracks(mask: np.ndarray, t0: dict, history: list[dict]) -> dict[str, dict]:
    """Per object: the initial mask centroid carried by PhysGen's (center, angle) per step."""
    out = {}
    for key, (cx0, cy0, _) in t0.items():
        ys, xs = np.nonzero(mask == int(key))
        mx, my = float(xs.mean()), float(ys.mean())
        pts, angles = [[mx, my]], [0.0]
        for state in history:
            cx, cy, a = state[key]
            c, s = math.cos(a), math.sin(a)
            dx, dy = mx - cx0, my - cy0
            pts.append([round(cx + c * dx - s * dy, 4), round(cy + s * dx + c * dy, 4)])
            angles.append(round(a, 6))
        out[key] = {"centroid": pts, "angle": angles}
    return out


def make(args) -> None:
    import cv2
    import yaml
    from _physgen_scenes import SCENES

    physgen = Path(args.physgen).resolve()
    if not (physgen / "simulation" / "animate.py").is_file():
        sys.exit(f"{physgen}: no simulation/animate.py (give a local copy of PhysGen's repository)")
    ref: dict = {
        "source": "stevenlsw/physgen simulation/animate.py, unmodified; see tools/physgen_reference.py",
        "point": "initial mask centroid carried by PhysGen's per-step (center, angle)",
        "scenes": {},
    }
    for name in args.scenes or SCENES:
        with tempfile.TemporaryDirectory() as tmp:
            res = run_physgen(name, physgen, args.python, Path(tmp))
            mask = cv2.imread(str(res["folder"] / "mask.png"), cv2.IMREAD_UNCHANGED)
            sim = yaml.safe_load((res["folder"] / "sim.yaml").read_text())
        ref["scenes"][name] = {
            "num_steps": sim["num_steps"],
            "dt": 1 / 60,
            "objects": centroid_tracks(mask, res["t0"], res["history"]),
        }
        print(f"{name}: {len(res['history'])} steps, {len(res['t0'])} objects")
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text(json.dumps(ref, separators=(",", ":")) + "\n")
    print(f"wrote {OUT}")


def compare(args) -> None:
    sys.path.insert(0, str(ROOT / "tests"))
    from physgen_compare import errors

    ref = json.loads(OUT.read_text())
    for name in args.scenes or list(ref["scenes"]):
        with tempfile.TemporaryDirectory() as tmp:
            per = errors(name, ref["scenes"][name], Path(tmp), substeps=args.substeps)
        mean = float(np.mean([e for v in per.values() for e in v]))
        worst = max(per, key=lambda k: float(np.mean(per[k])))
        print(
            f"{name:9s} mean {mean:9.5f} px  max {max(max(v) for v in per.values()):9.5f} px  "
            f"worst object {worst} (mean {np.mean(per[worst]):.5f} px)"
        )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--physgen", help="local copy of PhysGen's repository (make the reference)")
    p.add_argument("--python", default=sys.executable, help="interpreter with PhysGen's dependencies")
    p.add_argument("--compare", action="store_true", help="compare our import against the committed reference")
    p.add_argument("--substeps", type=int, default=None, help="with --compare: sub-steps (default: the import's)")
    p.add_argument("scenes", nargs="*", help="scene names (default: all)")
    args = p.parse_args()
    if args.compare:
        compare(args)
    elif args.physgen:
        make(args)
    else:
        p.error("give --physgen PATH to make the reference, or --compare")


if __name__ == "__main__":
    main()
