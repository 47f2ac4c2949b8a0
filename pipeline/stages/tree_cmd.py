"""`airblast tree RUNDIR --out FILE.h5 [--droplets D.h5]`: fragmentation tree (eq 10, Figs 4, 22, 23)."""

import json

from .droplets_cmd import add_droplet_options, droplet_kw


def _edges(text):
    import numpy as np
    if text is None:
        return None
    lo, hi, n = text.split(":")
    return np.linspace(float(lo), float(hi), int(n) + 1)


def add_arguments(p):
    p.add_argument("rundir", help="run directory")
    p.add_argument("--out", required=True, help="tree HDF5 file (GraphML beside it)")
    p.add_argument("--droplets", default=None, help="droplets file of `airblast droplets` (else computed)")
    p.add_argument("--graphml", default=None, help="GraphML path (default OUT with .graphml)")
    p.add_argument("--r-bins", default=None, help="LO:HI:N radial bins of the activity map [m]")
    p.add_argument("--z-bins", default=None, help="LO:HI:N axial bins of the activity map [m]")
    p.add_argument("--axis", default="z", help="nozzle axis, e.g. z or z:0,0 (axis:centre)")
    p.add_argument("--min-shared", type=int, default=1, help="particles a mother and child must share")
    p.add_argument("--png", default=None, help="activity map + q-spectrum PNG")
    add_droplet_options(p)


def run(args) -> int:
    from ..post.common import parse_axis
    from ..post.tree import write_tree
    s = write_tree(args.rundir, args.out, droplets=args.droplets, r_edges=_edges(args.r_bins),
                   z_edges=_edges(args.z_bins), axis=parse_axis(args.axis), min_shared=args.min_shared,
                   graphml=args.graphml, png=args.png, **droplet_kw(args))
    print(json.dumps(s))
    return 0
