"""`airblast settle SCENE --in packed.h5 --out settled.h5 [--steps N] [--factor F]`; under
`mpiexec -n N` the damped run is decomposed over N ranks as `airblast solve` is."""


def add_arguments(p):
    p.add_argument("scene", help="scene YAML (its solver set-up: phases, boundaries, physics)")
    p.add_argument("--in", dest="input", required=True, help="particle file from `airblast pack`")
    p.add_argument("--out", required=True, help="settled particle file (.h5); report beside it (.json)")
    p.add_argument("--steps", type=int, default=None,
                   help="damped solver steps (default: the scene's geometry.settle_steps; 0 copies the start)")
    p.add_argument("--factor", type=float, default=None,
                   help="velocity kept after each step (default: the scene's geometry.settle_factor)")
    p.add_argument("--threads-per-rank", type=int, default=None,
                   help="Numba threads of each MPI rank (as `airblast solve --threads-per-rank`)")


def run(args) -> int:
    from solver.parallel.comm import share_cores, world

    from ..geometry.settling import SettleDiverged
    from ..geometry.stages import settle_stage
    from ..scene import SceneError, load_scene
    scene = load_scene(args.scene)
    g = scene.geometry
    if g is None and (args.steps is None or args.factor is None):
        raise SceneError(f"{args.scene}: no geometry section; give --steps and --factor")
    steps = args.steps if args.steps is not None else g.settle_steps
    factor = args.factor if args.factor is not None else g.settle_factor
    if not 0.0 < factor < 1.0:
        raise SceneError(f"--factor {factor}: the velocity kept per step must lie in (0, 1), e.g. 0.98")
    share_cores(args.threads_per_rank)
    try:
        man = settle_stage(args.scene, args.input, args.out, steps=steps, factor=factor)
    except SettleDiverged as e:
        if world().rank == 0:
            print(f"airblast settle: {e}")
        return 3
    if man is not None and steps:
        d = man["displacement_dx"]
        print(f"{steps} damped steps in {man['settle_s']:.1f} s; fluid moved {d['max']:.3f} dx at most "
              f"({d['rms']:.3f} RMS); {man['changed_kind']} fluid particles went into an outlet buffer, "
              f"{man['not_settled']} particles gone (deleted buffers, excluded fluid) left out")
    return 0
