"""Depth -> layers: how many, where the boundaries lie, which object sits in which.

The PhysLayer rule is ``L = clamp(ceil(N_obj / 2), 1, 8)``. Boundaries come from an exact
1-D k-means of the object depths (dynamic programming over the sorted depths, so the
answer does not depend on a random start); a boundary lies half-way between neighbouring
clusters. Layer 0 is the nearest. The ranges are contiguous and cover every positive depth,
so :func:`layer_of` places any depth (an inserted object, one that moved) in exactly one
layer.

>>> layers = assign_layers({"cup": 1.0, "book": 1.1, "lamp": 4.0, "chair": 4.2})
>>> [l.object_ids for l in layers]
[['cup', 'book'], ['lamp', 'chair']]
>>> layer_of(3.0, layers)
1
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from .schema.scene import Layer

__all__ = ["MAX_LAYERS", "layer_count", "cluster_1d", "assign_layers", "assign_layers_grouped", "layer_of"]

MAX_LAYERS = 8


def layer_count(n_objects: int) -> int:
    """``clamp(ceil(n / 2), 1, 8)``: two objects share a layer, at most eight layers."""
    return max(1, min(MAX_LAYERS, math.ceil(max(0, n_objects) / 2)))


def cluster_1d(values: Sequence[float], k: int) -> list[int]:
    """Optimal 1-D k-means (least within-cluster squared error); cluster index per value.

    Clusters are numbered in increasing value. Fewer clusters come back when there are fewer
    distinct values than ``k``.
    """
    n = len(values)
    if n == 0:
        return []
    order = sorted(range(n), key=lambda i: values[i])
    xs = [float(values[i]) for i in order]
    k = max(1, min(k, len(set(xs))))
    labels_sorted = _merge_ties(xs, _labels_from_cuts(_best_cuts(xs, k), n, k))
    # Renumber 0..k'-1.
    remap: dict[int, int] = {}
    for lab in labels_sorted:
        remap.setdefault(lab, len(remap))
    out = [0] * n
    for pos, i in enumerate(order):
        out[i] = remap[labels_sorted[pos]]
    return out


def _best_cuts(xs: list[float], k: int) -> list[list[int]]:
    """The dynamic programme over sorted ``xs``: ``cut[c][j]`` is where the last of c+1
    clusters starts in the best split of ``xs[:j]``."""
    n = len(xs)
    # Prefix sums give the SSE of any run xs[i:j] in O(1).
    s1 = [0.0]
    s2 = [0.0]
    for x in xs:
        s1.append(s1[-1] + x)
        s2.append(s2[-1] + x * x)

    def sse(i: int, j: int) -> float:  # xs[i:j]
        m = j - i
        t = s1[j] - s1[i]
        return (s2[j] - s2[i]) - t * t / m

    inf = float("inf")
    # cost[c][j]: best cost of xs[:j] in c+1 clusters.
    cost = [[inf] * (n + 1) for _ in range(k)]
    cut = [[0] * (n + 1) for _ in range(k)]
    for j in range(1, n + 1):
        cost[0][j] = sse(0, j)
    for c in range(1, k):
        for j in range(c + 1, n + 1):
            best, arg = inf, c
            for i in range(c, j):
                v = cost[c - 1][i] + sse(i, j)
                if v < best:
                    best, arg = v, i
            cost[c][j], cut[c][j] = best, arg
    return cut


def _labels_from_cuts(cut: list[list[int]], n: int, k: int) -> list[int]:
    """Walk the cuts back; equal values never straddle a cut because a cut between equal
    values cannot lower the error (ties resolved to the earliest start)."""
    labels_sorted = [0] * n
    j = n
    for c in range(k - 1, -1, -1):
        i = cut[c][j] if c > 0 else 0
        for t in range(i, j):
            labels_sorted[t] = c
        j = i
    return labels_sorted


def _merge_ties(xs: list[float], labels_sorted: list[int]) -> list[int]:
    """Merge any cut that splits identical values (possible with exact ties)."""
    n = len(xs)
    for t in range(1, n):
        if xs[t] == xs[t - 1] and labels_sorted[t] != labels_sorted[t - 1]:
            old = labels_sorted[t]
            for u in range(t, n):
                if labels_sorted[u] == old:
                    labels_sorted[u] = labels_sorted[t - 1]
    return labels_sorted


def assign_layers(depths: Mapping[str, float] | Sequence[tuple[str, float]], n_layers: int | None = None) -> list[Layer]:
    """Layers for objects given as ``{id: depth}`` (or ``[(id, depth), ...]``).

    ``n_layers`` defaults to :func:`layer_count`. With no objects, one layer covering every
    depth. Ranges: layer 0 starts at 0, each boundary is the midpoint between clusters, the
    last layer ends at twice the farthest depth (and at least 1).
    """
    items = list(depths.items()) if isinstance(depths, Mapping) else list(depths)
    for oid, d in items:
        if not (isinstance(d, (int, float)) and math.isfinite(d) and d > 0):
            raise ValueError(f"object {oid!r}: depth must be a finite number > 0, got {d!r}")
    if not items:
        return [Layer(index=0, depth_min=0.0, depth_max=1.0e6, object_ids=[])]
    k = layer_count(len(items)) if n_layers is None else max(1, min(MAX_LAYERS, int(n_layers)))
    labels = cluster_1d([d for _, d in items], k)
    n_clusters = max(labels) + 1
    groups: list[list[tuple[str, float]]] = [[] for _ in range(n_clusters)]
    for (oid, d), lab in zip(items, labels):
        groups[lab].append((oid, d))
    far = max(d for _, d in items)
    layers: list[Layer] = []
    lo = 0.0
    for c, g in enumerate(groups):
        if c + 1 < n_clusters:
            hi = (max(d for _, d in g) + min(d for _, d in groups[c + 1])) / 2
        else:
            hi = max(2.0 * far, 1.0)
        # Objects keep their input order inside a layer so ids read naturally.
        layers.append(Layer(index=c, depth_min=lo, depth_max=hi, object_ids=[oid for oid, _ in g]))
        lo = hi
    return layers


def assign_layers_grouped(depths: Mapping[str, float], groups: Sequence[Sequence[str]]) -> list[Layer]:
    """Layers that never split a contact group: each group is clustered as one unit at its
    mean depth (the layer count still follows the number of objects).

    >>> [l.object_ids for l in assign_layers_grouped({"a": 1.0, "b": 1.1, "c": 3.9, "d": 4.0}, [["b", "c"]])]
    [['a'], ['b', 'c', 'd']]
    >>> [l.object_ids for l in assign_layers_grouped({"a": 1.0, "b": 1.3, "c": 1.35, "d": 1.4}, [["a", "d"]])]
    [['a', 'd'], ['b', 'c']]
    """
    unit_of: dict[str, int] = {}
    units: list[list[str]] = []
    for g in groups:
        members = [m for m in g if m in depths and m not in unit_of]
        if members:
            for m in members:
                unit_of[m] = len(units)
            units.append(members)
    for oid in depths:
        if oid not in unit_of:
            unit_of[oid] = len(units)
            units.append([oid])
    means = [(str(i), sum(depths[m] for m in u) / len(u)) for i, u in enumerate(units)]
    k = layer_count(len(depths))
    by_unit = assign_layers(means, n_layers=min(k, len(units)))
    out = []
    for layer in by_unit:
        ids = [oid for oid in depths if str(unit_of[oid]) in set(layer.object_ids)]
        out.append(layer.model_copy(update={"object_ids": ids}))
    return out


def layer_of(depth: float, layers: Sequence[Layer]) -> int:
    """The layer that holds ``depth``: layers own their ranges, and the gap between two
    neighbours is split at its middle (nearer than all: the first; farther: the last).

    >>> ls = [Layer(index=0, depth_min=2, depth_max=2), Layer(index=1, depth_min=4, depth_max=5)]
    >>> layer_of(2.0, ls), layer_of(2.9, ls), layer_of(3.1, ls), layer_of(9, ls)
    (0, 0, 1, 1)
    """
    if not layers:
        return 0
    ordered = sorted(layers, key=lambda l: l.depth_min)
    for layer, nxt in zip(ordered, ordered[1:]):
        if depth <= (layer.depth_max + nxt.depth_min) / 2:
            return layer.index
    return ordered[-1].index
