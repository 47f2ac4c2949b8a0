"""`airblast lattice SCENE --fluid fluid.stl --shell shell.stl --out particles.h5`."""


def add_arguments(p):
    p.add_argument("scene", help="scene YAML (dx, phases, geometry)")
    p.add_argument("--fluid", required=True, help="repaired patch-tagged fluid STL (liquid.stl beside it)")
    p.add_argument("--shell", required=True, help="wall shell STL from `airblast offset`")
    p.add_argument("--out", required=True, help="particle file (.h5, snapshot layout)")


def run(args) -> int:
    from ..geometry.stages import lattice_stage
    from ..scene import load_scene
    man = lattice_stage(load_scene(args.scene), args.fluid, args.shell, args.out)
    print(f"{man['counts']}; fluid volume error {man['volume_rel_error']:+.3e}; {man['wall_s']:.1f} s")
    return 0
