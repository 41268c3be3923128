"""Depth layers as pymunk collision filters: objects collide only within their layer.

Layer ``i`` is category bit ``1 << i`` and collides with the same bit; a support that bounds
several layers carries all their bits (empty list = every layer), so a body in any of them
touches it. :func:`layer_of` is the layering stage's own rule (``physlayer_agent.layering``),
so a body whose depth crosses a boundary lands where perception would have put it.
"""

from __future__ import annotations

from collections.abc import Sequence

from ..schema.scene import Layer

__all__ = ["stack_groups", "layer_of", "layer_filter", "support_filter", "ALL_LAYERS"]

ALL_LAYERS = 0xFF  # eight layers at most


def layer_of(depth: float, layers: Sequence[Layer]) -> int:
    try:
        from ..layering import layer_of as _layer_of
    except ImportError:  # pragma: no cover - the layering stage ships with the package
        return _fallback_layer_of(depth, layers)
    return _layer_of(depth, layers)


def _fallback_layer_of(depth: float, layers: Sequence[Layer]) -> int:
    if not layers:
        return 0
    for lay in sorted(layers, key=lambda l: l.depth_min):
        if depth < lay.depth_max:
            return lay.index
    return max(l.index for l in layers)


def layer_filter(layer: int, group: int = 0):
    """Collide with the layer's own bodies; bodies sharing a non-zero ``group`` never collide
    with each other (a top view's stack: the cup lies above its saucer, not beside it)."""
    import pymunk

    bit = 1 << max(0, min(7, int(layer)))
    return pymunk.ShapeFilter(group=group, categories=bit, mask=bit)


def stack_groups(scene) -> dict[str, int]:
    """Top view: each stack (objects joined by ``held_by`` between objects) gets its own
    collision group, since what rests on another lies above it, not in its way. A side view
    has none: there a mug on a book must press on it."""
    if str(scene.view) != "top":
        return {}
    ids = set(scene.object_ids)
    root = {i: i for i in ids}

    def find(i: str) -> str:
        while root[i] != i:
            root[i] = root[root[i]]
            i = root[i]
        return i

    for o in scene.objects:
        for h in o.held_by:
            if h in ids:
                root[find(o.id)] = find(h)
    stacks: dict[str, list[str]] = {}
    for i in sorted(ids):
        stacks.setdefault(find(i), []).append(i)
    return {m: n for n, members in enumerate((v for v in stacks.values() if len(v) > 1), start=1) for m in members}


def support_filter(layers: Sequence[int]):
    import pymunk

    bits = 0
    for i in layers:
        bits |= 1 << max(0, min(7, int(i)))
    bits = bits or ALL_LAYERS
    return pymunk.ShapeFilter(categories=bits, mask=bits)
