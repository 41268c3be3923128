"""The scorecard: totals, a per-case table, and the diff to a previous scorecard.

Written as ``scorecard.json`` (the results, the totals, the diff) and ``scorecard.md``.
Outcome runs are reported per source (real photos apart from built scenes); conversations
by turn (the share of follow-ups that did what was asked, and how many passed the checks). Against the
recorded verdicts: *right on motion* is the share of runs a person judged right; a *false
pass* is a run whose checks passed although the verdict names a failure (the number the
checks must keep at 0); *agreement* is how often "checks passed" equals "verdict right".
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

__all__ = ["totals", "diff", "write_scorecard", "markdown", "save_sheet"]


def _rate(num: int, den: int) -> float | None:
    return round(num / den, 4) if den else None


def _plan_totals(rows: list[dict[str, Any]]) -> dict[str, Any]:
    def rate(key: str) -> float | None:
        vals = [r.get(key) for r in rows if r.get(key) is not None]
        return _rate(sum(bool(v) for v in vals), len(vals))

    return {"n": len(rows), "passed": sum(bool(r.get("passed")) for r in rows), "task": rate("task_ok"),
            "targets": rate("targets_ok"), "direction": rate("direction_ok"), "props": rate("props_ok"),
            "errors": sum(r.get("status") == "error" for r in rows)}


def _outcome_totals(rows: list[dict[str, Any]]) -> dict[str, Any]:
    judged = [r for r in rows if r.get("verdict") is not None]
    right = [r for r in judged if r["verdict"] == "right"]
    false_pass = [r["id"] for r in judged if r.get("checks_passed") and r["verdict"] != "right"]
    agree = sum(bool(r.get("checks_passed")) == (r["verdict"] == "right") for r in judged)
    return {"n": len(rows), "scenes": len({r["scene"] for r in rows}),
            "checks_passed": sum(bool(r.get("checks_passed")) for r in rows),
            "expected_ok": sum(bool(r.get("expected_ok")) for r in rows), "judged": len(judged),
            "right_on_motion": _rate(len(right), len(judged)), "false_passes": false_pass,
            "agreement": _rate(agree, len(judged)), "errors": sum(r.get("status") == "error" for r in rows)}


def _conversation_totals(rows: list[dict[str, Any]]) -> dict[str, Any]:
    turns = [t for r in rows for t in r.get("turns") or []]
    asked = sum(r.get("turns_n") or 0 for r in rows)  # a refused first sentence fails all its turns
    ok = sum(bool(t.get("ok")) for t in turns)
    return {"n": len(rows), "scenes": len({r["scene"] for r in rows}), "turns": asked, "turns_ok": ok,
            "did_what_was_asked": _rate(ok, asked), "checks_passed": sum(bool(t.get("checks_passed")) for t in turns),
            "errors": sum(r.get("status") == "error" for r in rows)}


def totals(results: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {"cases": len(results)}
    for split in ("dev", "test"):
        plan = [r for r in results if r["kind"] == "plan" and r["split"] == split]
        if plan:
            out[f"plan_{split}"] = _plan_totals(plan)
    for source in ("real", "built"):
        rows = [r for r in results if r["kind"] == "outcome" and r["source"] == source]
        if rows:
            out[f"outcome_{source}"] = _outcome_totals(rows)
    outcome = [r for r in results if r["kind"] == "outcome"]
    if outcome:
        out["outcome_all"] = _outcome_totals(outcome)
    conversations = [r for r in results if r["kind"] == "conversation"]
    if conversations:
        out["conversation"] = _conversation_totals(conversations)
    return out


def diff(results: list[dict[str, Any]], previous: dict[str, Any]) -> dict[str, Any]:
    """Cases whose pass/fail or checks changed since ``previous`` (a scorecard.json), new and
    dropped cases, and the change of every total rate."""
    old = {r["id"]: r for r in previous.get("results", [])}
    new = {r["id"]: r for r in results}
    changed = []
    for cid, r in new.items():
        o = old.get(cid)
        if o is None:
            continue
        for key in ("passed", "checks_passed", "expected_ok", "turns_ok"):
            if o.get(key) != r.get(key):
                changed.append({"id": cid, "field": key, "was": o.get(key), "now": r.get(key)})
    rates = {}
    now_t, old_t = totals(results), previous.get("totals", {})
    for group, vals in now_t.items():
        if not isinstance(vals, dict):
            continue
        for k, v in vals.items():
            was = (old_t.get(group) or {}).get(k)
            if isinstance(v, (int, float)) and isinstance(was, (int, float)) and v != was:
                rates[f"{group}.{k}"] = {"was": was, "now": v}
    return {"changed": changed, "new": sorted(set(new) - set(old)), "dropped": sorted(set(old) - set(new)),
            "totals": rates}


def _cell(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "**no**"
    if isinstance(v, list):
        return ", ".join(map(str, v)) or "-"
    return str(v).replace("|", "/")


def markdown(card: dict[str, Any]) -> str:
    commit = card.get("commit") or "?"
    lines = [f"# Scorecard: {card['corpus']}", "", f"provider `{card['provider']}`, commit `{commit}`, "
             f"{card['totals']['cases']} cases", ""]
    t = card["totals"]
    for split in ("dev", "test"):
        p = t.get(f"plan_{split}")
        if p:
            lines += [f"**Planner ({split})**: {p['n']} cases, {p['passed']} passed; task {_pct(p['task'])}, "
                      f"targets {_pct(p['targets'])}, direction {_pct(p['direction'])}, props {_pct(p['props'])}", ""]
    for source in ("real", "built", "all"):
        o = t.get(f"outcome_{source}")
        if o:
            lines += [f"**Outcome runs, {source}**: {o['n']} runs over {o['scenes']} scenes; checks passed "
                      f"{o['checks_passed']}, expected outcome met {o['expected_ok']}; verdicts: {o['judged']} judged, "
                      f"right on motion {_pct(o['right_on_motion'])}, checks agree {_pct(o['agreement'])}, "
                      f"false passes {len(o['false_passes'])} {o['false_passes'] or ''}".rstrip(), ""]
    outcome = [r for r in card["results"] if r["kind"] == "outcome"]
    if outcome:
        lines += ["| case | scene | view | instruction | checks | violations | expected | verdict (motion) | sheet |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for r in outcome:
            sheet = f"[sheet]({r['sheet']})" if r.get("sheet") else "-"
            lines.append(f"| {r['id']} | {r['scene']} ({r['source']}) | {r['view']} | {_cell(r['text'])} | "
                         f"{_cell(r.get('checks_passed'))} | {_cell(r.get('violations'))} | "
                         f"{_cell(r.get('expected_misses') or r.get('expected_ok'))} | {_verdict(r)} | "
                         f"{sheet} |")
        lines.append("")
    lines += _conversation_lines(card)
    plan = [r for r in card["results"] if r["kind"] == "plan"]
    if plan:
        lines += ["| case | split | instruction | task | targets | direction | props | passed |",
                  "|---|---|---|---|---|---|---|---|"]
        for r in plan:
            lines.append(f"| {r['id']} | {r['split']} | {_cell(r['text'])} | {_cell(r.get('task_ok'))} | "
                         f"{_cell(r.get('targets_ok'))} | {_cell(r.get('direction_ok'))} | "
                         f"{_cell(r.get('props_ok'))} | "
                         f"{_cell(r.get('passed'))} |")
        lines.append("")
    d = card.get("diff")
    if d:
        lines += ["## Since the previous scorecard", ""]
        lines += [f"- {c['id']}: {c['field']} {c['was']} -> {c['now']}" for c in d["changed"]] or ["- no case changed"]
        lines += [f"- {k}: {v['was']} -> {v['now']}" for k, v in d["totals"].items()]
        if d["new"]:
            lines.append(f"- new cases: {', '.join(d['new'])}")
        if d["dropped"]:
            lines.append(f"- dropped cases: {', '.join(d['dropped'])}")
        lines.append("")
    return "\n".join(lines)


def _conversation_lines(card: dict[str, Any]) -> list[str]:
    rows = [r for r in card["results"] if r["kind"] == "conversation"]
    t = card["totals"].get("conversation")
    if not rows or not t:
        return []
    lines = [f"**Conversations**: {t['n']} over {t['scenes']} scenes, {t['turns']} follow-up turns; did what was "
             f"asked {t['turns_ok']} ({_pct(t['did_what_was_asked'])}), checks passed {t['checks_passed']}", "",
             "| case | turn | instruction | read as | did what was asked | misses | checks | sheet |",
             "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        first = f"[sheet]({r['first_sheet']})" if r.get("first_sheet") else "-"
        lines.append(f"| {r['id']} | 1 | {_cell(r['text'])} | first instruction | - | {_cell(r.get('reason'))} | - | "
                     f"{first} |")
        for turn in r.get("turns") or []:
            sheet = f"[sheet]({turn['sheet']})" if turn.get("sheet") else "-"
            lines.append(f"| {r['id']} | {turn['turn']} | {_cell(turn['text'])} | {_cell(turn['read_as'])} | "
                         f"{_cell(turn['ok'])} | {_cell(turn['why'])} | {_cell(turn['checks_passed'])} | {sheet} |")
    return [*lines, ""]


def _verdict(r: dict[str, Any]) -> str:
    look = r.get("appearance") or []
    return _cell(r.get("verdict")) + (f" (looks: {', '.join(look)})" if look else "")


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}%"


def write_scorecard(out: str | Path, corpus: str, provider: str, results: list[dict[str, Any]],
                    previous: str | Path | None = None, commit: str | None = None) -> dict[str, Any]:
    """scorecard.json + scorecard.md in ``out``; returns the scorecard dict."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    card: dict[str, Any] = {"corpus": corpus, "provider": provider, "commit": commit, "totals": totals(results),
                            "results": results}
    if previous is not None:
        card["diff"] = diff(results, json.loads(Path(previous).read_text(encoding="utf-8")))
    (out / "scorecard.json").write_text(json.dumps(card, indent=1, default=str), encoding="utf-8")
    (out / "scorecard.md").write_text(markdown(card), encoding="utf-8")
    return card


def save_sheet(sheet: Path, out: Path, name: str) -> str | None:
    """A run's contact sheet kept as ``out/sheets/<name>.jpg`` (JPEG: a scorecard of 50 runs
    stays a few MB); its path relative to ``out``, or None when the run made no sheet."""
    if not sheet.is_file():
        return None
    from ..imageio import encode_image, read_image

    dest = out / "sheets" / f"{name}.jpg"
    dest.parent.mkdir(parents=True, exist_ok=True)
    dest.write_bytes(encode_image(read_image(sheet), ".jpg"))
    return str(dest.relative_to(out))
