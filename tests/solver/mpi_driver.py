"""Run under ``mpiexec -n N python mpi_driver.py JOBS.json``: each job is
``[scene, rundir, max_steps, restart]`` run in turn in one process (JIT compilation
then happens once per rank, not once per case), or ``"units"`` for the collective
checks of :func:`units`. Used by test_mpi.py; not collected by pytest."""

import json
import sys

import numpy as np


def units(comm) -> None:
    """Rebalancing and migration move every particle to the owner of its slab and
    balance the counts; a message raised on one rank reaches all."""
    from solver.config import PhaseTable, SolverConfig
    from solver.neighbours import Box
    from solver.parallel.decomposition import Slabs
    from solver.parallel.domain import Domain
    from solver.particles import ParticleSet

    box = Box.make([0, 0], [1, 1], [True, False])
    ph = PhaseTable.from_rows([dict(name="f", rho0=1, mu=0, gamma=1, c=1, p_back=0, sigma=0)])
    cfg = SolverConfig(dim=2, dx=0.01, h=0.01, box=box, phases=ph, t_end=1, output_interval=1)
    dom = Domain(cfg, comm)
    rng = np.random.default_rng(comm.rank)
    n = 200 * (comm.rank + 1)  # unequal counts, positions anywhere: everything must move
    ps = ParticleSet.create(rng.uniform(0, 1, (n, 2)), 1.0, first_id=100000 * comm.rank)
    dom.slabs = Slabs(box, 0, np.linspace(0, 1, comm.size + 1)[1:-1])
    ids_before = np.sort(np.concatenate(comm.allgather(ps.id)))
    dom.migrate(ps, rebalance=True)
    counts = np.asarray(comm.allgather(ps.n))
    ids_after = np.sort(np.concatenate(comm.allgather(ps.id)))
    assert np.array_equal(ids_before, ids_after), "migration lost or duplicated particles"
    assert np.all(dom.slabs.owner(ps.x) == comm.rank), "a particle is not on its owner"
    assert counts.max() <= 1.05 * counts.mean() + 2, f"unbalanced after rebalancing: {counts}"
    assert dom.rebalances == 1
    msg = dom.first_message("broken" if comm.rank == comm.size - 1 else None)
    assert msg == f"rank {comm.size - 1}: broken", msg
    if comm.rank == 0:
        print(json.dumps({"counts": counts.tolist()}))


def main() -> None:
    from pipeline.solve import solve
    from solver.parallel.comm import world

    for job in json.load(open(sys.argv[1])):
        if job == "units":
            units(world())
            continue
        scene, out, steps, restart = job
        solve(scene, out, progress=False, max_steps=steps, restart=restart)


if __name__ == "__main__":
    main()
