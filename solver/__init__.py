"""airblast SPH solver: a library that knows nothing of YAML, Snakemake or the CLI.

It takes typed parameters (frozen dataclasses, see :mod:`solver.scheme`) and a
:class:`solver.particles.ParticleSet`, and writes run directories in the layout of
``docs/data-format.md``.
"""

__version__ = "0.1.0"
