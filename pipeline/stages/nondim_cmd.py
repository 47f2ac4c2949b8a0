"""`airblast nondim SCENE|paper_L1|paper_L2 --out FILE.json`: eqs 13-16 and Table 3."""

import json


def add_arguments(p):
    p.add_argument("scene", help="scene YAML with a 'nozzle:' block, or paper_L1 / paper_L2")
    p.add_argument("--out", required=True, help="JSON file")


def run(args) -> int:
    from ..post.nondim import write_nondim
    res = write_nondim(args.scene, args.out)
    keys = ("We_l", "We_g", "Re_l", "Re_g", "Oh", "M_phi", "GLR", "M_F")
    print(json.dumps({k: res[k] for k in keys}))
    for k, c in res.get("paper", {}).items():
        if not c["follows"]:
            print(f"flag {k}: {c['reason']}")
    return 0
