"""`airblast repair IN.stl --out OUT.stl [--dx DX | --scene SCENE]`: check and repair an STL."""

import sys


def add_arguments(p):
    p.add_argument("input", help="patch-tagged STL (sidecar .patches.json beside it, optional)")
    p.add_argument("--out", required=True, help="repaired STL (sidecar and .repair.json written beside it)")
    p.add_argument("--scene", default=None, help="scene YAML: its dx is used for the unit plausibility check")
    p.add_argument("--dx", type=float, default=None, help="particle spacing [m] for the plausibility check")
    p.add_argument("--max-hole", type=float, default=None, help="largest hole to fill [m]")


def run(args) -> int:
    from ..geometry.repair import RepairError
    from ..geometry.stages import repair_stage
    dx = args.dx
    if dx is None and args.scene:
        from ..scene import load_scene
        dx = load_scene(args.scene).dx
    try:
        man = repair_stage(args.input, args.out, dx=dx, max_hole=args.max_hole)
    except RepairError as e:
        print(f"airblast repair: refused: {e}", file=sys.stderr)
        return 3
    fixed = {k: man[k] for k in ("merged_vertices", "degenerate_faces", "duplicate_faces",
                                 "flipped_faces", "inverted", "holes_filled")}
    print(f"repaired: {fixed}; watertight, volume {man['volume']:.6g} m^3")
    return 0
