"""airblast pipeline: CLI, scenes, pre-processing, validation, post-processing, report.

Depends on :mod:`solver`; the solver never imports from here.
"""

from pathlib import Path as _Path

import solver as _solver
from solver.jit_cache import use_source_keyed_cache as _use_source_keyed_cache

#: this package's compiled functions inline the solver's: keyed by both sources
JIT_CACHE_DIR = _use_source_keyed_cache([_Path(_solver.__file__).parent, _Path(__file__).parent],
                                        "pipeline")
