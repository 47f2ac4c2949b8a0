"""`airblast pack SCENE --in particles.h5 --fluid fluid.stl --shell shell.stl --out packed.h5`."""


def add_arguments(p):
    p.add_argument("scene", help="scene YAML (dx, h_over_dx, kernel)")
    p.add_argument("--in", dest="input", required=True, help="particle file from `airblast lattice`")
    p.add_argument("--fluid", required=True, help="fluid STL (the CAD surface constraint)")
    p.add_argument("--shell", required=True, help="wall shell STL (escape check)")
    p.add_argument("--out", required=True, help="packed particle file (.h5); report beside it (.json)")
    p.add_argument("--max-iter", type=int, default=None,
                   help="most iterations (default: the scene's geometry.pack_iterations, else 300)")
    p.add_argument("--tol", type=float, default=1e-3,
                   help="release the pinned surface layer when the RMS displacement per iteration < tol dx")
    p.add_argument("--tol-released", type=float, default=5e-4,
                   help="then stop when the RMS displacement per iteration < this (dx)")
    p.add_argument("--stall", type=float, default=0.02,
                   help="a phase also ends when the residual fell by less than this fraction over "
                        "the last --window iterations (0: off)")
    p.add_argument("--window", type=int, default=20, help="iterations of the --stall rule")
    p.add_argument("--pull", type=float, default=0.1,
                   help="released surface layer: fraction of the way pulled back to its offset dx/2 "
                        "per iteration (a spring; 1 keeps it pinned)")
    p.add_argument("--floor", type=float, default=1.0,
                   help="released surface layer: lowest distance to the wall surface, in units of dx/2; "
                        "below 1 the layer may settle nearer than dx/2 (see pipeline.geometry.packing)")
    p.add_argument("--band", type=float, default=None,
                   help="fluid closer than this to a wall moves, in dx (default R / dx + 1: one layer "
                        "beyond the kernel support of the wall, see pipeline.geometry.packing)")
    p.add_argument("--floor-thin", type=float, default=0.5,
                   help="the same floor for the surface layers on both faces of a wall thinner than "
                        "2.5 dx (fluid on both sides)")
    p.add_argument("--pull-thin", type=float, default=0.0,
                   help="the same pull for those layers (0: free to settle)")
    p.add_argument("--no-dither", dest="dither", action="store_false",
                   help="keep the lattice's sides of the surface layer (no error diffusion of the "
                        "fluid/wall count across the wall surface)")
    p.add_argument("--members", choices=("distance", "dithered"), default="dithered",
                   help="surface-layer members: chosen by error diffusion of each cube's fraction in the "
                        "slab within dx of the wall (walls >= 2.5 dx thick; the default), or the lattice "
                        "points within dx (~20 %% fewer packing iterations, kernel sums up to 5x worse "
                        "next to faces near a lattice plane: see pipeline.geometry.packing)")
    p.add_argument("--kappa", type=float, default=0.0,
                   help="pressure from the kernel-sum deviation of every particle in a mover's support, "
                        "frozen ones included, beside the uniform background (0: off, the default; 2-5 lowers "
                        "the test pipe's maxima by up to half; not yet measured at the paper's dx)")
    p.add_argument("--seed", type=int, default=0)


def run(args) -> int:
    from ..geometry.stages import pack_stage
    from ..scene import load_scene
    scene = load_scene(args.scene)
    max_iter = args.max_iter if args.max_iter is not None else \
        (scene.geometry.pack_iterations if scene.geometry is not None else 300)
    man = pack_stage(scene, args.input, args.fluid, args.shell, args.out,
                     max_iter=max_iter, tol=args.tol, tol_released=args.tol_released, stall=args.stall,
                     window=args.window, pull=args.pull, floor=args.floor, floor_thin=args.floor_thin, pull_thin=args.pull_thin, band_dx=args.band,
                     dither=args.dither, members=args.members == "dithered", seed=args.seed,
                     kappa=args.kappa)
    esc = man["after"]["escaped"]
    print(f"{man['iterations']} iterations (converged: {man['converged']}), {man['n_moving']} moved; "
          f"escaped {esc}")
    return 0 if esc["fluid"] == 0 and esc["wall"] == 0 else 3
