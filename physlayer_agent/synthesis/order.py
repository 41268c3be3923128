"""Composition order from the support graph.

Side view: far to near by current depth; an object resting on another has that object's
depth (perception gives it), and at equal depth the one resting on top is drawn after its
support. Top view (looking down): what rests on another object is drawn above it -- the cup
above its saucer, the spoon above both -- whatever the depth noise; depth breaks ties.

>>> from physlayer_agent.schema.scene import Scene
>>> s = Scene.model_validate({"image": {"path": "i.png", "width": 10, "height": 10},
...     "camera": {"focal_px": 10, "horizon_row": 0},
...     "objects": [{"id": i, "label": i, "box": {"x0": 0, "y0": 0, "x1": 5, "y1": 5}, "mask": "m",
...                  "area_px": 1, "centroid": {"x": 1, "y": 1}, "depth": 1, "held_by": h}
...                 for i, h in (("cup", ["saucer"]), ("saucer", []), ("spoon", ["cup", "saucer"]))]})
>>> dict(sorted(stack_rank(s).items()))
{'cup': 1, 'saucer': 0, 'spoon': 2}
"""

from __future__ import annotations

from ..schema.scene import Scene

__all__ = ["stack_rank", "draw_key"]


def stack_rank(scene: Scene) -> dict[str, int]:
    """0 for an object held by no object; else one more than the highest object under it."""
    held = {o.id: [h for h in o.held_by if h != o.id] for o in scene.objects}
    rank: dict[str, int] = {}

    def visit(oid: str, path: frozenset[str]) -> int:
        if oid in rank:
            return rank[oid]
        below = [visit(h, path | {oid}) for h in held.get(oid, []) if h in held and h not in path]
        rank[oid] = 1 + max(below) if below else 0
        return rank[oid]

    for oid in held:
        visit(oid, frozenset())
    return rank


def draw_key(top_view: bool, z: float, rank: int, layer: int) -> tuple:
    """Sort key, first drawn first: top view by rank then far-to-near; side by depth, then rank."""
    return (rank, -z, layer) if top_view else (-z, rank, layer)
