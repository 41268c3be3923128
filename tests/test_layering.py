"""Layering: L = clamp(ceil(N/2), 1, 8), boundaries from exact 1-D k-means of depths."""

from __future__ import annotations

import itertools
import math
import random

import pytest

from physlayer_agent.layering import assign_layers, cluster_1d, layer_count, layer_of


@pytest.mark.parametrize("n,expected", [(0, 1), (1, 1), (2, 1), (3, 2), (4, 2), (5, 3), (15, 8), (16, 8), (40, 8)])
def test_layer_count_follows_the_paper(n, expected):
    assert layer_count(n) == expected == max(1, min(8, math.ceil(n / 2)))


def test_two_depth_groups_become_two_layers_nearest_first():
    layers = assign_layers({"cup": 1.0, "book": 1.1, "lamp": 4.0, "chair": 4.2})
    assert [l.object_ids for l in layers] == [["cup", "book"], ["lamp", "chair"]]
    assert layers[0].depth_min == 0.0
    assert layers[0].depth_max == pytest.approx((1.1 + 4.0) / 2)
    assert layers[1].depth_min == layers[0].depth_max  # contiguous ranges
    assert layer_of(0.01, layers) == 0 and layer_of(3.0, layers) == 1 and layer_of(1e6, layers) == 1


def test_cluster_1d_is_the_optimal_partition():
    rng = random.Random(3)
    for _ in range(20):
        xs = [rng.uniform(0.5, 10) for _ in range(7)]
        k = 3
        labels = cluster_1d(xs, k)
        def sse(lab):
            tot = 0.0
            for c in set(lab):
                g = [x for x, l in zip(xs, lab) if l == c]
                m = sum(g) / len(g)
                tot += sum((x - m) ** 2 for x in g)
            return tot
        # Brute force over contiguous splits of the sorted values.
        s = sorted(xs)
        best = min(
            sum(sum((x - sum(g) / len(g)) ** 2 for x in g) for g in (s[:i], s[i:j], s[j:]))
            for i, j in itertools.combinations(range(1, len(s)), 2)
        )
        assert sse(labels) == pytest.approx(best)
        # Clusters are numbered by increasing depth.
        means = [sum(x for x, l in zip(xs, labels) if l == c) / labels.count(c) for c in range(k)]
        assert means == sorted(means)


def test_equal_depths_share_a_layer_and_every_object_is_placed_once():
    layers = assign_layers([("a", 2.0), ("b", 2.0), ("c", 2.0), ("d", 2.0)])
    assert len(layers) == 1 and layers[0].object_ids == ["a", "b", "c", "d"]
    many = assign_layers({f"o{i}": 1.0 + i for i in range(20)})
    assert len(many) == 8
    ids = [i for l in many for i in l.object_ids]
    assert sorted(ids) == sorted(f"o{i}" for i in range(20))
    for l in many:  # each object's depth lies in its layer's range
        for oid in l.object_ids:
            d = 1.0 + int(oid[1:])
            assert l.depth_min <= d < l.depth_max and layer_of(d, many) == l.index


def test_no_objects_one_layer_and_bad_depth_is_refused():
    assert len(assign_layers({})) == 1
    with pytest.raises(ValueError, match="cup"):
        assign_layers({"cup": float("nan")})
    with pytest.raises(ValueError, match="cup"):
        assign_layers({"cup": -1.0})


from hypothesis import given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(st.lists(st.floats(min_value=0.05, max_value=500.0, allow_nan=False), min_size=1, max_size=30))
def test_every_object_lands_in_the_layer_layer_of_names(depths):
    items = [(f"o{i}", d) for i, d in enumerate(depths)]
    layers = assign_layers(items)
    assert 1 <= len(layers) <= layer_count(len(depths))
    assert [l.index for l in layers] == list(range(len(layers)))
    for a, b in zip(layers, layers[1:]):  # contiguous, ordered ranges
        assert a.depth_max == b.depth_min and a.depth_min < a.depth_max
    where = {oid: l.index for l in layers for oid in l.object_ids}
    assert len(where) == len(items)
    for oid, d in items:
        assert layer_of(d, layers) == where[oid]
    # Nearer objects never sit in a farther layer.
    for (oa, da), (ob, db) in itertools.combinations(items, 2):
        if da < db:
            assert where[oa] <= where[ob]
