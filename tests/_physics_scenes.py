"""Scenes and plans for the physics tests, built directly from numpy masks (no perception)."""

from __future__ import annotations

import numpy as np

from physlayer_agent.schema.plan import AnimationPlan
from physlayer_agent.schema.scene import Scene


class SceneBuilder:
    """Objects from boxes/disks/masks, supports from rows; ``scene()`` and ``masks`` for simulate()."""

    def __init__(self, width=640, height=480, focal=500.0, horizon=100.0, view="side", depth_units="m", layers=None):
        self.W, self.H = width, height
        self.focal, self.horizon, self.view, self.depth_units = focal, horizon, view, depth_units
        self.objects, self.supports, self.masks = [], [], {}
        self.layers = layers or []

    def mask(self, oid, mask, depth=2.0, layer=0, movable=True, label=None, material=None):
        mask = np.asarray(mask, bool)
        ys, xs = np.nonzero(mask)
        self.masks[oid] = mask.astype(np.uint8) * 255
        self.objects.append({
            "id": oid, "label": label or oid, "mask": f"masks/{oid}.png", "area_px": int(mask.sum()),
            "box": {"x0": float(xs.min()), "y0": float(ys.min()), "x1": float(xs.max() + 1), "y1": float(ys.max() + 1)},
            "centroid": {"x": float(xs.mean()), "y": float(ys.mean())}, "depth": depth, "layer": layer,
            "movable": movable, "material": material, "contact_row": float(ys.max()),
        })
        return self

    def box(self, oid, x0, y0, x1, y1, **kw):
        m = np.zeros((self.H, self.W), bool)
        m[y0:y1, x0:x1] = True
        return self.mask(oid, m, **kw)

    def disk(self, oid, cx, cy, r, **kw):
        yy, xx = np.mgrid[0:self.H, 0:self.W]
        return self.mask(oid, (xx - cx) ** 2 + (yy - cy) ** 2 <= r * r, **kw)

    def ground(self, sid="ground", y=400.0, layers=(), friction=1.0, elasticity=0.0, kind="ground", x0=-2000.0, x1=3000.0):
        self.supports.append({"id": sid, "kind": kind, "segment": {"a": {"x": x0, "y": y}, "b": {"x": x1, "y": y}, "radius": 0.5},
                              "layers": list(layers), "friction": friction, "elasticity": elasticity})
        return self

    def table(self, friction=0.0):
        """A top view's table: its friction acts on what lies on it (0: an ideal, frictionless one)."""
        return self.ground("table", y=self.H - 0.5, friction=friction, kind="table")

    def scene(self) -> Scene:
        return Scene.model_validate({
            "image": {"path": "image.png", "width": self.W, "height": self.H}, "view": self.view,
            "camera": {"focal_px": self.focal, "horizon_row": self.horizon, "height_m": 1.0},
            "depth_units": self.depth_units, "objects": self.objects, "supports": self.supports, "layers": self.layers,
        })


def phys(oid, mass=1.0, friction=0.5, elasticity=0.5, v=(0.0, 0.0, 0.0), omega=0.0, static=False):
    return {"object_id": oid, "mass_kg": mass, "friction": friction, "elasticity": elasticity,
            "initial_velocity": {"x": v[0], "y": v[1], "z": v[2]}, "angular_velocity": omega, "static": static}


def control_plan(targets, objects=(), actions=(), expectations=(), **sim) -> AnimationPlan:
    return AnimationPlan.model_validate({
        "task_type": "control", "targets": list(targets), "objects": list(objects),
        "control": {"actions": list(actions)}, "expectations": list(expectations), "simulation": sim,
    })


def plan_dict(task="control", targets=("a",), **over) -> dict:
    d = {"task_type": task, "targets": list(targets), "objects": [], "simulation": {}}
    if task == "control":
        d["control"] = {"actions": []}
    d.update(over)
    return d


def surface_line(sid, x0, x1, y, layers=(), kind="shelf") -> dict:
    """A horizontal surface of the scene (a shelf by default) from x0 to x1 at row y."""
    return {"id": sid, "kind": kind, "segment": {"a": {"x": x0, "y": y}, "b": {"x": x1, "y": y}, "radius": 2.0},
            "layers": list(layers), "friction": 0.8, "elasticity": 0.0}


def scene_with(b: SceneBuilder, surfaces, held, layers=None, touching=()) -> Scene:
    """``b``'s scene with these surfaces, what holds each object (``held``: id -> ids), the
    touching pairs and, given depths (id -> depth), its layers."""
    s = b.scene()
    s.surfaces = [Scene.model_validate({"image": {"path": "i", "width": 1, "height": 1},
                                        "camera": {"focal_px": 1, "horizon_row": 0}, "surfaces": [x]}).surfaces[0]
                  for x in surfaces]
    for o in s.objects:
        o.held_by = held.get(o.id, [])
    s.touching = [list(p) for p in touching]
    if layers:
        from physlayer_agent.layering import assign_layers

        s.layers = assign_layers(layers)
    return s
