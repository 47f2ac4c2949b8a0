"""Post-processing of run directories (paper sections 3 and 6-11).

One module per concept: ``average`` (Eulerian time statistics), ``droplets`` (CCL),
``tree`` (fragmentation tree), ``spray`` (spray maps, eq 17), ``momentum`` (fluxes
through slices), ``spectra`` (cross-spectral densities), ``ftle`` (eq 11) and
``nondim`` (eqs 13-16). Every function reads a run directory snapshot by snapshot
(``solver.io``) and writes its files atomically; layouts in ``docs/data-format.md``.
"""
