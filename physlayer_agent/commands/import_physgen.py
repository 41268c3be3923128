"""physlayer import-physgen SCENE_DIR -o RUN_DIR [--semantics physgen|physlayer] [--substeps N] [--layers L] [--json]"""

from __future__ import annotations

import argparse
import json


def register(sub) -> None:
    p = sub.add_parser(
        "import-physgen", help="convert a PhysGen scene folder to a run folder (scene + plan)",
        description="Read a PhysGen scene folder (original.png, inpaint.png, mask.png, depth.npy, normal.npy, "
        "shading.npy, sim.yaml) and write our scene.json, masks, arrays and plan.json into RUN_DIR; then "
        "'physlayer simulate RUN_DIR RUN_DIR/plan.json' and 'physlayer render RUN_DIR' run on it. Exit 0 done, 2 bad input "
        "(nothing written).",
    )
    p.add_argument("scene_dir", metavar="SCENE_DIR", help="PhysGen scene folder")
    p.add_argument("-o", "--out", metavar="RUN_DIR", required=True, help="run folder to write (created if needed)")
    p.add_argument("--layers", choices=("physgen", "depth"), default="physgen",
                   help="physgen (default): every object in one layer, colliding with all others, as PhysGen "
                   "simulates; depth: split into depth layers like a photo analysed by 'physlayer analyze'")
    p.add_argument("--semantics", choices=("physgen", "physlayer"), default="physgen",
                   help="physgen (default): play the scene exactly as PhysGen simulates it (its circle and polygon "
                   "primitives, the push at the body's local origin with its spin, 1 sub-step, t=0 overlaps left to "
                   "pymunk); physlayer: our refinements (traced shapes, settled overlaps, 8 sub-steps)")
    p.add_argument("--substeps", type=int, default=None, metavar="N",
                   help="physics sub-steps per 1/60 s step (default: 1 with physgen semantics, as PhysGen; "
                   "8 with physlayer)")
    p.add_argument("--json", action="store_true", help="print the import report as JSON")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from ..errors import InputFileError
    from ..physgen import import_physgen
    from ..rundir import RunDir

    if not Path(args.scene_dir).is_dir():  # checked before the output folder is touched
        raise InputFileError(args.scene_dir, "no such PhysGen scene folder")
    run = RunDir(args.out)
    with run.transaction("import-physgen", command="import-physgen"):
        res = import_physgen(args.scene_dir, run, layers=args.layers, substeps=args.substeps,
                             semantics=args.semantics)
    if args.json:
        print(json.dumps(res.run.read_json("physgen_import.json"), indent=2))
        return 0
    sim = res.plan.simulation
    view = "side view, gravity on" if sim.gravity else "top view, no gravity"
    print(f"imported {args.scene_dir} -> {res.run.path}")
    print(f"  {len(res.scene.objects)} object(s), {len(res.scene.surfaces)} edge(s), {view}; "
          f"{sim.steps} steps of 1/60 s ({sim.substeps} sub-steps), {sim.frames} frames, {sim.semantics} semantics")
    print("  ids: " + ", ".join(f"{p}->{o}" for p, o in res.id_map.items()))
    for note in res.notes:
        print(f"  note: {note}")
    print(f"  next: physlayer simulate {res.run.path} {res.run.file('plan.json')} && physlayer render {res.run.path}")
    return 0
