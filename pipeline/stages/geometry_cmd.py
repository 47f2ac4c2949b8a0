"""`airblast geometry SCENE --out DIR`: parametric nozzle (gmsh OCC) or user
STL/STEP -> fluid.step, fluid.msh, patch-tagged fluid.stl, liquid.stl, geometry.json/png."""


def add_arguments(p):
    p.add_argument("scene", help="scene YAML file (block geometry:)")
    p.add_argument("--out", required=True, help="output directory")


def run(args) -> int:
    from pathlib import Path

    from ..geometry.stages import geometry_stage
    from ..scene import load_scene
    scene = load_scene(args.scene)
    man = geometry_stage(scene, args.out, scene_dir=Path(args.scene).resolve().parent)
    print(f"fluid volume {man.get('volume_cad', man['volume_stl']):.6g} m^3 (STL {man['volume_stl']:.6g}), "
          f"{man['n_triangles']} triangles, patches: {', '.join(man['patches'])}")
    return 0
