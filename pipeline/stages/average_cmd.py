"""`airblast average RUNDIR --out FILE.h5`: Eulerian time mean/RMS on a plane and (r, z) crowns."""

import json


def add_arguments(p):
    p.add_argument("rundir", help="run directory")
    p.add_argument("--out", required=True, help="averages HDF5 file")
    p.add_argument("--axis", default="z", help="nozzle axis, e.g. z or z:0,0")
    p.add_argument("--phases", default=None, help="phases averaged (comma-separated; default all fluid)")
    p.add_argument("--liquid-phase", type=int, default=1, help="phase of the liquid volume fraction")
    p.add_argument("--plane-normal", type=int, default=1, help="3D: normal axis of the Cartesian plane")
    p.add_argument("--plane-offset", type=float, default=0.0, help="3D: plane position [m]")
    p.add_argument("--plane-cell", type=float, default=None, help="plane grid cell [m] (default dx)")
    p.add_argument("--crown-cell", type=float, default=None, help="(r, z) grid cell [m] (default dx)")
    p.add_argument("--h-over-dx", type=float, default=1.0, help="kernel smoothing length h / dx")
    p.add_argument("--u-ref", type=float, default=None, help="bulk velocity of u'/U [m/s]")
    p.add_argument("--first", type=int, default=None)
    p.add_argument("--last", type=int, default=None)
    p.add_argument("--every", type=int, default=1)
    p.add_argument("--png", default=None, help="mean u_z / turbulent intensity PNG")


def run(args) -> int:
    from ..post.average import write_average
    from ..post.common import parse_axis
    phases = [int(s) for s in args.phases.split(",")] if args.phases else None
    print(json.dumps(write_average(args.rundir, args.out, axis=parse_axis(args.axis), phases=phases,
                                   liquid_phase=args.liquid_phase, plane_normal=args.plane_normal,
                                   plane_offset=args.plane_offset, plane_cell=args.plane_cell,
                                   crown_cell=args.crown_cell, h_over_dx=args.h_over_dx, u_ref=args.u_ref,
                                   png=args.png, first=args.first, last=args.last, every=args.every)))
    return 0
