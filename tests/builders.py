"""Small builders of valid scenes and plans shared by the contract tests."""

from __future__ import annotations

from physlayer_agent.schema import AnimationPlan, Scene

BOXES = {"cup": (100, 200, 160, 280), "book": (200, 250, 360, 300), "ball": (400, 100, 440, 140)}


def scene_with(*ids: str, width: int = 512, height: int = 384) -> Scene:
    objects = []
    for i, oid in enumerate(ids):
        x0, y0, x1, y1 = BOXES.get(oid, (10 + 50 * i, 10, 50 + 50 * i, 50))
        objects.append({
            "id": oid, "label": oid, "box": {"x0": x0, "y0": y0, "x1": x1, "y1": y1},
            "mask": f"masks/{oid}.png", "area_px": (x1 - x0) * (y1 - y0),
            "centroid": {"x": (x0 + x1) / 2, "y": (y0 + y1) / 2}, "depth": 2.0 + i, "layer": 0,
        })
    return Scene.model_validate({
        "image": {"path": "image.png", "width": width, "height": height},
        "camera": {"focal_px": 443.4, "horizon_row": 40.0},
        "objects": objects,
    })


def good_plan(**over) -> AnimationPlan:
    data = {
        "instruction": "push the cup to the left",
        "task_type": "control",
        "targets": ["cup"],
        "objects": [{"object_id": "cup", "mass_kg": 0.3, "friction": 0.4, "elasticity": 0.2, "material": "ceramic"}],
        "control": {"actions": [{"object_id": "cup", "kind": "impulse", "vector": {"x": -1.5, "y": 0, "z": 0}}]},
        "expectations": [{"kind": "moves", "object_id": "cup", "direction": {"x": -1, "y": 0, "z": 0}, "min_distance_px": 20}],
    }
    data.update(over)
    return AnimationPlan.model_validate(data)
