"""`airblast droplets RUNDIR --out FILE.h5`: CCL droplets of every snapshot."""

import json


def add_droplet_options(p):
    p.add_argument("--liquid-phase", type=int, default=None, help="liquid phase index (default 1 if present)")
    p.add_argument("--link", type=float, default=1.5, help="connectivity distance in dx (default 1.5)")
    p.add_argument("--min-diameter", type=float, default=2.0, help="dismiss droplets below this D in dx (paper: 2)")
    p.add_argument("--attach-below", type=float, default=None,
                   help="only walls/buffers with axis coordinate <= this count as the injector [m]")
    p.add_argument("--first", type=int, default=None, help="first step")
    p.add_argument("--last", type=int, default=None, help="last step")
    p.add_argument("--every", type=int, default=1, help="use one snapshot in EVERY")


def droplet_kw(args):
    return dict(liquid_phase=args.liquid_phase, link=args.link, min_diameter=args.min_diameter,
                attach_below=args.attach_below, first=args.first, last=args.last, every=args.every)


def add_arguments(p):
    p.add_argument("rundir", help="run directory (snapshots/)")
    p.add_argument("--out", required=True, help="droplets HDF5 file")
    p.add_argument("--png", default=None, help="diameter histogram PNG")
    add_droplet_options(p)


def run(args) -> int:
    from ..post.droplets import write_droplets
    print(json.dumps(write_droplets(args.rundir, args.out, png=args.png, **droplet_kw(args))))
    return 0
