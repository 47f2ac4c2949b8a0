"""`airblast validate <case> [--resolution N] [--out DIR]`, `--list`, `--convergence`."""

import json
import sys


def add_arguments(p):
    p.add_argument("case", nargs="?", help="validation case name (see --list)")
    p.add_argument("--list", action="store_true", help="list the cases and exit")
    p.add_argument("--resolution", type=int, default=None,
                   help="particles across the reference length (default: the case's)")
    p.add_argument("--out", default=None, help="output directory (default results/validation/<case>)")
    p.add_argument("--no-shifting", dest="shifting", action="store_false", default=None,
                   help="switch particle shifting off (to report the scheme without it)")
    p.add_argument("--shifting", dest="shifting", action="store_true",
                   help="switch particle shifting on")
    p.add_argument("--convergence", action="store_true",
                   help="run the case's three resolutions and report the observed order")
    p.add_argument("--quiet", action="store_true", help="no progress output")


def run(args) -> int:
    from . import CASES, case_module
    from .runner import run_case, run_convergence
    if args.list:
        for name in CASES:
            doc = (case_module(name).__doc__ or "").strip().splitlines()[0]
            print(f"{name:16s} {doc}")
        return 0
    if not args.case:
        print("airblast validate: give a case name or --list", file=sys.stderr)
        return 2
    if args.case not in CASES:
        print(f"airblast validate: unknown case {args.case!r}; known: {', '.join(CASES)}", file=sys.stderr)
        return 2
    out = args.out or f"results/validation/{args.case}"
    if args.convergence:
        summary = run_convergence(args.case, out, shifting=args.shifting, progress=not args.quiet)
        print(json.dumps(summary, indent=2))
        return 0 if all(summary["passed"]) and summary["error_falls"] else 1
    res = run_case(args.case, out, resolution=args.resolution, shifting=args.shifting,
                   progress=not args.quiet)
    print(json.dumps({k: res[k] for k in ("case", "resolution", "n_particles", "n_steps", "wall_s",
                                          "particle_steps_per_s", "metrics", "passed")}, indent=2))
    return 0 if res["passed"] else 1
