"""MPI domain decomposition of the solver (paper section 3; Braun et al. 2016).

One module per concept:

- :mod:`.comm`: the communicator (a trivial serial one, or mpi4py's COMM_WORLD under
  ``mpiexec``; MPI is imported only when the launcher started more than one rank),
  threads per rank.
- :mod:`.decomposition`: slabs along one axis balanced by particle count, owners,
  periodic distances.
- :mod:`.exchange`: packing particle rows and the non-blocking all-to-some exchange.
- :mod:`.migrate`: particles that left their slab move to their owner.
- :mod:`.halo`: ghost copies of the particles within R of another rank, and the
  refresh of ghost fields between the passes of an evaluation.
- :mod:`.scheme`: :class:`~.scheme.DistributedScheme`, the serial Scheme evaluated on
  owned + ghost particles, eq 9 reduced over all ranks.
- :mod:`.domain`: what the run loop sees: distribution, migration, rebalancing,
  reductions and gathered, atomic output (:class:`~.domain.SerialDomain` is the
  identity).

See docs/mpi.md.
"""
