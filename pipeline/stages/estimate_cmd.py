"""`airblast estimate SCENE [--particles FILE] [--out FILE.json]`: cost of a run."""


def add_arguments(p):
    p.add_argument("scene", help="scene YAML")
    p.add_argument("--particles", default=None, help="lattice/pack file to count (else from the CAD volumes)")
    p.add_argument("--cores", type=int, default=2000, help="cores for the wall-time figure (paper: 2000)")
    p.add_argument("--out", default=None, help="JSON file")


def run(args) -> int:
    from solver.io import write_json_atomic

    from ..estimate import estimate
    from ..scene import load_scene
    e = estimate(load_scene(args.scene), args.particles, args.cores)
    if args.out:
        write_json_atomic(args.out, e)
    n, pp = e["particles"], e["paper"]
    print(f"{e['scene']}: dx = {e['dx'] * 1e6:.2f} um, {n['total']:,} particles ({n['fluid']:,} fluid, "
          f"{n['wall']:,} wall, {n['buffer']:,} buffer, {n['marker']:,} marker; {n['source']})")
    print(f"  dt = {e['dt']:.3g} s ({e['dt_limited_by']}, |u|max ~ {e['u_max_expected']:.0f} m/s), "
          f"{e['steps']:,} steps to t = {e['t_end']:g} s")
    print(f"  memory ~ {e['memory_GiB']:.1f} GiB, {e['core_hours']:,.0f} core-hours "
          f"({e['wall_hours_on']['hours']:.1f} h on {e['wall_hours_on']['cores']} cores)")
    print(f"  paper: {pp['particles']:.3g} particles, {pp['steps']:,} steps (mean dt {pp['mean_dt']:g} s), "
          f"{pp['cpu_hours']:,} CPU hours on {pp['cores']} cores")
    return 0
