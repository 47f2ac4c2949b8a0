"""`airblast spectra RUNDIR --out FILE.h5 [--df 25] [--z-bins ...]`: CSDs (Figs 10, 12, 13, 20)."""

import json

from .droplets_cmd import add_droplet_options, droplet_kw
from .tree_cmd import _edges


def add_arguments(p):
    p.add_argument("rundir", help="run directory (probes from RUNDIR/probes.h5)")
    p.add_argument("--out", required=True, help="spectra HDF5 file")
    p.add_argument("--df", type=float, default=25.0, help="frequency spacing by zero padding [Hz] (paper 22-25)")
    p.add_argument("--pairs", default=None, help="probe pairs, e.g. 0-1,0-0 (default all)")
    p.add_argument("--z-bins", default=None, help="LO:HI:N axial slices for the spray CSD map [m] (paper 200 um)")
    p.add_argument("--droplets", default=None, help="droplets file (else computed)")
    p.add_argument("--axis", default="z", help="nozzle axis")
    p.add_argument("--png", default=None, help="CSD PNG")
    add_droplet_options(p)


def run(args) -> int:
    from ..post.common import parse_axis
    from ..post.spectra import write_spectra
    pairs = [tuple(int(k) for k in s.split("-")) for s in args.pairs.split(",")] if args.pairs else None
    print(json.dumps(write_spectra(args.rundir, args.out, df=args.df, pairs=pairs, z_edges=_edges(args.z_bins),
                                   droplets=args.droplets, axis=parse_axis(args.axis), png=args.png,
                                   **droplet_kw(args))))
    return 0
