"""Live calls to the real providers (``pytest -m live``; each skips without its key).

Given the synthetic tabletop scene, when a real model plans "push the red ball to the
right" through the agent loop (validation only, no physics), then it returns a valid control
plan for ball_0 within three attempts.
"""

from __future__ import annotations

import os

import pytest
from test_planning_corpus import load_corpus

from physlayer_agent.planning import Settings, plan_scene

pytestmark = pytest.mark.live

KEYS = {"openai": ("OPENAI_API_KEY",), "anthropic": ("ANTHROPIC_API_KEY",), "gemini": ("GEMINI_API_KEY", "GOOGLE_API_KEY")}


@pytest.fixture(autouse=True)
def _network_allowed(_no_network, monkeypatch):
    """Live tests are the one place that may leave loopback: undo the suite's guard
    (requested after it, so this setattr wins)."""
    import socket

    import conftest

    monkeypatch.setattr(socket.socket, "connect", conftest._real_connect)


@pytest.mark.parametrize("provider", sorted(KEYS))
def test_live_provider_plans_a_push(provider):
    if not any(os.environ.get(k) for k in KEYS[provider]):
        pytest.skip(f"no {' / '.join(KEYS[provider])} set")
    scene = load_corpus()[0]["tabletop"]
    out, _, _ = plan_scene(scene, "push the red ball to the right", provider=provider,
                           model=os.environ.get("PHYSLAYER_MODEL"), settings=Settings(timeout_s=120))
    assert out.status == "ok", out.problems
    assert out.plan.task_type == "control" and "ball_0" in out.plan.targets


def _iou(a, b) -> float:
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    return inter / ((a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter)


@pytest.mark.parametrize("provider", sorted(KEYS))
def test_live_vision_model_grounds_the_coffee_cup(provider, coffee):
    """With the photo and no objects given, the reply names the cup with a box on it."""
    if not any(os.environ.get(k) for k in KEYS[provider]):
        pytest.skip(f"no {' / '.join(KEYS[provider])} set")
    from test_planning_vision import empty_scene

    out, _, _ = plan_scene(empty_scene(), "push the cup to the left", provider=provider,
                           model=os.environ.get("PHYSLAYER_MODEL"), settings=Settings(timeout_s=120), photo=coffee)
    assert out.status == "grounded", out.problems
    boxes = [(o.box.x0, o.box.y0, o.box.x1, o.box.y1) for o in out.grounding.objects if o.box is not None]
    assert any(_iou(b, (175, 35, 445, 300)) > 0.5 for b in boxes), boxes
