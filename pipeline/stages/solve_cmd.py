"""`airblast solve SCENE --out RUNDIR [--particles FILE] [--restart]`; under `mpiexec -n N`
the run is decomposed over N ranks (solver.parallel, docs/mpi.md)."""

import sys


def add_arguments(p):
    p.add_argument("scene", help="scene YAML file")
    p.add_argument("--out", required=True, help="run directory (created; snapshots/, checkpoints/, run.xdmf)")
    p.add_argument("--restart", action="store_true",
                   help="continue from the latest checkpoint in --out (same scene: bit-identical result)")
    p.add_argument("--particles", default=None,
                   help="initial particle file (e.g. from `airblast pack`) instead of initial.path")
    p.add_argument("--max-steps", type=int, default=None, help="stop after this many steps (smoke runs)")
    p.add_argument("--quiet", action="store_true", help="no progress output")
    p.add_argument("--threads-per-rank", type=int, default=None,
                   help="Numba threads of each MPI rank (default under mpiexec: cores // ranks on the "
                        "node, at least 1, or SLURM_CPUS_PER_TASK; overrides the global --threads)")


def run(args) -> int:
    from solver.parallel.comm import share_cores, world
    from solver.run import SolverDiverged

    from ..solve import solve
    share_cores(args.threads_per_rank)
    from pathlib import Path
    over = None
    if args.particles:
        over = {"initial": {"fill": "file", "path": str(Path(args.particles).resolve())}}
    try:
        st = solve(args.scene, args.out, restart=args.restart, overrides=over, progress=not args.quiet,
                   max_steps=args.max_steps)
    except SolverDiverged as e:
        print(f"airblast solve: {e}", file=sys.stderr)
        return 3
    if world().rank == 0:
        print(f"{st.n_steps} steps, {st.n_particles} particles, {st.wall_s:.2f} s, "
              f"{st.particle_steps_per_s:.3e} particle-steps/s"
              + (f", {st.ranks} ranks, halo exchange {st.halo_s:.2f} s" if st.ranks > 1 else ""))
    return 0
