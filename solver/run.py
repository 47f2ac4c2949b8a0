"""The solver loop: steps, outputs, checkpoints, progress and health checks.

A run that goes non-finite or whose dt collapses stops with :class:`SolverDiverged`
naming the step and the criterion; it writes the failing state to
``RUNDIR/failed_<step>.h5`` (ParaView-readable) and keeps the last good checkpoint.
"""

from __future__ import annotations

import math
import shutil
import sys
import time as _time
from dataclasses import dataclass
from pathlib import Path

import numba
import numpy as np

from . import __version__
from .config import SolverConfig
from .integrator import PredictorCorrector
from .io import latest_checkpoint, read_checkpoint, snapshot_path, write_text_atomic, write_xdmf
from .neighbours import cell_order
from .parallel.comm import SerialComm
from .parallel.domain import Domain, fluid_summary
from .particles import Kind, ParticleSet
from .scheme import Scheme
from .timestep import time_step


#: below this many particles per thread, a parallel region's fork/join costs more than
#: its work (measured: 260 particles, 0.8 ms/step on 1 thread, 47 ms/step on 2 threads
#: of a loaded 2-core machine), so small runs use fewer threads
MIN_PARTICLES_PER_THREAD = 4000


def threads_for(n_particles: int) -> int:
    return max(1, min(numba.get_num_threads(), n_particles // MIN_PARTICLES_PER_THREAD))


class SolverDiverged(RuntimeError):
    pass


@dataclass
class RunStats:
    n_particles: int
    n_steps: int
    wall_s: float
    first_step_s: float  # includes JIT compilation when the cache is cold
    particle_steps: int
    pair_evaluations: int
    ranks: int = 1
    halo_s: float = 0.0  # wall time in halo exchanges (rank 0; 0 in serial)
    migrate_s: float = 0.0  # wall time in migration and rebalancing (rank 0)
    ghosts_per_step: float = 0.0  # halo particles per evaluation (rank 0)
    #: wall time of the closing checkpoint (and probe file) after the last step, in
    #: ``wall_s``: a benchmark of a few steps takes it out of its time per step
    final_io_s: float = 0.0

    @property
    def particle_steps_per_s(self) -> float:
        return self.particle_steps / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def pairs_per_s(self) -> float:
        return self.pair_evaluations / self.wall_s if self.wall_s > 0 else 0.0


class Progress:
    """A status line: on a TTY redrawn in place, otherwise a line every few seconds."""

    def __init__(self, t_end: float, enabled: bool = True, stream=sys.stderr, every_s: float | None = None,
                 domain: Domain | None = None):
        self.t_end, self.enabled, self.stream = t_end, enabled, stream
        self.domain = domain
        self.tty = stream.isatty()
        self.every = every_s if every_s is not None else (0.5 if self.tty else 5.0)
        self.t0 = _time.perf_counter()
        self.last = -1e9

    def update(self, step, t, dt, ps: ParticleSet, psteps: int, force: bool = False):
        if not self.enabled:
            return
        now = _time.perf_counter()
        due = force or now - self.last >= self.every
        dom = self.domain
        if dom is not None and dom.parallel:  # rank 0's clock decides; all ranks reduce
            due = dom.comm.bcast(due)
        if not due:
            return
        self.last = now
        el = now - self.t0
        rate = psteps / el if el > 0 else 0.0
        frac = min(1.0, t / self.t_end)
        eta = el * (1 - frac) / frac if frac > 0 else float("nan")
        vmax, rmin, rmax, mass = fluid_summary(ps, SerialComm() if dom is None else dom.comm)
        if dom is not None and not dom.is_root:
            return
        msg = (f"step {step:8d}  t {t:.4e}/{self.t_end:.4e} ({100 * frac:5.1f}%)  dt {dt:.3e}  "
               f"{rate:.3e} particle-steps/s  ETA {eta:7.1f}s  max|v| {vmax:.3e}  "
               f"rho [{rmin:.5g}, {rmax:.5g}]  mass {mass:.6e}")
        if self.tty:
            self.stream.write("\r" + msg[: 200])
        else:
            self.stream.write(msg + "\n")
        self.stream.flush()

    def close(self):
        if self.enabled and self.tty:
            self.stream.write("\n")


#: a fluid particle whose density leaves rho0 by more than this has blown up: the
#: weakly compressible model (|drho/rho0| ~ Ma^2 < 1 %) is far outside its range
MAX_DENSITY_DEVIATION = 0.5


@numba.njit(cache=True, parallel=True)
def _health_scan(x, v, rho, p, kind, phase, rho0):
    """Non-finite entries of x, v, rho, p and the largest |rho / rho0 - 1| of a fluid
    particle, in one parallel sweep (numpy's took 2 % of a Taylor-Green step)."""
    n, dim = x.shape
    bad_x = bad_v = bad_rho = bad_p = 0
    dev = 0.0
    for i in numba.prange(n):
        for k in range(dim):
            bad_x += not math.isfinite(x[i, k])
            bad_v += not math.isfinite(v[i, k])
        bad_rho += not math.isfinite(rho[i])
        bad_p += not math.isfinite(p[i])
        d = abs(rho[i] / rho0[phase[i]] - 1.0) if kind[i] == 0 else 0.0
        dev = max(dev, d)
    return bad_x, bad_v, bad_rho, bad_p, dev


def _health(ps: ParticleSet, rho0: np.ndarray) -> str | None:
    *bad, worst = _health_scan(ps.x, ps.v, ps.rho, ps.p, ps.kind, ps.phase, rho0)
    for name, nbad in zip(("x", "v", "rho", "p"), bad):
        if nbad:
            return f"non-finite {name}"
    if worst > MAX_DENSITY_DEVIATION:
        fl = ps.kind == Kind.FLUID
        dev = np.abs(ps.rho[fl] / rho0[ps.phase[fl]] - 1.0)
        i = int(np.argmax(dev))
        return (f"density of particle {int(ps.id[fl][i])} is {ps.rho[fl][i]:.4g} kg/m^3, "
                f"{100 * dev[i]:.0f} % from rho0 (blow-up; is dt beyond eq 9?)")
    return None


def _sort(ps: ParticleSet, scheme: Scheme) -> None:
    ps.reorder(cell_order(ps.x, scheme.cfg.box, scheme.radius))


def run(cfg: SolverConfig, ps: ParticleSet | None, rundir, *, restart: bool = False,
        scene_yaml: str | None = None, progress: bool = True, max_steps: int | None = None) -> RunStats:
    """Run from ``ps`` (or from the latest checkpoint with ``restart``) to ``cfg.t_end``.

    ``max_steps`` stops early (for tests and smoke runs) after writing a checkpoint.
    Under ``mpiexec -n N`` (N > 1) the particles are decomposed over the ranks
    (solver.parallel); every rank calls this with the same arguments.
    """
    rundir = Path(rundir)
    dom = Domain(cfg)
    scheme = dom.make_scheme()
    integ = PredictorCorrector(scheme)
    ckpt_dir = rundir / "checkpoints"
    eps = 1e-12 * cfg.t_end
    probes = None
    if cfg.probes:
        from .probes import Probes
        probes = Probes(cfg.probes, scheme.radius, scheme.kernel.w, cfg.h, scheme.norm, comm=dom.comm)
    if restart:
        ck = latest_checkpoint(rundir)
        if ck is None:
            raise FileNotFoundError(f"{rundir}: --restart given but there is no checkpoint in {ckpt_dir}")
        ps, state = read_checkpoint(ck)
        # the next output after the checkpoint's time, also when the scene's output
        # interval changed since (the stored index counts in the old interval)
        state["out_index"] = int(math.floor(state["time"] / cfg.output_interval + 1e-9)) + 1
        ps = dom.distribute(ps, scheme)
        if probes is not None:
            probes.resume(rundir, state["time"])
    else:
        if ps is None:
            raise ValueError("particles are required unless restarting")
        if dom.is_root:
            for sub in ("snapshots", "checkpoints"):
                if (rundir / sub).exists():
                    shutil.rmtree(rundir / sub)
            (rundir / "snapshots").mkdir(parents=True, exist_ok=True)
            for f in rundir.glob("failed_*.h5"):
                f.unlink()
            if scene_yaml is not None:
                write_text_atomic(rundir / "scene.yaml", f"# airblast {__version__}\n" + scene_yaml)
        dom.comm.barrier()
        ps = dom.distribute(ps, scheme)
        _sort(ps, scheme)
        scheme.time = 0.0
        ev = integ.start(ps)
        dt, _ = scheme.dt(ev)
        state = {"time": 0.0, "step": 0, "dt": dt, "dt0": time_step(ev.dt_limits)[0], "out_index": 1}
        dom.write_snapshot(snapshot_path(rundir, 0), ps, time=0.0, step=0, dx=cfg.dx,
                           extra_fields=cfg.output_fields, scene_yaml=scene_yaml)
        if dom.is_root:
            write_xdmf(rundir)
        if probes is not None:
            probes.sample(ps, 0.0)
            probes.write(rundir)
        _checkpoint(dom, rundir, ps, state, cfg)

    threads_before = numba.get_num_threads()
    numba.set_num_threads(threads_for(ps.n))
    prog = Progress(cfg.t_end, enabled=progress, domain=dom)
    wall0 = _time.perf_counter()
    first_step_s = 0.0
    nsteps = psteps = pairs = 0
    try:
        while state["time"] < cfg.t_end - eps:
            if max_steps is not None and nsteps >= max_steps:
                break
            t_out = min(state["out_index"] * cfg.output_interval, cfg.t_end)
            dt = min(state["dt"], t_out - state["time"])
            dom.migrate(ps, rebalance=state["step"] % cfg.sort_every == 0)
            if state["step"] % cfg.sort_every == 0:
                _sort(ps, scheme)
            ts = _time.perf_counter()
            scheme.time = state["time"] + dt  # the evaluation is at the end of the step
            ev = integ.step(ps, dt)
            if nsteps == 0:
                first_step_s = _time.perf_counter() - ts
            state["step"] += 1
            state["time"] += dt
            nsteps += 1
            n_all, pairs_all, n_ex = dom.total(np.array([ps.n, scheme.pairs_per_eval, integ.excluded],
                                                        np.int64)).tolist()
            psteps += n_all
            pairs += pairs_all
            if integ.flux:
                cum = state.setdefault("boundary_mass", {})
                for name, dm in dom.sum_values(integ.flux).items():
                    cum[name] = cum.get(name, 0.0) + dm
            if n_ex:  # fluid through a wall (integrator._exclude_escaped)
                state["excluded_particles"] = state.get("excluded_particles", 0) + n_ex
                if dom.is_root:
                    print(f"airblast solve: step {state['step']} (t = {state['time']:.4e} s): "
                          f"{n_ex} fluid particle(s) went through a wall and were excluded "
                          f"({state['excluded_particles']} in all; their mass is "
                          "boundary_mass['excluded'])", file=sys.stderr, flush=True)
            dt_next, _ = scheme.dt(ev)
            dt_eq9, crit = time_step(ev.dt_limits)
            bad = dom.first_message(_health(ps, cfg.phases.rho0))
            if bad is None and dt_eq9 < cfg.dt_collapse * state["dt0"]:
                bad = (f"time step of eq 9 collapsed to {dt_eq9:.3e} s (< {cfg.dt_collapse:g} x "
                       f"initial {state['dt0']:.3e} s), limited by {crit}")
            if bad is not None:
                _fail(dom, rundir, ps, state, cfg, bad)
            state["dt"] = dt_next
            if probes is not None and state["step"] % cfg.probe_every == 0:
                probes.sample(ps, state["time"])
            if abs(state["time"] - t_out) <= eps:
                state["time"] = t_out
                dom.write_snapshot(snapshot_path(rundir, state["step"]), ps, time=t_out,
                                   step=state["step"], dx=cfg.dx, extra_fields=cfg.output_fields,
                                   scene_yaml=scene_yaml,
                                   attrs={"boundary_mass": state.get("boundary_mass", {}),
                                          "excluded_particles": state.get("excluded_particles", 0)})
                if dom.is_root:
                    write_xdmf(rundir)
                state["out_index"] += 1
                if probes is not None:
                    probes.write(rundir)
            if state["step"] % cfg.checkpoint_every == 0:
                if probes is not None:
                    probes.write(rundir)
                _checkpoint(dom, rundir, ps, state, cfg)
            prog.update(state["step"], state["time"], dt, ps, psteps)
        t_io = _time.perf_counter()
        if probes is not None:
            probes.write(rundir)
        _checkpoint(dom, rundir, ps, state, cfg)
        final_io_s = _time.perf_counter() - t_io
    finally:
        prog.close()
        numba.set_num_threads(threads_before)
    wall = _time.perf_counter() - wall0
    return RunStats(dom.total(ps.n), nsteps, wall, first_step_s, psteps, pairs, ranks=dom.size,
                    halo_s=getattr(scheme, "halo_s", 0.0), migrate_s=dom.migrate_s,
                    ghosts_per_step=getattr(scheme, "ghost_rows", 0) / max(getattr(scheme, "evaluations", 0), 1),
                    final_io_s=final_io_s)


def _checkpoint(dom: Domain, rundir: Path, ps: ParticleSet, state: dict, cfg: SolverConfig) -> None:
    d = rundir / "checkpoints"
    dom.write_checkpoint(d / f"ckpt_{state['step']:08d}.h5", ps, state)
    if dom.is_root:
        old = sorted(d.glob("ckpt_*.h5"))[: -cfg.keep_checkpoints]
        for f in old:
            f.unlink()


def _fail(dom: Domain, rundir: Path, ps: ParticleSet, state: dict, cfg: SolverConfig, why: str) -> None:
    path = rundir / f"failed_{state['step']:08d}.h5"
    dom.write_snapshot(path, ps, time=state["time"], step=state["step"], dx=cfg.dx, extra_fields=("a",))
    dom.comm.barrier()  # the file and the last checkpoint are complete before any rank reports
    last = latest_checkpoint(rundir)
    raise SolverDiverged(f"run diverged at step {state['step']} (t = {state['time']:.6e} s): {why}. "
                         f"Failing state written to {path}; last good checkpoint: {last}")
