"""physlayer analyze IMAGE: photo -> scene.json, masks, depth, background, intrinsics, sheet."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from .checks import add_wait_argument, check_args, check_label


def register(sub) -> None:
    p = sub.add_parser(
        "analyze",
        help="photo -> scene: segment objects, estimate depth, layers, supports, inpaint, intrinsics",
        description="Analyse a photo into a Scene (scene.json + masks/*.png, depth.npy, background.png, "
        "normals.npy, albedo.png, shading.npy, scene_sheet.png) in a run folder. Without --object, "
        "objects are proposed automatically and labelled by colour and shape.",
    )
    p.add_argument("image", metavar="IMAGE", help="the photo (PNG, JPEG, ...)")
    p.add_argument("-o", "--out", metavar="RUN_DIR", help="run folder (default: runs/<image name>)")
    add_perception_arguments(p)
    p.add_argument("--json", action="store_true", help="print the scene as JSON instead of a summary")
    add_wait_argument(p)
    p.set_defaults(run=run)


def add_perception_arguments(p) -> None:
    """Perception flags, shared with ``physlayer animate``."""
    p.add_argument("--object", dest="objects", action="append", default=[], metavar="LABEL=x0,y0,x1,y1|LABEL@x,y|LABEL=mask.png",
                   help="an object by box or point in image pixels, or by a mask image of the photo's size "
                        "(non-zero = the object, e.g. SAM output); repeat for several")
    p.add_argument("--depth", metavar="FILE", help="depth map: float .npy or 16-bit PNG (mm), same size as the image")
    p.add_argument("--depth-model", metavar="M.onnx", help="Depth Anything V2 / MiDaS ONNX model")
    p.add_argument("--depth-normalize", choices=["auto", "imagenet", "unit"], default="auto",
                   help="input normalisation of --depth-model (default: auto)")
    p.add_argument("--sam-encoder", metavar="E.onnx", help="SAM / MobileSAM / EfficientSAM encoder")
    p.add_argument("--sam-decoder", metavar="D.onnx", help="SAM / MobileSAM / EfficientSAM decoder")
    p.add_argument("--inpaint-model", metavar="LAMA.onnx", help="LaMa ONNX inpainting model")
    p.add_argument("--inpaint", choices=["patch", "shiftmap", "telea", "ns", "fsr"], default="patch",
                   help="embedded inpainting: patch (exemplar patches, edges first; default), "
                        "shiftmap (xphoto), telea, ns, fsr")
    p.add_argument("--horizon", type=float, metavar="ROW", help="horizon row (default: estimated)")
    p.add_argument("--fov", type=float, default=60.0, metavar="DEG", help="horizontal field of view (default 60)")
    p.add_argument("--focal", type=float, metavar="PX", help="focal length in pixels (overrides --fov)")
    p.add_argument("--camera-height", type=float, metavar="M", help="camera height above the supporting plane, m "
                   "(default: from objects of a standard size such as a mug or a person, else 1)")
    p.add_argument("--view", choices=["side", "top", "auto"], default="auto",
                   help="side (gravity down the image), top (looking down on a table), or auto (default): side "
                   "unless an object lies inside another's outline and would drop through it seen from the side")
    p.add_argument("--supports", metavar="FILE.json", help="support geometry to use instead of the estimate "
                   "(a JSON list of {id, kind, segment: {a: {x, y}, b: {x, y}}, layers})")
    p.add_argument("--surface", dest="surfaces", action="append", default=[],
                   metavar="LABEL=x0,y0,x1,y1|LABEL=mask.png",
                   help="a surface things stand on (shelf, table, floor) or a wall, by box (its top edge, with "
                   "its real x-extent) or mask file; repeat for several; wins over detected ones")
    p.add_argument("--max-pixels", type=int, default=40_000_000, metavar="N", help="refuse larger images (default 40e6)")


def analyze_options(args: argparse.Namespace):
    """AnalyzeOptions from the parsed perception flags (validated)."""
    from ..perception import AnalyzeOptions, parse_object_hint
    from ..perception.io import load_supports_file
    from ..perception.surfaces import parse_surface_hint

    check_args(args, args.image if getattr(args, "image", None) else None)
    hints = [parse_object_hint(t) for t in args.objects]
    for h in hints:
        check_label(h.label)
    surfaces = [parse_surface_hint(t) for t in getattr(args, "surfaces", [])]
    supports = load_supports_file(args.supports) if args.supports else None
    options = AnalyzeOptions(
        objects=hints, depth_file=args.depth, depth_model=args.depth_model, depth_normalize=args.depth_normalize,
        sam_encoder=args.sam_encoder, sam_decoder=args.sam_decoder, inpaint_model=args.inpaint_model,
        inpaint=args.inpaint, horizon_row=args.horizon, fov_deg=args.fov, focal_px=args.focal,
        camera_height_m=args.camera_height, view=args.view, max_pixels=args.max_pixels, supports=supports,
        surfaces=surfaces,
    )
    options.validate()
    return options


def run(args: argparse.Namespace) -> int:
    from ..perception import analyze
    from ..rundir import RunDir

    options = analyze_options(args)  # every input checked before the folder is touched
    out = Path(args.out) if args.out else Path("runs") / (Path(args.image).stem or "run")
    run = RunDir(out)
    with run.transaction("analyze", wait=args.wait, command="analyze"):
        scene = analyze(args.image, run, options)
    if args.json:
        print(scene.model_dump_json(indent=2))
        return 0
    cam = scene.camera
    print(f"scene: {out / 'scene.json'}  ({scene.image.width}x{scene.image.height}, {scene.view} view)")
    print(f"camera: f={cam.focal_px:.1f}px ({cam.focal_source}), horizon row {cam.horizon_row:.1f} ({cam.horizon_source}); "
          f"depth {scene.depth_source} [{scene.depth_units}]")
    for o in scene.objects:
        b = o.box
        print(f"  {o.id:<16} {o.label!r:<28} box=({b.x0:.0f},{b.y0:.0f},{b.x1:.0f},{b.y1:.0f}) area={o.area_px} "
              f"depth={o.depth:.2f} ({o.depth_source}) layer={o.layer} material={o.material or '-'} score={o.score or 0:.2f}")
    print("layers: " + "; ".join(f"{l.index}: {l.depth_min:.2f}-{l.depth_max:.2f} {l.object_ids}" for l in scene.layers))
    print("surfaces: " + ", ".join(f"{s.id}({s.kind}, {s.source})" for s in scene.surfaces))
    for o in scene.objects:
        held = ", ".join(o.held_by) or "nothing (airborne)"
        print(f"  {o.id} held by: {held}" + (" [held still]" if o.held_static else ""))
    if scene.contact_groups:
        print("contact groups: " + "; ".join(", ".join(g) for g in scene.contact_groups))
    from ..perception.settle import settle_summary
    from .animate import view_line

    if scene.view_source != "given":
        print(view_line(scene))
    line = settle_summary(scene.settle)
    if line:
        print("settle (t=0): " + line)
    d = scene.light.direction
    print(f"light: dir=({d.x:.2f},{d.y:.2f},{d.z:.2f}) ambient={scene.light.ambient:.2f} intensity={scene.light.intensity:.2f}")
    print("times ms: " + json.dumps(scene.timings_ms))
    sys.stdout.flush()
    return 0
