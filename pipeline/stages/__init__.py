"""CLI front-ends of the stages: argument declarations and the call into the library."""
