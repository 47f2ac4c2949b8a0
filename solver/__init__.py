"""airblast SPH solver: a library that knows nothing of YAML, Snakemake or the CLI.

It takes typed parameters (frozen dataclasses, see :mod:`solver.scheme`) and a
:class:`solver.particles.ParticleSet`, and writes run directories in the layout of
``docs/data-format.md``.
"""

from pathlib import Path as _Path

from .jit_cache import use_source_keyed_cache as _use_source_keyed_cache

__version__ = "0.1.0"

#: before any submodule compiles: a cache keyed by this package's sources (jit_cache)
JIT_CACHE_DIR = _use_source_keyed_cache([_Path(__file__).parent], "solver")
