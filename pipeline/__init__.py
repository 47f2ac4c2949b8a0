"""airblast pipeline: CLI, scenes, pre-processing, validation, post-processing, report.

Depends on :mod:`solver`; the solver never imports from here.
"""
