"""The batch summary: ``summary.csv`` and ``summary.md`` (one row per job: status, exit code,
time, checks, quality figures, where it came from) and ``contact_sheet.png`` (four frames of
every video, a grey tile with the message for a job without one)."""

from __future__ import annotations

import csv
import io
from pathlib import Path
from typing import Any

__all__ = ["write_summary", "COLUMNS", "QUALITY"]

QUALITY = ("motion_mean_px", "background_psnr_db", "temporal_flicker")
COLUMNS = ("id", "line", "status", "exit_code", "source", "seconds", "cpu_s", "attempt", "task_type", "checks_passed",
           "violations", *QUALITY, "peak_rss_mb", "worker", "run_dir", "message")
_ROWS_PER_SHEET = 60
_THUMB_H = 96
_LABEL_W = 260


def _row(rec: dict[str, Any]) -> dict[str, Any]:
    q = rec.get("quality") or {}
    row = {c: rec.get(c) for c in COLUMNS}
    for name in QUALITY:
        value = q.get(name)
        row[name] = round(value, 4) if isinstance(value, float) else value
    msg = rec.get("message") or rec.get("first_violation") or ""
    row["message"] = " ".join(str(msg).split())[:300]  # one line in a table cell
    return row


def write_summary(result: Any) -> dict[str, str]:
    """Write the three files into the batch's output folder; returns {name: path}."""
    from ..rundir import RunDir

    run = RunDir(result.out)
    rows = [_row(r) for r in result.records]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=COLUMNS, lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    files = {"csv": str(run.write_text("summary.csv", buf.getvalue(), stage="batch")),
             "markdown": str(run.write_text("summary.md", _markdown(result, rows), stage="batch"))}
    for n, path in enumerate(_contact_sheets(run, result.records)):
        files["contact_sheet" if n == 0 else f"contact_sheet_{n + 1}"] = str(path)
    return files


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.3g}"
    return str(value).replace("|", "\\|")


def _markdown(result: Any, rows: list[dict[str, Any]]) -> str:
    counts: dict[str, int] = {}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    ran = sum(1 for r in rows if r["source"] == "run")
    head = ", ".join(f"{n} {s}" for s, n in sorted(counts.items()))
    cols = ("id", "status", "exit_code", "source", "seconds", "attempt", "checks_passed", "violations", *QUALITY,
            "peak_rss_mb", "message")
    lines = [f"# Batch summary: {len(rows)} jobs ({head})", "",
             f"{ran} run now, {len(rows) - ran} resumed or duplicate; {result.seconds:.1f} s wall time.", "",
             "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_cell(r[c]) for c in cols) + " |" for r in rows]
    lines += ["", "Contact sheet: `contact_sheet.png` (four frames of each video)."]
    return "\n".join(lines) + "\n"


def _frames(video: Path, n: int = 4) -> list:
    import cv2

    cap = cv2.VideoCapture(str(video))
    try:
        total = int(cap.get(cv2.CAP_PROP_FRAME_COUNT))
        out = []
        for k in range(n):
            cap.set(cv2.CAP_PROP_POS_FRAMES, round(k * max(total - 1, 0) / (n - 1)))
            ok, frame = cap.read()
            if ok:
                out.append(frame)
        return out
    finally:
        cap.release()


def _tile_row(rec: dict[str, Any]):
    import cv2
    import numpy as np

    run_dir = rec.get("run_dir")
    video = (rec.get("outputs") or {}).get("video")
    frames = _frames(Path(run_dir) / video) if run_dir and video else []
    thumbs = [cv2.resize(f, (max(1, round(f.shape[1] * _THUMB_H / f.shape[0])), _THUMB_H)) for f in frames]
    label = np.full((_THUMB_H, _LABEL_W, 3), 32 if thumbs else 70, np.uint8)
    status = str(rec.get("status"))
    colour = (90, 200, 90) if status == "ok" else (60, 170, 230) if status == "checks-failed" else (80, 80, 230)
    text = [str(rec.get("id"))[:34], f"{status} (exit {rec.get('exit_code')})", str(rec.get("source") or "")]
    if not thumbs:
        msg = " ".join(str(rec.get("message") or "").split())
        text += [msg[i:i + 40] for i in range(0, min(len(msg), 80), 40)]
    for k, t in enumerate(text):
        cv2.putText(label, t, (6, 18 + 17 * k), cv2.FONT_HERSHEY_SIMPLEX, 0.42, colour if k == 1 else (230, 230, 230),
                    1, cv2.LINE_AA)
    return np.concatenate([label, *thumbs], axis=1)


def _contact_sheets(run: Any, records: list[dict[str, Any]]) -> list[Path]:
    import numpy as np

    paths = []
    for page, start in enumerate(range(0, len(records), _ROWS_PER_SHEET)):
        rows = [_tile_row(r) for r in records[start:start + _ROWS_PER_SHEET]]
        width = max(r.shape[1] for r in rows)
        sheet = np.full((len(rows) * (_THUMB_H + 4), width, 3), 16, np.uint8)
        for k, r in enumerate(rows):
            y = k * (_THUMB_H + 4)
            sheet[y:y + _THUMB_H, :r.shape[1]] = r
        name = "contact_sheet.png" if page == 0 else f"contact_sheet_{page + 1}.png"
        paths.append(run.write_image(name, sheet[:, :, ::-1], stage="batch"))  # rows are BGR; write_image takes RGB
    return paths
