"""`airblast <stage>`: one subcommand per pipeline stage, each a thin layer that
parses arguments, validates the scene and calls one library function.

Stage modules register themselves in ``STAGES`` as ``name -> "module:function"``;
the module's ``add_arguments(parser)`` declares its options and the function
receives the parsed namespace. Modules are imported lazily so ``airblast --help``
stays fast and a stage's heavy dependencies load only when it runs.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys

#: subcommand -> (module, one-line help)
STAGES: dict[str, tuple[str, str]] = {
    "solve": ("pipeline.stages.solve_cmd", "run the SPH solver on a scene into a run directory"),
    "validate": ("pipeline.validation.cli", "run a named validation case and write result.json"),
    "geometry": ("pipeline.stages.geometry_cmd", "parametric nozzle (gmsh OCC) or user CAD -> patch-tagged STL/STEP"),
    "repair": ("pipeline.stages.repair_cmd", "check and repair an STL (trimesh); refuse what cannot be closed"),
    "offset": ("pipeline.stages.offset_cmd", "wall shell of thickness R behind the wall patches (manifold3d)"),
    "lattice": ("pipeline.stages.lattice_cmd", "Cartesian lattice: fluid, wall, markers, buffers, phases"),
    "pack": ("pipeline.stages.pack_cmd", "pack near-wall particles in their volumes; quality report"),
    "settle": ("pipeline.stages.settle_cmd", "damped solver run of a packed start at rest (Colagrossi 2012)"),
    "average": ("pipeline.stages.average_cmd", "Eulerian time mean/RMS on a plane and (r, z) crowns"),
    "droplets": ("pipeline.stages.droplets_cmd", "connected-component labelling of liquid droplets"),
    "tree": ("pipeline.stages.tree_cmd", "fragmentation tree, breakup activity (eq 10), q-spectrum"),
    "spray": ("pipeline.stages.spray_cmd", "time-averaged spray maps on (r, z), SMD (eq 17)"),
    "momentum": ("pipeline.stages.momentum_cmd", "axial/angular momentum flux through axial slices"),
    "spectra": ("pipeline.stages.spectra_cmd", "cross-spectral densities of probes and spray slices"),
    "ftle": ("pipeline.stages.ftle_cmd", "finite-time Lyapunov exponent from particle ids (eq 11)"),
    "nondim": ("pipeline.stages.nondim_cmd", "non-dimensional numbers (eqs 13-16, Table 3)"),
    "estimate": ("pipeline.stages.estimate_cmd", "particles, steps (eq 9), memory and core-hours of a scene"),
    "report": ("pipeline.stages.report_cmd", "one HTML + Markdown page of a pipeline run"),
    "check": ("pipeline.stages.check_cmd", "content checks of a finished pipeline run (CI)"),
}


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="airblast", description=(
        "airblast: CAD of a spray nozzle -> multiphase SPH simulation -> spray statistics. "
        "Each subcommand is one pipeline stage reading and writing files."))
    p.add_argument("--threads", type=int, default=None,
                   help="Numba threads (default: all cores, or NUMBA_NUM_THREADS)")
    sub = p.add_subparsers(dest="stage", metavar="STAGE")
    for name, (module, help_) in STAGES.items():
        sp = sub.add_parser(name, help=help_, description=help_)
        mod = importlib.import_module(module)
        mod.add_arguments(sp)
        sp.set_defaults(_module=module)
    return p


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.stage is None:
        parser.print_help()
        return 2
    if args.threads:
        os.environ["NUMBA_NUM_THREADS"] = str(args.threads)
        import numba
        numba.set_num_threads(args.threads)
    from .scene import SceneError
    mod = importlib.import_module(args._module)
    try:
        return int(mod.run(args) or 0)
    except SceneError as e:
        print(f"airblast {args.stage}: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
