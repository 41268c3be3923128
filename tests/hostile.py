"""Hostile files for the input tests: a world of photos, plans and traps built in code.

Everything is made here from scikit-image's coffee photo and bytes written by hand: a
decompression bomb (a PNG that declares 30000x30000 1-bit pixels in ~100 KB), a truncated
PNG, a plan nested 100000 levels deep, a 5 MB rationale, invalid UTF-8, a phone photo with an
EXIF orientation, links that point outside the root.
"""

from __future__ import annotations

import hashlib
import json
import re
import struct
import zlib
from pathlib import Path

import numpy as np

CUP_BOX = "cup=90,5,220,150"  # on the coffee photo at half size (300x200)


def bomb_png(path: Path, width: int, height: int) -> Path:
    """A valid 1-bit greyscale PNG of ``width`` x ``height`` zeros, compressed as it streams."""
    def chunk(kind: bytes, data: bytes) -> bytes:
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    row = b"\x00" + b"\x00" * ((width + 7) // 8)
    z = zlib.compressobj(9)
    body = b"".join(z.compress(row) for _ in range(height)) + z.flush()
    ihdr = struct.pack(">IIBBBBB", width, height, 1, 0, 0, 0, 0)
    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", body) + chunk(b"IEND", b""))
    return path


def exif_rotated_jpeg(path: Path, rgb: np.ndarray) -> Path:
    """A JPEG stored sideways with EXIF orientation 6 (display = rotate 90 degrees clockwise)."""
    from PIL import Image

    stored = np.ascontiguousarray(np.rot90(rgb, 1))  # what a phone writes before the tag turns it back
    im = Image.fromarray(stored)
    exif = Image.Exif()
    exif[0x0112] = 6
    im.save(path, "JPEG", quality=92, exif=exif.tobytes())
    return path


def deep_json(levels: int) -> str:
    return '{"a": ' * levels + "1" + "}" * levels


def push_plan(**over) -> dict:
    plan = {"instruction": "push the cup to the left", "task_type": "control", "targets": ["cup"],
            "objects": [{"object_id": "cup", "mass_kg": 0.3, "friction": 0.4, "elasticity": 0.2}],
            "control": {"actions": [{"object_id": "cup", "kind": "impulse", "vector": {"x": -0.6, "y": 0, "z": 0}}]},
            "simulation": {"steps": 20, "size": 128}}
    plan.update(over)
    return plan


def insert_plan(image_file: str) -> dict:
    return {"instruction": "drop the picture on the table", "task_type": "insert", "targets": ["new_pic"],
            "insert": {"object_id": "new_pic", "label": "picture", "sprite": "image", "image_file": image_file,
                       "position": {"x": 150, "y": 20}, "size_px": 30},
            "simulation": {"steps": 20, "size": 128}}


def build_world(base: Path, coffee: np.ndarray) -> dict[str, Path]:
    """Photos, plans and traps under ``base/root``; a secret outside it."""
    from PIL import Image

    root, outside = base / "root", base / "outside"
    root.mkdir(parents=True)
    outside.mkdir()
    small = np.ascontiguousarray(coffee[::2, ::2])
    Image.fromarray(small).save(root / "photo.png")
    Image.fromarray(small).save(outside / "secret.png")
    (root / "link_out.png").symlink_to(outside / "secret.png")
    (root / "empty.png").write_bytes(b"")
    (root / "text.png").write_text("hello, not an image")
    data = (root / "photo.png").read_bytes()
    (root / "truncated.png").write_bytes(data[: len(data) // 3])
    (root / "folder.png").mkdir()
    bomb_png(root / "bomb.png", 16000, 16000)
    bomb_png(root / "bigbomb.png", 30000, 30000)
    exif_rotated_jpeg(root / "phone.jpg", small)
    np.save(root / "depth_wrong.npy", np.ones((10, 10), np.float32))
    (root / "depth_text.npy").write_text("not numpy")
    (root / "depth.txt").write_text("1 2 3")
    (root / "deep.json").write_text(deep_json(100_000))
    huge = push_plan(rationale="x" * 5_000_000)
    (root / "huge.json").write_text(json.dumps(huge))
    (root / "badutf8.json").write_bytes(b'{"instruction": "push \xff\xfe the cup"}')
    (root / "list.json").write_text("[]")
    (root / "nan.json").write_text(json.dumps(push_plan()).replace('"mass_kg": 0.3', '"mass_kg": NaN'))
    heavy = {"object_id": "cup", "mass_kg": 99, "friction": 0.4, "elasticity": 0.2}
    both = push_plan(targets=["sofa"], objects=[heavy])
    (root / "both.json").write_text(json.dumps(both))
    (root / "frames0.json").write_text(json.dumps(push_plan(simulation={"steps": 20, "frames": 0})))
    for name, target in (("ins_abs", "/etc/passwd"), ("ins_rel", "../outside/secret.png"),
                         ("ins_out", str(outside / "secret.png")), ("ins_missing", "missing.png"),
                         ("ins_link", "link_out.png"), ("ins_bomb", str(root / "bigbomb.png")),
                         ("ins_proc", "/proc/self/environ")):
        (root / f"{name}.json").write_text(json.dumps(insert_plan(target)))
    (root / "supports_bad.json").write_text("{not json")
    (root / "supports_junk.json").write_text("[1, 2]")
    (root / "a_file").write_text("x")
    return {"root": root, "outside": outside}


def folder_hashes(folder: Path) -> dict[str, str]:
    """Every result file (not the history, lock or manifest's own clock) by content."""
    out = {}
    for p in sorted(folder.rglob("*")):
        rel = p.relative_to(folder).as_posix()
        debris = rel.startswith(".staging/") or p.name.startswith(".tmp-")  # a killed run's, not a result
        if p.is_file() and not debris and not rel.startswith(("history", ".lock")) and rel != "manifest.json":
            out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
    manifest = folder / "manifest.json"
    if manifest.exists():
        out["manifest.json#artifacts"] = hashlib.sha256(
            json.dumps(json.loads(manifest.read_text())["artifacts"], sort_keys=True).encode()).hexdigest()
    return out


CLI_FLAG = re.compile(r"(?<![\w-])--[a-z][a-z-]+")


def check_message(text: str, needles: tuple[str, ...]) -> None:
    """<= 2 KB, no traceback, and every needle (field, value, limit) in it."""
    assert len(text.encode()) <= 2048, f"{len(text)} characters: {text[:300]}"
    assert "Traceback" not in text and 'File "' not in text, text
    for n in needles:
        assert n in text, f"{n!r} not in: {text[:600]}"
