"""`airblast momentum RUNDIR --out FILE.h5 --z-min A --z-max B`: momentum fluxes (Figs 15-16)."""

import json


def add_arguments(p):
    p.add_argument("rundir", help="run directory")
    p.add_argument("--out", required=True, help="momentum HDF5 file")
    p.add_argument("--z-min", type=float, required=True, help="first slice [m]")
    p.add_argument("--z-max", type=float, required=True, help="last slice [m]")
    p.add_argument("--spacing", type=float, default=1e-3, help="slice spacing [m] (paper: 1 mm)")
    p.add_argument("--delta", type=float, default=None, help="slab thickness [m] (default dx)")
    p.add_argument("--axis", default="z", help="nozzle axis, e.g. z or z:0,0")
    p.add_argument("--every", type=int, default=1, help="use one snapshot in EVERY")
    p.add_argument("--png", default=None, help="profiles PNG")


def run(args) -> int:
    from ..post.common import parse_axis
    from ..post.momentum import write_momentum
    print(json.dumps(write_momentum(args.rundir, args.out, z_min=args.z_min, z_max=args.z_max,
                                    spacing=args.spacing, delta=args.delta, axis=parse_axis(args.axis),
                                    png=args.png, every=args.every)))
    return 0
