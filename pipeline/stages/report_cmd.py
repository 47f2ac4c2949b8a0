"""`airblast report RESULTS_DIR --scene SCENE --out DIR`: report.html + report.md."""


def add_arguments(p):
    p.add_argument("results", help="the run's results directory (results/<scene>/)")
    p.add_argument("--scene", required=True, help="scene YAML of the run")
    p.add_argument("--out", required=True, help="output directory (report.html, report.md)")


def run(args) -> int:
    from ..report import write_report
    rep = write_report(args.results, args.scene, args.out)
    print(f"report: {len(rep['figures'])} figures; droplets {rep['droplets']}")
    return 0
