"""`airblast spray RUNDIR --out FILE.h5 --r-bins ... --z-bins ...`: spray maps (eq 17, Figs 17-21)."""

import json

from .droplets_cmd import add_droplet_options, droplet_kw
from .tree_cmd import _edges


def add_arguments(p):
    p.add_argument("rundir", help="run directory")
    p.add_argument("--out", required=True, help="spray HDF5 file")
    p.add_argument("--droplets", default=None, help="droplets file of `airblast droplets` (else computed)")
    p.add_argument("--r-bins", required=True, help="LO:HI:N radial bins [m]")
    p.add_argument("--z-bins", required=True, help="LO:HI:N axial bins [m]")
    p.add_argument("--axis", default="z", help="nozzle axis, e.g. z or z:0,0")
    p.add_argument("--weight", choices=["none", "speed"], default="none",
                   help="speed: weight droplets by |u| (the paper's weighting of fast droplets)")
    p.add_argument("--png", default=None, help="maps PNG")
    add_droplet_options(p)


def run(args) -> int:
    from ..post.common import parse_axis
    from ..post.spray import write_spray
    print(json.dumps(write_spray(args.rundir, args.out, r_edges=_edges(args.r_bins), z_edges=_edges(args.z_bins),
                                 droplets=args.droplets, axis=parse_axis(args.axis), weight=args.weight,
                                 png=args.png, **droplet_kw(args))))
    return 0
