"""Physics terms: small ``@njit`` functions of a particle or a pair, each citing its
equation. :mod:`solver.scheme` assembles the ones a scene switches on into passes."""
