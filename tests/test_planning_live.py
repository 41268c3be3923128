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
