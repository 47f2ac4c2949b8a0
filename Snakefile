# airblast: CAD -> particles -> SPH solve -> post-processing -> report.
#
#   snakemake --cores 2                                   # the tiny nozzle (config/tiny_nozzle.yaml)
#   snakemake --cores N --configfile config/paper_L2.yaml --config ranks=N
#   snakemake -n --configfile config/paper_L2.yaml        # dry run; `airblast estimate` for the cost
#
# The config file is the scene itself; every rule calls one `airblast` subcommand
# (pipeline/stages/*_cmd.py) on files. Outputs: results/<scene name>/.

import sys
from pathlib import Path

from pipeline.scene import load_scene

configfile: "config/tiny_nozzle.yaml"
# `airblast` and `mpiexec` (mpich wheel) beside the interpreter running Snakemake, so
# `.venv/bin/snakemake` works without activating the virtualenv
shell.prefix(f'export PATH="{Path(sys.executable).parent}:$PATH"; ')

# the scene given with --configfile, else the default above
SCENE = str((workflow.overwrite_configfiles or ["config/tiny_nozzle.yaml"])[-1])
S = load_scene(SCENE)  # validated before any work starts
if S.post is None:
    raise ValueError(f"{SCENE}: the DAG needs a 'post:' block (pipeline.scene.Post)")
P = S.post
R = f"results/{S.name}"
RANKS = int(config.get("ranks", 1))
POST = ["average", "droplets", "tree", "spray", "momentum", "spectra", "ftle"]


def launcher(wildcards, resources):
    """The MPI launch prefix of the decomposed stages (settle, solve); none on one rank."""
    return f"{resources.mpi} -n {resources.tasks} " if resources.tasks > 1 else ""


rule all:
    input: f"{R}/report/report.html"


rule geometry:
    input: SCENE
    output: f"{R}/geometry/fluid.stl", f"{R}/geometry/liquid.stl", f"{R}/geometry/geometry.json"
    log: f"{R}/logs/geometry.log"
    benchmark: f"{R}/benchmarks/geometry.tsv"
    shell: "airblast geometry {input} --out {R}/geometry > {log} 2>&1"


rule repair:
    input: scene=SCENE, stl=f"{R}/geometry/fluid.stl"
    output: f"{R}/geometry/fluid.repaired.stl", f"{R}/geometry/fluid.repaired.repair.json"
    log: f"{R}/logs/repair.log"
    benchmark: f"{R}/benchmarks/repair.tsv"
    shell: "airblast repair {input.stl} --scene {input.scene} --out {output[0]} > {log} 2>&1"


rule offset:
    input: scene=SCENE, stl=f"{R}/geometry/fluid.repaired.stl"
    output: f"{R}/offset/shell.stl", f"{R}/offset/offset.json"
    log: f"{R}/logs/offset.log"
    benchmark: f"{R}/benchmarks/offset.tsv"
    shell: "airblast offset {input.scene} --in {input.stl} --out {R}/offset > {log} 2>&1"


rule lattice:
    input: scene=SCENE, fluid=f"{R}/geometry/fluid.repaired.stl", liquid=f"{R}/geometry/liquid.stl",
           shell=f"{R}/offset/shell.stl"
    output: f"{R}/lattice/particles.h5", f"{R}/lattice/particles.json"
    log: f"{R}/logs/lattice.log"
    benchmark: f"{R}/benchmarks/lattice.tsv"
    shell: "airblast lattice {input.scene} --fluid {input.fluid} --shell {input.shell} --out {output[0]} > {log} 2>&1"


rule pack:
    input: scene=SCENE, particles=f"{R}/lattice/particles.h5", fluid=f"{R}/geometry/fluid.repaired.stl",
           shell=f"{R}/offset/shell.stl"
    output: f"{R}/pack/packed.h5", f"{R}/pack/packed.json"
    log: f"{R}/logs/pack.log"
    benchmark: f"{R}/benchmarks/pack.tsv"
    shell: "airblast pack {input.scene} --in {input.particles} --fluid {input.fluid} --shell {input.shell} "
           "--out {output[0]} > {log} 2>&1"


rule settle:
    input: scene=SCENE, particles=f"{R}/pack/packed.h5"
    output: f"{R}/settle/settled.h5", f"{R}/settle/settled.json"
    log: f"{R}/logs/settle.log"
    benchmark: f"{R}/benchmarks/settle.tsv"
    threads: workflow.cores
    # decomposed over the ranks as the solve (below)
    resources: mpi=config.get("mpi", "mpiexec"), tasks=RANKS
    params: launch=launcher
    shell: "{params.launch}airblast settle {input.scene} --in {input.particles} --out {output[0]} > {log} 2>&1"


rule solve:
    input: scene=SCENE, particles=f"{R}/settle/settled.h5"
    output: f"{R}/run/solve.json"
    log: f"{R}/logs/solve.log"
    benchmark: f"{R}/benchmarks/solve.tsv"
    threads: workflow.cores
    # the SLURM executor plugin's convention (docs/mpi.md): launcher and task count
    # (--set-resources solve:mpi=srun on a cluster)
    resources: mpi=config.get("mpi", "mpiexec"), tasks=RANKS
    params: launch=launcher
    shell: "{params.launch}airblast solve {input.scene} --particles {input.particles} --out {R}/run --quiet > {log} 2>&1"


rule average:
    input: f"{R}/run/solve.json"
    output: f"{R}/post/average.h5", report(f"{R}/post/average.png", category="post-processing")
    log: f"{R}/logs/average.log"
    benchmark: f"{R}/benchmarks/average.tsv"
    params: u_ref="" if P.u_ref is None else f"--u-ref {P.u_ref}"
    shell: "airblast average {R}/run --out {output[0]} --png {output[1]} --axis {P.axis} "
           "--first {P.average_first} {params.u_ref} > {log} 2>&1"


rule droplets:
    input: f"{R}/run/solve.json"
    output: f"{R}/post/droplets.h5", report(f"{R}/post/droplets.png", category="post-processing")
    log: f"{R}/logs/droplets.log"
    benchmark: f"{R}/benchmarks/droplets.tsv"
    shell: "airblast droplets {R}/run --out {output[0]} --png {output[1]} --min-diameter {P.min_diameter} "
           "> {log} 2>&1"


rule tree:
    input: run=f"{R}/run/solve.json", droplets=f"{R}/post/droplets.h5"
    output: f"{R}/post/tree.h5", report(f"{R}/post/tree.png", category="post-processing")
    log: f"{R}/logs/tree.log"
    benchmark: f"{R}/benchmarks/tree.tsv"
    shell: "airblast tree {R}/run --droplets {input.droplets} --out {output[0]} --png {output[1]} "
           "--axis {P.axis} --r-bins {P.r_bins} --z-bins {P.z_bins} > {log} 2>&1"


rule spray:
    input: run=f"{R}/run/solve.json", droplets=f"{R}/post/droplets.h5"
    output: f"{R}/post/spray.h5", report(f"{R}/post/spray.png", category="post-processing")
    log: f"{R}/logs/spray.log"
    benchmark: f"{R}/benchmarks/spray.tsv"
    shell: "airblast spray {R}/run --droplets {input.droplets} --out {output[0]} --png {output[1]} "
           "--axis {P.axis} --r-bins {P.r_bins} --z-bins {P.z_bins} --weight speed > {log} 2>&1"


rule momentum:
    input: f"{R}/run/solve.json"
    output: f"{R}/post/momentum.h5", report(f"{R}/post/momentum.png", category="post-processing")
    log: f"{R}/logs/momentum.log"
    benchmark: f"{R}/benchmarks/momentum.tsv"
    shell: "airblast momentum {R}/run --out {output[0]} --png {output[1]} --axis {P.axis} "
           "--z-min {P.momentum_z[0]} --z-max {P.momentum_z[1]} --spacing {P.momentum_spacing} > {log} 2>&1"


rule spectra:
    input: run=f"{R}/run/solve.json", droplets=f"{R}/post/droplets.h5"
    output: f"{R}/post/spectra.h5", report(f"{R}/post/spectra.png", category="post-processing")
    log: f"{R}/logs/spectra.log"
    benchmark: f"{R}/benchmarks/spectra.tsv"
    shell: "airblast spectra {R}/run --droplets {input.droplets} --out {output[0]} --png {output[1]} "
           "--axis {P.axis} --z-bins {P.z_bins} --df {P.spectra_df} > {log} 2>&1"


rule ftle:
    input: f"{R}/run/solve.json"
    output: f"{R}/post/ftle.h5", report(f"{R}/post/ftle.png", category="post-processing")
    log: f"{R}/logs/ftle.log"
    benchmark: f"{R}/benchmarks/ftle.tsv"
    shell: "airblast ftle {R}/run --t0 {P.ftle_t0} --window {P.ftle_window} --offset {P.ftle_offset} "
           "--out {output[0]} --png {output[1]} > {log} 2>&1"


rule nondim:
    input: SCENE
    output: f"{R}/post/nondim.json"
    log: f"{R}/logs/nondim.log"
    benchmark: f"{R}/benchmarks/nondim.tsv"
    shell: "airblast nondim {input} --out {output} > {log} 2>&1"


rule estimate:
    input: scene=SCENE, particles=f"{R}/lattice/particles.h5"
    output: f"{R}/estimate.json"
    log: f"{R}/logs/estimate.log"
    benchmark: f"{R}/benchmarks/estimate.tsv"
    shell: "airblast estimate {input.scene} --particles {input.particles} --out {output} > {log} 2>&1"


rule report:
    input: SCENE, f"{R}/estimate.json", f"{R}/post/nondim.json",
           expand(f"{R}/post/{{stage}}.h5", stage=POST)
    output: report(f"{R}/report/report.html", category="report"), f"{R}/report/report.md"
    log: f"{R}/logs/report.log"
    benchmark: f"{R}/benchmarks/report.tsv"
    shell: "airblast report {R} --scene {SCENE} --out {R}/report > {log} 2>&1"
