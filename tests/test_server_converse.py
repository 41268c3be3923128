"""MCP that converses: elicitation, completions, subscriptions and log levels, through the
official client in both protocol modes (``legacy`` = 2025-11-25 handshake, ``auto`` =
2026-07-28 with its resolve rounds).

Given a real photo (scikit-image's coffee table with two real coins cut from the coins photo
set on it as balls), when an assistant says "push the ball to the left", then the server
asks which ball (an enum of the two with their positions) instead of refusing, plans for
the chosen one, and records question and answer in the run's transcript; a declined or
cancelled question, or a client without elicitation, gets today's clear refusal.
"""

from __future__ import annotations

import json
import warnings

import anyio
import numpy as np
import pytest
from conftest import save_rgb

mcp = pytest.importorskip("mcp")

from mcp_types import ElicitResult, PromptReference, ResourceTemplateReference  # noqa: E402

MODES = ["legacy", "auto"]
BALLS = [{"label": "ball", "box": {"x0": 58, "y0": 298, "x1": 122, "y1": 362}},
         {"label": "ball", "box": {"x0": 478, "y0": 298, "x1": 542, "y1": 362}}]
PUSH = {"image": "balls.png", "instruction": "push the ball to the left", "objects": BALLS, "render_video": False}


def balls_photo(coffee: np.ndarray) -> np.ndarray:
    """The coffee table with two real coins (tinted red and yellow) lying on it."""
    from skimage import data

    img, coins, r = coffee.copy(), data.coins(), 28
    yy, xx = np.mgrid[-r:r, -r:r]
    disk = xx**2 + yy**2 <= r * r
    for (cx, cy), (sx, sy), tint in (((90, 330), (70, 47), (1.2, 0.5, 0.4)), ((510, 330), (333, 100), (1.1, 1.0, 0.4))):
        patch = coins[sy - r:sy + r, sx - r:sx + r].astype(float)
        for c in range(3):
            region = img[cy - r:cy + r, cx - r:cx + r, c]
            region[disk] = np.clip(patch[disk] * tint[c], 0, 255).astype(np.uint8)
    return img


@pytest.fixture(scope="module")
def root(tmp_path_factory, coffee):
    root = tmp_path_factory.mktemp("root")
    save_rgb(root / "balls.png", balls_photo(coffee))
    (root / "more").mkdir()
    save_rgb(root / "more" / "table.jpg", coffee[:64, :64])
    return root


def answering(action: str, pick=None, seen: list | None = None):
    """An elicitation callback that records the request and answers with ``action``."""

    async def on_elicit(ctx, params):
        if seen is not None:
            seen.append(params)
        if action != "accept":
            return ElicitResult(action=action)
        return ElicitResult(action="accept", content=pick(params))

    return on_elicit


def last_choice(params) -> dict:
    return {"object": params.requested_schema["properties"]["object"]["oneOf"][-1]["const"]}


def transcript(root, run_id: str) -> list[dict]:
    return [json.loads(ln) for ln in (root / "runs" / run_id / "transcript.jsonl").read_text().splitlines()]


def call(app, tool: str, args: dict, mode: str, **client_kw):
    async def go():
        async with mcp.Client(app, mode=mode, **client_kw) as c:
            return await c.call_tool(tool, args)

    return anyio.run(go)


# -- elicitation ---------------------------------------------------------------------------

@pytest.mark.parametrize("mode", MODES)
def test_ambiguous_ball_is_asked_and_the_chosen_one_is_pushed(app, root, mode):
    seen: list = []
    before = set(app.physlayer_state.runs.ids())
    r = call(app, "animate", PUSH, mode, elicitation_callback=answering("accept", last_choice, seen))
    assert not r.is_error, r.content[0].text
    assert set(app.physlayer_state.runs.ids()) - before == {r.structured_content["run_id"]}  # one run
    prop = seen[0].requested_schema["properties"]["object"]
    assert seen[0].message == "Which ball do you mean?"
    assert [o["const"] for o in prop["oneOf"]] == ["ball", "ball_2"]
    assert "x 482-538, y 302-358" in prop["oneOf"][1]["title"]  # where it is, for a person to tell them apart
    sc = r.structured_content
    assert sc["status"] == "planned" and sc["targets"] == ["ball_2"]
    assert sc["questions"][0]["action"] == "accept" and sc["questions"][0]["answer"] == {"object": "ball_2"}
    events = transcript(root, sc["run_id"])
    assert [e["event"] for e in events[:2]] == ["question", "answer"]
    assert events[1]["content"] == {"object": "ball_2"} and events[1]["instruction"] == sc["instruction"]
    assert any(e.get("event") == "end" and e.get("status") == "ok" for e in events)  # the planner ran after it


@pytest.mark.parametrize("mode", MODES)
def test_the_answer_reaches_the_clients_model_when_it_plans(app, mode):
    """Question first, then sampling with the clarified instruction (on 2026: two resolve rounds)."""
    from mcp_types import CreateMessageResult, TextContent

    prompts: list[str] = []

    async def client_model(context, params):
        prompts.append(params.messages[-1].content.text)
        return CreateMessageResult(role="assistant", model="m", content=TextContent(type="text", text="no plan, sorry"))

    r = call(app, "animate", {**PUSH, "max_attempts": 1}, mode, sampling_callback=client_model,
             elicitation_callback=answering("accept", last_choice))
    assert prompts and "push the right ball to the left" in prompts[0]
    sc = r.structured_content
    assert sc["planner"] == "offline" and sc["targets"] == ["ball_2"]  # the offline planner took over, same answer


@pytest.mark.parametrize(("mode", "action"), [("legacy", "decline"), ("auto", "cancel"), ("auto", "decline")])
def test_declined_or_cancelled_question_keeps_the_clear_refusal(app, root, mode, action):
    r = call(app, "animate", PUSH, mode, elicitation_callback=answering(action))
    sc = r.structured_content
    assert sc["status"] == "unsupported" and "'ball' is ambiguous" in sc["unsupported"]
    assert sc["questions"] == [{"kind": "ambiguous", "question": "Which ball do you mean?", "action": action,
                                "answer": None, "instruction": "push the ball to the left"}]
    answer = [e for e in transcript(root, sc["run_id"]) if e["event"] == "answer"]
    assert answer[0]["action"] == action


@pytest.mark.parametrize("mode", MODES)
def test_an_answer_outside_the_form_is_an_error(app, mode):
    r = call(app, "animate", PUSH, mode, elicitation_callback=answering("accept", lambda p: {"object": "ball_9"}))
    assert r.is_error and "does not match the requested schema" in r.content[0].text


@pytest.mark.parametrize("mode", MODES)
def test_without_elicitation_nothing_is_asked(app, mode):
    r = call(app, "animate", PUSH, mode)
    sc = r.structured_content
    assert sc["status"] == "unsupported" and "say which" in sc["unsupported"] and sc["questions"] == []


@pytest.mark.parametrize("mode", MODES)
def test_missing_object_is_asked_for_where_it_is(app, root, mode):
    seen: list = []
    box = {"x0": 180, "y0": 10, "x1": 420, "y1": 220}  # the cup, drawn by the user
    before = set(app.physlayer_state.runs.ids())
    r = call(app, "animate", {**PUSH, "instruction": "push the cup to the right"}, mode,
             elicitation_callback=answering("accept", lambda p: box, seen))
    assert seen[0].message.startswith("Where is the cup?")
    props = seen[0].requested_schema["properties"]
    assert props["x0"]["maximum"] == 600 and props["y1"]["maximum"] == 400
    assert seen[0].requested_schema["required"] == ["x0", "y0"]  # a point is enough; x1/y1 make it a box
    sc = r.structured_content
    assert sc["status"] == "planned" and sc["targets"] == ["cup"], sc
    scene = json.loads((root / "runs" / sc["run_id"] / "scene.json").read_text())
    assert set(app.physlayer_state.runs.ids()) - before == {sc["run_id"]}  # one analysis, the cup added to it
    cup = next(o for o in scene["objects"] if o["label"] == "cup")
    assert cup["box"]["x0"] >= 170 and cup["box"]["x1"] <= 430  # segmented inside the box the user gave


@pytest.mark.parametrize(("instruction", "mode", "action", "refusal"), [
    ("push the cup to the right", "auto", "decline", "there is no 'cup' in the scene"),
    ("push the cup to the right", "legacy", "cancel", "there is no 'cup' in the scene"),
    ("paint the left ball red", "legacy", "decline", "changing colour or appearance is an image edit"),
    ("paint the left ball red", "auto", "cancel", "changing colour or appearance is an image edit"),
])
def test_declined_where_and_which_task_questions_keep_the_refusal(app, root, instruction, mode, action, refusal):
    r = call(app, "animate", {**PUSH, "instruction": instruction}, mode, elicitation_callback=answering(action))
    sc = r.structured_content
    assert sc["status"] == "unsupported" and refusal in sc["unsupported"]
    assert [q["action"] for q in sc["questions"]] == [action]
    assert [e["action"] for e in transcript(root, sc["run_id"]) if e["event"] == "answer"] == [action]


def test_declined_physics_question_leaves_the_best_attempt(app, root):
    args = {**PUSH, "instruction": "drop the left ball", "max_attempts": 1}
    r = call(app, "animate", args, "legacy", elicitation_callback=answering("decline"))
    sc = r.structured_content
    assert sc["status"] == "checks_failed" and sc["choice"] is None and sc["violations"]
    assert sc["questions"][-1]["kind"] == "physics" and sc["questions"][-1]["action"] == "decline"
    plan = json.loads((root / "runs" / sc["run_id"] / "plan.json").read_text())
    assert plan["simulation"]["allow_leave_frame"] is False  # nothing was changed


def test_unsupported_task_offers_the_nearest_supported_ones(app):
    seen: list = []

    def first(params):
        return {"instruction": params.requested_schema["properties"]["instruction"]["oneOf"][0]["const"]}

    r = call(app, "animate", {**PUSH, "instruction": "paint the left ball red"}, "auto",
             elicitation_callback=answering("accept", first, seen))
    options = [o["const"] for o in seen[0].requested_schema["properties"]["instruction"]["oneOf"]]
    assert "cannot animate" in seen[0].message and 2 <= len(options) <= 8
    assert all("left ball" in o or "right ball" in o for o in options)  # names that pick one ball each
    sc = r.structured_content
    # the chosen instruction is planned (whether its physics then passes the outcome checks is
    # the physics' business: "spin the left ball" on a floor rolls it away, and they say so)
    assert sc["status"] in ("planned", "checks_failed") and sc["instruction"] == options[0]


def test_physics_failure_is_asked_mid_call_in_the_handshake_era(app, root):
    seen: list = []
    args = {**PUSH, "instruction": "drop the left ball", "max_attempts": 1}
    pick = answering("accept", lambda p: {"choice": "leave_frame"}, seen)
    r = call(app, "animate", args, "legacy", elicitation_callback=pick)
    assert seen[0].message.startswith("The physics checks still fail after 1 attempt(s)")
    options = seen[0].requested_schema["properties"]["choice"]["oneOf"]
    assert [o["const"] for o in options] == ["keep", "leave_frame", "slower"]
    sc = r.structured_content
    assert sc["choice"] == "leave_frame" and sc["choices"] == []
    plan = json.loads((root / "runs" / sc["run_id"] / "plan.json").read_text())
    assert plan["simulation"]["allow_leave_frame"] is True  # the remedy was simulated
    dialogue = [e for e in transcript(root, sc["run_id"]) if e["event"] in ("question", "answer")]
    assert [(e["event"], e["kind"]) for e in dialogue] == [("question", "physics"), ("answer", "physics")]


def test_a_physics_answer_outside_the_form_is_an_error(app):
    args = {**PUSH, "instruction": "drop the left ball", "max_attempts": 1}
    r = call(app, "animate", args, "legacy", elicitation_callback=answering("accept", lambda p: {"choice": "faster"}))
    text = r.content[0].text
    assert r.is_error and "does not fit its form" in text and "keep, leave_frame, slower" in text


def test_physics_failure_comes_back_as_choices_on_the_2026_protocol(app, root):
    seen: list = []
    args = {**PUSH, "instruction": "drop the left ball", "max_attempts": 1}
    r = call(app, "animate", args, "auto", elicitation_callback=answering("accept", lambda p: {"choice": "keep"}, seen))
    sc = r.structured_content
    assert seen == []  # no mid-call request on this protocol
    assert sc["status"] == "checks_failed" and [c["value"] for c in sc["choices"]] == ["keep", "leave_frame", "slower"]
    assert "on_checks_failed" in r.content[0].text
    again = call(app, "animate", {"run_id": sc["run_id"], "instruction": "drop the left ball", "max_attempts": 1,
                                  "render_video": False, "on_checks_failed": "slower"}, "auto")
    assert again.structured_content["choice"] == "slower" and again.structured_content["choices"] == []


def test_try_slower_halves_every_speed():
    from physlayer_agent.server.elicitation import apply_failure_choice
    from tests.builders import good_plan

    plan = good_plan()
    data = plan.model_dump(mode="json")
    data["objects"][0]["initial_velocity"] = {"x": -1.2, "y": 0.4, "z": 0.0}
    data["objects"][0]["angular_velocity"] = 3.0
    slow = apply_failure_choice(type(plan).model_validate(data), "slower")
    assert slow.objects[0].initial_velocity.x == pytest.approx(-0.6) and slow.objects[0].angular_velocity == 1.5
    for a, b in zip(plan.control.actions, slow.control.actions, strict=True):
        assert b.vector.x == pytest.approx(a.vector.x / 2) and b.vector.y == pytest.approx(a.vector.y / 2)
    assert apply_failure_choice(plan, "leave_frame").simulation.allow_leave_frame is True
    assert apply_failure_choice(plan, "keep") == plan


# -- completions ---------------------------------------------------------------------------

@pytest.mark.parametrize("mode", MODES)
def test_completions_for_run_ids_objects_and_images(app, root, mode):
    r = call(app, "analyze_scene", {"image": "balls.png", "objects": BALLS}, mode)
    run_id = r.structured_content["run_id"]

    async def go():
        async with mcp.Client(app, mode=mode) as c:
            tmpl = ResourceTemplateReference(type="ref/resource", uri="physlayer://runs/{run_id}/masks/{object_id}.png")
            ids = await c.complete(tmpl, {"name": "run_id", "value": run_id[:10]})
            objs = await c.complete(tmpl, {"name": "object_id", "value": "ball"}, {"run_id": run_id})
            prompt = PromptReference(type="ref/prompt", name="animate-object")
            labels = await c.complete(prompt, {"name": "object", "value": ""}, {"run_id": run_id})
            photo = PromptReference(type="ref/prompt", name="animate-photo")
            images = await c.complete(photo, {"name": "image", "value": ""})
            more = await c.complete(photo, {"name": "image", "value": "more/"})
            none = await c.complete(photo, {"name": "instruction", "value": "push"})
            return ids, objs, labels, images, more, none

    ids, objs, labels, images, more, none = anyio.run(go)
    assert ids.completion.values[0] == run_id  # newest first
    assert all(v.startswith(run_id[:10]) for v in ids.completion.values)
    assert objs.completion.values == ["ball", "ball_2"]
    assert labels.completion.values == ["ball", "ball_2"]  # ids, then the labels (here the same word)
    assert images.completion.values == ["balls.png", "more/table.jpg"]  # photos only; nothing from runs/
    assert more.completion.values == ["more/table.jpg"]
    assert none.completion.values == []


# -- subscriptions -------------------------------------------------------------------------

def test_handshake_subscription_hears_artifact_changes_and_run_list(app, root):
    got: list = []

    async def on_message(m):
        got.append((type(m).__name__, str(getattr(getattr(m, "params", None), "uri", ""))))

    async def go():
        async with mcp.Client(app, mode="legacy", message_handler=on_message) as c:
            first = await c.call_tool("analyze_scene", {"image": "balls.png", "objects": BALLS})
            appeared = list(got)
            rid = first.structured_content["run_id"]
            scene = f"physlayer://runs/{rid}/scene.json"
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                await c.subscribe_resource(scene)
                await c.subscribe_resource(f"physlayer://runs/{rid}/manifest.json")
            got.clear()
            await c.call_tool("build_layers", {"run_id": rid, "count": 2})
            after_layers = list(got)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                await c.unsubscribe_resource(scene)
            got.clear()
            await c.call_tool("build_layers", {"run_id": rid, "count": 1})
            after_unsub = list(got)
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                for rel in ("plan.json", "trajectory.json", "video.mp4"):  # not there yet: subscribing is fine
                    await c.subscribe_resource(f"physlayer://runs/{rid}/{rel}")
            got.clear()
            await c.call_tool("animate", {"run_id": rid, "instruction": "push the right ball to the left"})
            after_animate = list(got)
            got.clear()
            import shutil

            shutil.rmtree(root / "runs" / rid)  # pruned behind the server's back
            await c.call_tool("get_plan_schema", {})
            return rid, appeared, after_layers, after_unsub, after_animate, list(got)

    rid, appeared, after_layers, after_unsub, after_animate, after_prune = anyio.run(go)
    assert ("ResourceListChangedNotification", "") in appeared  # a new run
    updated = [u for k, u in after_layers if k == "ResourceUpdatedNotification"]
    assert f"physlayer://runs/{rid}/scene.json" in updated and f"physlayer://runs/{rid}/manifest.json" in updated
    assert [u for k, u in after_unsub if k == "ResourceUpdatedNotification"] == [f"physlayer://runs/{rid}/manifest.json"]
    animated = {u.rsplit("/", 1)[-1] for k, u in after_animate if k == "ResourceUpdatedNotification"}
    assert {"manifest.json", "plan.json", "trajectory.json", "video.mp4"} <= animated
    assert ("ResourceListChangedNotification", "") in after_prune


def test_listen_stream_hears_a_new_run_and_its_artifacts(app):
    events: list = []

    async def go():
        async with mcp.Client(app, mode="auto") as c:
            async with c.listen(resources_list_changed=True) as sub:
                async def collect():
                    async for e in sub:
                        events.append(e)

                async with anyio.create_task_group() as tg:
                    tg.start_soon(collect)
                    r = await c.call_tool("analyze_scene", {"image": "balls.png", "objects": BALLS})
                    await anyio.sleep(0.2)
                    tg.cancel_scope.cancel()
            rid = r.structured_content["run_id"]
            scene = f"physlayer://runs/{rid}/scene.json"
            async with c.listen(resource_subscriptions=[scene]) as sub, anyio.create_task_group() as tg:
                tg.start_soon(collect)
                await c.call_tool("build_layers", {"run_id": rid, "count": 2})
                await anyio.sleep(0.2)
                tg.cancel_scope.cancel()
            return rid

    rid = anyio.run(go)
    kinds = [type(e).__name__ for e in events]
    assert "ResourcesListChanged" in kinds
    assert [e.uri for e in events if type(e).__name__ == "ResourceUpdated"] == [f"physlayer://runs/{rid}/scene.json"]


# -- log levels ----------------------------------------------------------------------------

def _logs(app, mode, set_level=None, opt_in=None) -> list[tuple[str, str]]:
    got: list = []

    async def on_log(p):
        got.append((p.level, str(p.data)))

    async def go():
        async with mcp.Client(app, mode=mode, logging_callback=on_log, log_level=opt_in) as c:
            if set_level:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    await c.set_logging_level(set_level)
            await c.call_tool("animate", {**PUSH, "instruction": "drop the left ball", "max_attempts": 1})
            await anyio.sleep(0.1)

    anyio.run(go)
    return got


def test_log_levels_in_the_handshake_era(app):
    warn = _logs(app, "legacy", set_level="warning")
    debug = _logs(app, "legacy", set_level="debug")
    assert warn and {lvl for lvl, _ in warn} == {"warning"}
    assert any("check falls ball" in m for _, m in warn)  # the failed check, as a warning
    levels = {lvl for lvl, _ in debug}
    assert {"debug", "info", "notice", "warning"} <= levels
    assert any(m.startswith("analyze:") for lvl, m in debug if lvl == "info")  # stage messages
    assert any("support" in m and "guessed" in m for lvl, m in debug if lvl == "notice")


def test_log_levels_are_a_per_request_opt_in_on_2026(app):
    assert _logs(app, "auto") == []  # no opt-in, no messages
    notice = _logs(app, "auto", opt_in="notice")
    assert notice and {lvl for lvl, _ in notice} <= {"notice", "warning"} and any(lvl == "warning" for lvl, _ in notice)


# -- over the real transports --------------------------------------------------------------

async def _converse(c, mode: str) -> tuple:
    """Ask-back, logs and an artifact subscription on one connection."""
    if mode == "legacy":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            await c.set_logging_level("info")
    r = await c.call_tool("animate", PUSH)
    rid = r.structured_content["run_id"]
    scene = f"physlayer://runs/{rid}/scene.json"
    updates: list = []
    if mode == "legacy":
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            await c.subscribe_resource(scene)
        await c.call_tool("build_layers", {"run_id": rid, "count": 2})
        await anyio.sleep(0.3)
    else:
        async with c.listen(resource_subscriptions=[scene]) as sub:
            async def collect():
                async for e in sub:
                    updates.append(e.uri)

            async with anyio.create_task_group() as tg:
                tg.start_soon(collect)
                await c.call_tool("build_layers", {"run_id": rid, "count": 2})
                await anyio.sleep(0.3)
                tg.cancel_scope.cancel()
    return r, scene, updates


def _client_kw(mode: str, logs: list, seen: list, notes: list) -> dict:
    async def on_log(p):
        logs.append((p.level, str(p.data)))

    async def on_message(m):
        uri = getattr(getattr(m, "params", None), "uri", None)
        if uri:
            notes.append(str(uri))

    return {"mode": mode, "elicitation_callback": answering("accept", last_choice, seen), "logging_callback": on_log,
            "message_handler": on_message, "log_level": "info" if mode == "auto" else None}


def _check_conversation(result, seen, logs, notes) -> None:
    r, scene, listened = result
    assert seen and seen[0].message == "Which ball do you mean?"
    assert r.structured_content["targets"] == ["ball_2"]
    assert any(lvl == "info" and m.startswith("analyze:") for lvl, m in logs), logs[:5]
    assert not any(lvl == "debug" for lvl, _ in logs)
    assert scene in notes + listened


@pytest.mark.parametrize("mode", MODES)
def test_conversation_over_stdio(root, mode):
    import os
    import sys

    from mcp import StdioServerParameters

    env = {k: v for k, v in os.environ.items() if k != "PHYSLAYER_MCP_TOKEN"}
    params = StdioServerParameters(command=sys.executable, args=["-m", "physlayer_agent", "mcp", "--root", str(root)],
                                   env=env, cwd=str(root))
    logs: list = []
    seen: list = []
    notes: list = []

    async def go():
        async with mcp.Client(params, **_client_kw(mode, logs, seen, notes)) as c:
            return await _converse(c, mode)

    _check_conversation(anyio.run(go), seen, logs, notes)


@pytest.mark.parametrize("mode", MODES)
def test_conversation_over_http(root, mode):
    from test_server_transports import HttpServer

    logs: list = []
    seen: list = []
    notes: list = []

    async def go(server):
        async with server.client(**_client_kw(mode, logs, seen, notes)) as c:
            return await _converse(c, mode)

    with HttpServer(root) as server:
        result = anyio.run(go, server)
    _check_conversation(result, seen, logs, notes)


def test_stage_results_become_log_notes_at_their_level():
    from physlayer_agent.planning import PlanResult
    from physlayer_agent.server.logs import stage_notes
    from tests.builders import good_plan, scene_with

    data = good_plan().model_dump(mode="json")
    data["objects"][0]["static"] = True
    plan = type(good_plan()).model_validate(data)
    notes = stage_notes(PlanResult(status="ok", plan=plan, attempts=2))
    assert notes[0] == ("info", "plan: ok after 2 attempt(s) (offline)")
    assert (("notice", f"object {plan.objects[0].object_id} made static at t=0 (plan: static=true)")) in notes
    scene = scene_with("cup", "book").model_copy(update={"camera": scene_with("cup").camera.model_copy(
        update={"horizon_source": "default"})})
    levels = dict((m.split(" ")[0], lvl) for lvl, m in stage_notes(scene))
    assert levels == {"analyze:": "info", "horizon": "notice"}
    refused = stage_notes(PlanResult(status="unsupported", plan=None, attempts=1, unsupported="unsupported: 'x'"))
    assert ("warning", "plan: unsupported: 'x'") in refused
