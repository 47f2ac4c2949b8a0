"""`airblast solve SCENE --out RUNDIR [--restart]`."""

import sys


def add_arguments(p):
    p.add_argument("scene", help="scene YAML file")
    p.add_argument("--out", required=True, help="run directory (created; snapshots/, checkpoints/, run.xdmf)")
    p.add_argument("--restart", action="store_true",
                   help="continue from the latest checkpoint in --out (same scene: bit-identical result)")
    p.add_argument("--max-steps", type=int, default=None, help="stop after this many steps (smoke runs)")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def run(args) -> int:
    from solver.run import SolverDiverged

    from ..solve import solve
    try:
        st = solve(args.scene, args.out, restart=args.restart, progress=not args.quiet,
                   max_steps=args.max_steps)
    except SolverDiverged as e:
        print(f"airblast solve: {e}", file=sys.stderr)
        return 3
    print(f"{st.n_steps} steps, {st.n_particles} particles, {st.wall_s:.2f} s, "
          f"{st.particle_steps_per_s:.3e} particle-steps/s")
    return 0
