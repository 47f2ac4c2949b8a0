"""`airblast offset SCENE --in fluid.stl --out DIR`: wall shell of thickness R = wall_layers h."""


def add_arguments(p):
    p.add_argument("scene", help="scene YAML (dx, h_over_dx, geometry.wall_layers)")
    p.add_argument("--in", dest="input", required=True, help="repaired patch-tagged fluid STL")
    p.add_argument("--out", required=True, help="output directory (shell.stl, offset.json, offset.png)")
    p.add_argument("--samples", type=int, default=2000, help="sample points for the thickness check")


def run(args) -> int:
    from ..geometry.stages import _R, offset_stage
    from ..scene import load_scene
    scene = load_scene(args.scene)
    man = offset_stage(args.input, args.out, R=_R(scene), n_samples=args.samples)
    print(f"shell volume {man['volume_shell']:.6g} m^3, thickness on walls >= {man['thickness_wall_min']:.4g} m "
          f"(R = {man['R']:.4g} m), on permeable patches {man['thickness_permeable_max']:.3g} m: "
          f"{'ok' if man['passed'] else 'FAILED'}")
    return 0 if man["passed"] else 3
