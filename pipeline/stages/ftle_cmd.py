"""`airblast ftle RUNDIR --t0 T0 --window DT [--backward] --out FILE.h5`: FTLE (eq 11, Figs 24-25)."""

import json


def add_arguments(p):
    p.add_argument("rundir", help="run directory")
    p.add_argument("--t0", type=float, required=True, help="start time [s] (nearest snapshot)")
    p.add_argument("--window", type=float, required=True, help="integration time |dt| [s]")
    p.add_argument("--backward", action="store_true", help="use the snapshot at t0 - window (attraction)")
    p.add_argument("--out", required=True, help="FTLE HDF5 file")
    p.add_argument("--radius", type=float, default=None, help="neighbour radius at t0 [m] (default 1.5 dx)")
    p.add_argument("--phases", default=None, help="comma-separated phase indices (default all fluid)")
    p.add_argument("--normal", type=int, default=None, help="3D: normal axis of the projection plane (default 1)")
    p.add_argument("--offset", type=float, default=0.0, help="3D: plane position along the normal [m]")
    p.add_argument("--cell", type=float, default=None, help="plane grid cell [m] (default dx)")
    p.add_argument("--png", default=None, help="plane FTLE PNG")


def run(args) -> int:
    from ..post.ftle import write_ftle
    phases = [int(s) for s in args.phases.split(",")] if args.phases else None
    print(json.dumps(write_ftle(args.rundir, args.out, t0=args.t0, window=args.window, backward=args.backward,
                                radius=args.radius, phases=phases, normal=args.normal, offset=args.offset,
                                cell=args.cell, png=args.png), default=float))
    return 0
