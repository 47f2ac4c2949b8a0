"""`airblast check RESULTS_DIR`: content checks of a finished pipeline run."""


def add_arguments(p):
    p.add_argument("results", help="results/<scene>/ of a finished `snakemake` run")


def run(args) -> int:
    from ..check import checks
    res = checks(args.results)
    for name, (ok, detail) in res.items():
        print(f"{'ok  ' if ok else 'FAIL'} {name:10s} {detail}")
    bad = [n for n, (ok, _) in res.items() if not ok]
    print(f"{len(res) - len(bad)} of {len(res)} checks passed" + (f"; failed: {', '.join(bad)}" if bad else ""))
    return 1 if bad else 0
