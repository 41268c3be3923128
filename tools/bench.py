"""The benchmark suite of issue 8: `animate` end to end, real photos, scaling, peak memory.

    python tools/bench.py                    # everything, writes docs/benchmarks.md (~3-4 min on 2 cores)
    python tools/bench.py --quick            # 1 timed run per case, no sub-benchmarks
    python tools/bench.py --repeat 5 --out /tmp/bench.md
    python tools/bench.py --one demo-control-16 --json   # one cold run in this process (used for memory)

Headline (issue 8): ``animate`` on a 512x512 photo with 3 given objects, offline planner:
16 frames <= 2.0 s wall, the default smooth video (every step, 161 frames) <= 3.0 s. Timed
in one warm process: the very first ``animate`` call pays the lazy imports and first-call
costs (reported as the cold run) and is the warm-up; the medians are over ``--repeat`` runs after it. Each headline
configuration also runs once in a fresh process (``--one``), which gives its cold wall time
and peak memory; the astronaut cases also run as the literal ``physlayer animate`` command.

Every run checks the instruction's predicate on the trajectory (the cup moved left, the
book is gone, the ball fell), not only the physics checks, so a fast wrong answer shows up.
The report is markdown, printed and written to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

TARGETS_S = {"16": 2.0, "smooth": 3.0}  # issue 8, wall seconds on the 2-core machine
FRAMES = {"16": {"frames": 16}, "smooth": {}}  # sim_overrides; {} = every step of 160 -> 161 frames
STAGES = ("analyze", "plan+simulate", "render", "total")

# Real photos and the boxes a user would type, chosen by looking at each picture.
PHOTOS = {
    "astronaut": {"hints": ["flag=0,0,95,300", "shuttle=355,0,470,275", "helmet=275,340,505,512"]},
    "coffee": {"hints": ["cup=172,15,410,300", "spoon=320,65,425,325", "saucer=75,70,480,390"]},
    "rocket": {"hints": ["rocket=300,125,345,410", "tower=0,0,95,420", "gantry=555,0,640,427"]},
    "china": {"hints": ["pagoda=60,28,370,395", "trees=550,135,640,427", "island=420,220,500,245"]},
}


@dataclass
class Case:
    name: str
    photo: str  # demo | astronaut | coffee | rocket | china
    instruction: str
    # what the instruction must make happen, checked on the trajectory (image axes, y down):
    # ({"kind": moves|falls|gone|collides, "label": ..., ["direction": (x, y, z)], ["other": ...]}, ...)
    expect: tuple = ()
    sim: dict = field(default_factory=dict)  # sim_overrides
    size: int = 512  # demo photo size (real photos have their own)
    view: str = "side"
    render_size: int | None = None  # None: the animate default (plan's simulation.size, 512)
    target_s: float | None = None


def demo_cases() -> list[Case]:
    from physlayer_agent.demo.scene import DEMO_TASKS

    out = []
    for fr in ("16", "smooth"):
        for name, task in DEMO_TASKS.items():
            out.append(Case(f"demo-{name}-{fr}", "demo", task.instruction, task.expect, FRAMES[fr], target_s=TARGETS_S[fr]))
    return out


ASTRONAUT = {
    "control": ("push the flag to the right", ({"kind": "moves", "label": "flag", "direction": (1.0, 0.0, 0.0)},)),
    # on the shuttle model: a ball dropped on the helmet bounces off the bottom edge of the picture
    # (left_frame) and the offline planner's retries do not cure it
    "insert": ("drop a red rubber ball on the shuttle",
               ({"kind": "falls", "label": "red rubber ball"}, {"kind": "collides", "label": "red rubber ball", "other": "shuttle"})),
}


def headline_cases() -> list[Case]:
    cases = demo_cases()
    for fr in ("16", "smooth"):
        for task, (text, expect) in ASTRONAUT.items():
            cases.append(Case(f"astronaut-{task}-{fr}", "astronaut", text, expect, FRAMES[fr], target_s=TARGETS_S[fr]))
    return cases


def photo_cases() -> list[Case]:
    return [
        # seen from above: in the side view the cup, standing in the saucer on the same layer,
        # is thrown out of the picture whatever is pushed
        Case("coffee-control-16-top", "coffee", "push the cup to the left",
             ({"kind": "moves", "label": "cup", "direction": (-1.0, 0.0, 0.0)},), FRAMES["16"], view="top"),
        Case("rocket-remove-16", "rocket", "remove the tower", ({"kind": "gone", "label": "tower"},), FRAMES["16"]),
        Case("china-insert-16", "china", "drop a red rubber ball on the pagoda",
             ({"kind": "falls", "label": "red rubber ball"}, {"kind": "collides", "label": "red rubber ball", "other": "pagoda"}),
             FRAMES["16"]),
    ]


def all_cases() -> dict[str, Case]:
    return {c.name: c for c in headline_cases() + photo_cases()}


# -- photos ------------------------------------------------------------------------------
def load_photo(name: str, size: int = 512):
    """(RGB uint8 array, --object hints)."""
    if name == "demo":
        from physlayer_agent.demo.scene import render_demo_scene

        s = render_demo_scene(size)
        return s.image, list(s.hints)
    if name == "china":
        from sklearn.datasets import load_sample_image

        return load_sample_image("china.jpg"), PHOTOS[name]["hints"]
    from skimage import data

    return getattr(data, name)(), PHOTOS[name]["hints"]


def photo_file(case: Case, tmp: Path) -> tuple[Path, list[str]]:
    """The photo as a PNG file, as the CLI would get it (decoding is part of the timed run), and
    its hints; cached in ``tmp`` so that fresh processes (--one) need not draw the demo scene."""
    import cv2

    path = tmp / f"{case.photo}-{case.size}.png"
    side = path.with_suffix(".hints.json")
    if path.exists() and side.exists():
        return path, json.loads(side.read_text())
    rgb, hints = load_photo(case.photo, case.size)
    cv2.imwrite(str(path), rgb[..., ::-1])
    side.write_text(json.dumps(hints))
    return path, hints


# -- one run -----------------------------------------------------------------------------
def run_case(case: Case, tmp: Path, tag: str) -> dict:
    """One ``animate`` call into a fresh run folder; wall time, stage timings, checks, predicate."""
    from physlayer_agent.errors import PhysicsCheckFailed
    from physlayer_agent.perception import AnalyzeOptions, parse_object_hint
    from physlayer_agent.pipeline import animate
    from physlayer_agent.synthesis import RenderOptions

    path, hints = photo_file(case, tmp)
    out = tmp / "runs" / f"{case.name}-{tag}"
    t = time.perf_counter()
    try:
        summary = animate(str(path), case.instruction, out,
                          analyze_options=AnalyzeOptions(objects=[parse_object_hint(h) for h in hints], view=case.view),
                          provider="offline", render_options=RenderOptions(size=case.render_size),
                          planner_kwargs={"sim_overrides": case.sim} if case.sim else None)
    except PhysicsCheckFailed as e:
        summary = e.report
    wall = time.perf_counter() - t
    res = {"case": case.name, "wall_s": wall, "timings_s": dict(summary.timings_s), "attempts": summary.attempts,
           "checks_passed": summary.checks_passed, "task_type": summary.task_type,
           "violations": [f"{v.get('loc')}: {v.get('msg')}"[:160] for v in summary.violations[:3]]}
    res.update(inspect_run(out, case.expect))
    shutil.rmtree(out, ignore_errors=True)  # keep the temp folder small over ~100 runs
    return res


def inspect_run(run: Path, expect) -> dict:
    """Frame count and video size from render.json, and whether the expectations hold."""
    out: dict = {"frames": None, "video": None, "predicate": None, "predicate_notes": []}
    try:
        r = json.loads((run / "render.json").read_text())
        out["frames"], out["video"] = r.get("frame_count"), f"{r.get('video_width')}x{r.get('video_height')}"
    except (OSError, ValueError):
        pass
    if not expect:
        return out
    try:
        scene = json.loads((run / "scene.json").read_text())
        plan = json.loads((run / "plan.json").read_text())
        traj = json.loads((run / "trajectory.json").read_text())
    except (OSError, ValueError) as e:
        out["predicate"], out["predicate_notes"] = False, [f"missing output: {e}"]
        return out
    ids = {o["label"]: o["id"] for o in scene["objects"]}
    if plan.get("insert"):
        ids.setdefault(plan["insert"]["label"], plan["insert"]["object_id"])
    ok, notes = True, []
    for e in expect:
        label = e["label"]
        oid = ids.get(label) or (plan["insert"]["object_id"] if plan.get("insert") and label not in ids else label)
        good, note = _predicate(e, oid, ids, traj)
        ok &= good
        if not good:
            notes.append(note)
    out["predicate"], out["predicate_notes"] = ok, notes
    return out


def _predicate(e: dict, oid: str, ids: dict, traj: dict) -> tuple[bool, str]:
    kind = e["kind"]
    track = next((t for t in traj["tracks"] if t["id"] == oid), None)
    if kind == "gone":
        return bool(track and track.get("removed")), f"{oid} not removed"
    if kind == "collides":
        other = ids.get(e["other"], e["other"])
        hit = any({ev["a"], ev["b"]} == {oid, other} for ev in traj.get("events", []))
        return hit, f"{oid} never touches {other}"
    states = [s for f in traj["frames"] for s in f["objects"] if s["id"] == oid]
    if len(states) < 2:
        return False, f"{oid} not in the trajectory"
    dx, dy = states[-1]["x"] - states[0]["x"], states[-1]["y"] - states[0]["y"]
    if kind == "falls":
        # lowest point reached, not the end: a ball may bounce back up
        drop = max(s["y"] for s in states) - states[0]["y"]
        return drop >= 10, f"{oid} drops {drop:.0f} px (< 10)"
    if kind == "moves":
        d = e["direction"]
        along = dx * d[0] + dy * d[1]
        return along >= 10, f"{oid} moves {along:.0f} px along ({d[0]:g}, {d[1]:g}); moved ({dx:.0f}, {dy:.0f})"
    return True, ""


# -- sections ----------------------------------------------------------------------------
def repeat_case(case: Case, tmp: Path, n: int) -> dict:
    runs = [run_case(case, tmp, f"r{i}") for i in range(n)]
    med = {k: statistics.median(r["timings_s"].get(k, float("nan")) for r in runs) for k in STAGES}
    med["wall"] = statistics.median(r["wall_s"] for r in runs)
    last = runs[-1]
    return {"case": case.name, "instruction": case.instruction, "n": n, "median_s": med,
            "min_wall_s": min(r["wall_s"] for r in runs), "max_wall_s": max(r["wall_s"] for r in runs),
            "checks_passed": all(r["checks_passed"] for r in runs), "attempts": max(r["attempts"] for r in runs),
            "predicate": all(r["predicate"] is not False for r in runs),
            "notes": sorted({n for r in runs for n in r["predicate_notes"] + r["violations"]}),
            "frames": last["frames"], "video": last["video"], "target_s": case.target_s}


def objects_scaling(counts, repeat: int) -> list[dict]:
    """Synthetic scene of N polygon objects (tools/bench_physics.build, 1024x768, one layer):
    simulate 160 steps sampled to 16 frames, then render at the animate default (512 long side)."""
    import numpy as np
    from bench_physics import build  # noqa: E402  (tools/ is on sys.path when run as a script)

    from physlayer_agent.physics import simulate
    from physlayer_agent.rundir import RunDir
    from physlayer_agent.synthesis import RenderInputs, RenderOptions, render
    from physlayer_agent.testing.synthetic_render import backdrop

    rows = []
    for n in counts:
        scene, masks, plan = build(n, 1)
        plan = plan.model_copy(update={"simulation": plan.simulation.model_copy(update={"frames": 16})})
        W, H = scene.image.width, scene.image.height
        bg = backdrop(W, H)
        photo = bg.copy()
        rng = np.random.default_rng(n)
        for m in masks.values():
            photo[m > 0] = rng.integers(30, 230, 3)
        sims, rens, steps = [], [], []
        for _ in range(repeat):
            t = time.perf_counter()
            traj = simulate(scene, plan, masks).trajectory
            sims.append(time.perf_counter() - t)
            steps.append(traj.timings_ms.get("step", float("nan")) / 1000)
            inp = RenderInputs(scene=scene, trajectory=traj, photo=photo, background=bg, masks=masks, plan=plan)
            with tempfile.TemporaryDirectory() as d:
                t = time.perf_counter()
                rep = render(inp, RunDir(Path(d) / "run"), RenderOptions())
                rens.append(time.perf_counter() - t)
        rows.append({"objects": n, "simulate_s": statistics.median(sims), "loop_s": statistics.median(steps),
                     "render_s": statistics.median(rens), "total_s": statistics.median(s + r for s, r in zip(sims, rens)),
                     "frames": rep.frame_count, "video": f"{rep.video_width}x{rep.video_height}"})
    return rows


def frames_cases() -> list[Case]:
    from physlayer_agent.demo.scene import DEMO_TASKS

    t = DEMO_TASKS["control"]
    # 240 frames need 240 steps: frames beyond steps + 1 are refused (there are no more states)
    sims = [("16", {"frames": 16}), ("64", {"frames": 64}), ("161 (default)", {}), ("240 (steps 240)", {"frames": 240, "steps": 240})]
    return [Case(f"frames-{label}", "demo", t.instruction, t.expect, sim) for label, sim in sims]


def size_cases() -> list[Case]:
    from physlayer_agent.demo.scene import DEMO_TASKS

    t = DEMO_TASKS["control"]
    return [Case(f"size-{s}", "demo", t.instruction, t.expect, {"frames": 16}, size=s, render_size=s) for s in (256, 512, 1024)]


def one(name: str, photos: Path | None) -> dict:
    """A single cold run in this (fresh) process: imports + animate, with this process's peak RSS."""
    t0 = time.perf_counter()
    case = all_cases()[name]
    with tempfile.TemporaryDirectory(prefix="physlayer-bench-") as tmp:
        photo_file(case, photos or Path(tmp))  # the parent wrote it already: no demo drawing here
        rss0 = peak_rss_mb()
        res = run_case(case, Path(tmp) if photos is None else photos, "cold")
    res["process_s"] = time.perf_counter() - t0
    res["maxrss_before_mb"] = rss0
    res["maxrss_mb"] = peak_rss_mb()
    return res


def peak_rss_mb() -> float:
    """Peak resident memory of this process, MB. VmHWM, not ru_maxrss: Linux carries ru_maxrss
    across exec, so a child spawned by a big parent reports the parent's size (the fork-time
    copy); VmHWM belongs to the address space, which exec replaces."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


# Runs a command and prints its peak RSS: the wrapper is small, so the fork-time copy that
# ru_maxrss counts (see peak_rss_mb) is the wrapper's ~10 MB, not this benchmark's hundreds.
_RSS_WRAPPER = ("import resource, subprocess, sys; c = subprocess.call(sys.argv[1:]); "
                "print('PEAK_RSS_KB=%d' % resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, file=sys.stderr); sys.exit(c)")


def spawn(cmd: list[str]) -> tuple[float, int, str, str]:
    """(wall s from spawn to exit, exit code, stdout, stderr)."""
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    return time.perf_counter() - t, p.returncode, p.stdout, p.stderr


def spawn_rss(cmd: list[str]) -> tuple[float, int, float, str]:
    """Like spawn, plus the peak RSS (MB) of the command's largest process (its own, or an
    ffmpeg encoder's fork-time copy of it), measured through _RSS_WRAPPER."""
    wall, code, out, err = spawn([sys.executable, "-c", _RSS_WRAPPER, *cmd])
    lines = [ln for ln in err.splitlines() if ln.startswith("PEAK_RSS_KB=")]
    rss = int(lines[-1].split("=")[1]) / 1024 if lines else float("nan")
    return wall, code, rss, out + err


def memory(names: list[str], tmp: Path) -> list[dict]:
    rows = []
    for name in names:
        photo_file(all_cases()[name], tmp)
        wall, code, out, err = spawn([sys.executable, str(Path(__file__).resolve()), "--one", name, "--json",
                                      "--photos", str(tmp)])
        try:
            res = json.loads(out)
        except ValueError:
            rows.append({"case": name, "error": f"exit {code}: {(out + err)[-500:]}"})
            continue
        res["spawn_wall_s"] = wall
        rows.append(res)
    return rows


def cli_runs(cases: list[Case], tmp: Path) -> list[dict]:
    """The issue's literal command, ``physlayer animate IMG "..." --object ... [--frames 16]``, in a fresh process."""
    exe = shutil.which("physlayer")
    base = [exe] if exe else [sys.executable, "-m", "physlayer_agent"]
    rows = []
    for c in cases:
        path, hints = photo_file(c, tmp)
        cmd = base + ["animate", str(path), c.instruction, "-o", str(tmp / "cli" / c.name), "--quiet"]
        for h in hints:
            cmd += ["--object", h]
        if "frames" in c.sim:
            cmd += ["--frames", str(c.sim["frames"])]
        wall, code, rss, out = spawn_rss(cmd)
        rows.append({"case": c.name, "wall_s": wall, "exit": code, "maxrss_mb": rss, "target_s": c.target_s,
                     "command": " ".join(["physlayer"] + [f'"{a}"' if " " in a else a for a in cmd[len(base):]]).replace(str(tmp), "$TMP")})
    return rows


SUB_BENCHES = [
    ["tools/bench_cli.py"],
    ["tools/bench_physics.py", "--quick"],
    ["tools/bench_render.py", "--repeat", "3"],
    ["tools/bench_server.py"],
    ["tools/bench_batch.py", "--jobs", "8", "--repeat", "1"],
]


def sub_benchmarks() -> list[dict]:
    rows = []
    for argv in SUB_BENCHES:
        t = time.perf_counter()
        p = subprocess.run([sys.executable, *argv], cwd=ROOT, capture_output=True, text=True)
        rows.append({"command": "python " + " ".join(argv), "exit": p.returncode, "wall_s": time.perf_counter() - t,
                     "stdout": p.stdout.rstrip(), "stderr": p.stderr.strip()[-800:]})
    return rows


# -- report ------------------------------------------------------------------------------
def machine() -> dict:
    import cv2
    import numpy
    import pymunk

    cpu = "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    nproc = subprocess.run(["nproc"], capture_output=True, text=True).stdout.strip() or str(os.cpu_count())
    return {"nproc": nproc, "cpu": cpu, "python": platform.python_version(), "numpy": numpy.__version__,
            "opencv": cv2.__version__, "pymunk": pymunk.version, "platform": platform.platform(),
            "load_avg": os.getloadavg()[0]}


def _verdict(value: float | None, target: float | None) -> str:
    if target is None or value is None:
        return ""
    return f"<= {target:.1f} s **{'met' if value <= target else 'MISSED'}**"


def _ok(r: dict) -> str:
    c = "yes" if r["checks_passed"] else "**NO**"
    p = "yes" if r.get("predicate") else "**NO**"
    return f"{c} / {p}"


def stage_table(rows: list[dict], with_target: bool) -> list[str]:
    head = "| case | instruction | frames | analyze | plan+simulate | render | total | wall (min-max) | checks / predicate | attempts |"
    sep = "|---|---|---:|---:|---:|---:|---:|---:|---|---:|"
    if with_target:
        head, sep = head + " target |", sep + "---|"
    lines = [head, sep]
    for r in rows:
        m = r["median_s"]
        line = (f"| {r['case']} | {r['instruction']} | {r['frames']} | {m['analyze']:.3f} | {m['plan+simulate']:.3f} | "
                f"{m['render']:.3f} | {m['total']:.3f} | **{m['wall']:.3f}** ({r['min_wall_s']:.2f}-{r['max_wall_s']:.2f}) | "
                f"{_ok(r)} | {r['attempts']} |")
        if with_target:
            line += f" {_verdict(m['wall'], r['target_s'])} |"
        lines.append(line)
    notes = [f"- {r['case']}: {n}" for r in rows for n in r["notes"]]
    if notes:
        lines += ["", "Problems seen in these runs:", "", *notes]
    return lines


def report(res: dict) -> str:
    m = res["machine"]
    L = [
        "# PhysLayer benchmarks",
        "",
        f"Generated by `{res['command']}` on {res['date']} (took {res['elapsed_s']:.0f} s).",
        "",
        f"Machine: {m['nproc']} cores, {m['cpu']}; {m['platform']}; Python {m['python']}, numpy {m['numpy']}, "
        f"OpenCV {m['opencv']}, pymunk {m['pymunk']}. Load average {m['load_avg']:.2f} at the start, "
        f"{res['load_end']:.2f} at the end.",
        "",
        "All times are wall seconds (`time.perf_counter`); stage columns are `AnimateSummary.timings_s`, "
        "`wall` is the whole `animate()` call. Medians over "
        f"{res['repeat']} runs in one warm process after one warm-up run (the cold first run below). "
        "'checks' = the physics checks passed; 'predicate' = the instruction really happened in the "
        "trajectory (the target moved the asked way, fell, was removed, touched the named object). "
        "Offline planner, embedded perception defaults (ground-plane depth, GrabCut, Telea inpaint), "
        "OpenCV renderer with relight, shadows, quality figures, sheet and GIF preview on (the CLI defaults).",
        "",
    ]
    if res.get("noise_note"):
        L += [res["noise_note"], ""]
    c = res["cold"]
    L += ["## Headline: `animate`, 512x512 photo, 3 given objects (issue 8)", "",
          "Targets: 16 frames <= 2.0 s, default smooth video (161 frames) <= 3.0 s.", ""]
    L += stage_table(res["headline"], with_target=True)
    L += ["", f"Cold first run in this process ({c['case']}, first calls of every stage): "
          f"wall {c['wall_s']:.3f} s (analyze {c['timings_s'].get('analyze', 0):.3f}, plan+simulate "
          f"{c['timings_s'].get('plan+simulate', 0):.3f}, render {c['timings_s'].get('render', 0):.3f}). "
          "Perception, render and OpenCV are imported just before it (outside its wall), planning, physics "
          "and pymunk inside it; the fresh-process table below has the whole cost, interpreter start included.", ""]
    if res.get("memory"):
        L += ["### Cold process and peak memory", "",
              "Each configuration once in a fresh process (`python tools/bench.py --one CASE --json`): the "
              "process wall from spawn to exit (interpreter start + imports + one run), the run itself, and "
              "peak resident memory of the Python process (VmHWM) before `animate` (interpreter + this "
              "tool's imports) and at the end; the ffmpeg encoder is a separate process and not included.", "",
              "| case | process wall s | animate wall s | analyze | plan+simulate | render | RSS before MB | peak RSS MB | checks / predicate | target (process wall) |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---|---|"]
        for r in res["memory"]:
            if "error" in r:
                L.append(f"| {r['case']} | failed: {r['error'][:200]} |||||||||")
                continue
            t = r["timings_s"]
            case = all_cases()[r["case"]]
            L.append(f"| {r['case']} | {r['spawn_wall_s']:.3f} | {r['wall_s']:.3f} | {t.get('analyze', 0):.3f} | "
                     f"{t.get('plan+simulate', 0):.3f} | {t.get('render', 0):.3f} | {r['maxrss_before_mb']:.0f} | {r['maxrss_mb']:.0f} | "
                     f"{_ok(r)} | {_verdict(r['spawn_wall_s'], case.target_s)} |")
        L.append("")
    if res.get("cli"):
        L += ["### The literal command", "",
              "| command | exit | wall s | peak RSS MB | target |", "|---|---:|---:|---:|---|"]
        for r in res["cli"]:
            L.append(f"| `{r['command']}` | {r['exit']} | {r['wall_s']:.3f} | {r['maxrss_mb']:.0f} | {_verdict(r['wall_s'], r['target_s'])} |")
        L.append("")
    L += ["## Real photos (16 frames)", "",
          "skimage coffee (600x400, `view=top`), rocket (640x427), sklearn china.jpg (640x427), side view unless "
          "named; 3 boxes each, rendered at the default 512 px long side.", ""]
    L += stage_table(res["photos"], with_target=False)
    L += ["", "Boxes: " + "; ".join(f"{k}: {' '.join(v['hints'])}" for k, v in PHOTOS.items()), ""]
    L += ["## Scaling", "", "### Objects (synthetic, physics + render, 16 frames)", "",
          "`tools/bench_physics.build(N, 1)`: N polygon objects (boxes, triangles, L shapes) falling onto a "
          "shared ground in a 1024x768 picture, one pushed; `simulate()` of 160 steps x 8 sub-steps sampled to "
          "16 frames, then `render()` at 512 px long side (no perception, no planner).", "",
          "| objects | simulate s | of which time loop s | render s | total s | video |", "|---:|---:|---:|---:|---:|---|"]
    for r in res["objects"]:
        L.append(f"| {r['objects']} | {r['simulate_s']:.3f} | {r['loop_s']:.3f} | {r['render_s']:.3f} | {r['total_s']:.3f} | "
                 f"{r['frames']} frames {r['video']} |")
    L += ["", "### Frames (demo control task, 512x512, whole `animate`)", ""]
    L += stage_table(res["frames"], with_target=False)
    L += ["", "### Size (demo scene drawn at N x N, boxes at that size, control task, 16 frames, render size = photo size)", ""]
    L += stage_table(res["sizes"], with_target=False)
    if res.get("subs"):
        L += ["", "## Sub-benchmarks", "", "Each run as a subprocess after the measurements above; output verbatim."]
        for s in res["subs"]:
            L += ["", f"### `{s['command']}` (exit {s['exit']}, {s['wall_s']:.0f} s)", ""]
            out = s["stdout"] or "(no output)"
            if all(ln.startswith("|") or not ln.strip() for ln in out.splitlines()):
                L.append(out)
            else:
                L += ["```text", out, "```"]
            if s["exit"] != 0 and s["stderr"]:
                L += ["", "stderr (tail):", "", "```text", s["stderr"], "```"]
    return "\n".join(L) + "\n"


def main(argv: list[str] | None = None) -> int:
    t_start = time.perf_counter()
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0], formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog=__doc__.split("\n\n", 1)[1])
    ap.add_argument("--repeat", type=int, default=3, help="timed runs per case (median), default 3")
    ap.add_argument("--quick", action="store_true", help="1 timed run per case; no sub-benchmarks, no CLI runs")
    ap.add_argument("--out", default=str(ROOT / "docs" / "benchmarks.md"), help="markdown report (default docs/benchmarks.md)")
    ap.add_argument("--one", metavar="CASE", help="one cold run of CASE in this process; with --json print its result")
    ap.add_argument("--json", action="store_true", help="with --one: print the result as JSON")
    ap.add_argument("--photos", metavar="DIR", help=argparse.SUPPRESS)  # --one: photos the parent wrote
    ap.add_argument("--no-memory", action="store_true", help="skip the fresh-process runs")
    args = ap.parse_args(argv)
    if args.one:
        if args.one not in all_cases():
            ap.error(f"--one {args.one!r}: allowed {', '.join(all_cases())}")
        res = one(args.one, Path(args.photos) if args.photos else None)
        print(json.dumps(res, indent=2) if args.json else res)
        return 0
    if args.repeat < 1:
        ap.error(f"--repeat {args.repeat}: allowed >= 1")
    repeat = 1 if args.quick else args.repeat
    res: dict = {"repeat": repeat, "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
                 "command": "python tools/bench.py " + " ".join(sys.argv[1:] if argv is None else argv),
                 "machine": machine()}
    res["command"] = res["command"].rstrip()

    def log(msg: str) -> None:
        print(f"[bench {time.perf_counter() - t_start:6.1f} s] {msg}", file=sys.stderr, flush=True)

    with tempfile.TemporaryDirectory(prefix="physlayer-bench-") as d:
        tmp = Path(d)
        heads = headline_cases()
        log("cold first run (= the warm-up)")
        res["cold"] = run_case(heads[2], tmp, "cold")  # demo-control-16
        res["headline"] = []
        for c in heads:
            log(f"headline {c.name}")
            res["headline"].append(repeat_case(c, tmp, repeat))
        res["photos"] = []
        for c in photo_cases():
            log(f"photo {c.name}")
            res["photos"].append(repeat_case(c, tmp, repeat))
        log("scaling: objects")
        res["objects"] = objects_scaling([1, 4, 16, 64], repeat)
        res["frames"] = []
        for c in frames_cases():
            log(f"scaling {c.name}")
            res["frames"].append(repeat_case(c, tmp, repeat))
        res["sizes"] = []
        for c in size_cases():
            log(f"scaling {c.name}")
            res["sizes"].append(repeat_case(c, tmp, repeat))
        if not args.no_memory:
            names = ["demo-control-16", "demo-control-smooth", "astronaut-control-16", "astronaut-control-smooth"]
            if not args.quick:
                names = [c.name for c in heads]
            log("fresh processes: " + ", ".join(names))
            res["memory"] = memory(names, tmp)
        if not args.quick:
            log("the literal CLI command")
            res["cli"] = cli_runs([c for c in heads if c.name in ("astronaut-control-16", "astronaut-control-smooth")], tmp)
            log("sub-benchmarks")
            res["subs"] = sub_benchmarks()
    res["load_end"] = os.getloadavg()[0]
    res["elapsed_s"] = time.perf_counter() - t_start
    if res["machine"]["load_avg"] > 1.0 or res["load_end"] > 1.0:
        res["noise_note"] = (f"Other work shared the {res['machine']['nproc']} cores while this ran (load average "
                             f"{res['machine']['load_avg']:.2f} -> {res['load_end']:.2f}): wall times are inflated and noisy.")
    text = report(res)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp_out = out.with_suffix(out.suffix + ".tmp")
    tmp_out.write_text(text)
    os.replace(tmp_out, out)  # never a half-written report
    print(text)
    log(f"wrote {out}")
    missed = [r["case"] for r in res["headline"] if r["median_s"]["wall"] > (r["target_s"] or float("inf"))]
    return 1 if missed else 0


if __name__ == "__main__":
    sys.exit(main())
