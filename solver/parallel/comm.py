"""The communicator of a run, and how many Numba threads each rank gets.

``world()`` returns :class:`SerialComm` unless the MPI launcher started more than one
rank (``PMI_SIZE`` from MPICH's Hydra, ``OMPI_COMM_WORLD_SIZE`` from Open MPI,
``PMIX_SIZE``/``SLURM_NTASKS`` under ``srun``), so a serial run neither imports mpi4py
nor initialises MPI. Both classes offer the few collectives the solver uses, with
mpi4py's semantics, so the serial code path is the parallel one with size 1.
"""

from __future__ import annotations

import os

import numpy as np

#: environment variables a launcher sets to the number of ranks (checked in order)
SIZE_VARS = ("PMI_SIZE", "OMPI_COMM_WORLD_SIZE", "PMIX_SIZE")
#: ... and to the number of ranks on this node
LOCAL_SIZE_VARS = ("MPI_LOCALNRANKS", "OMPI_COMM_WORLD_LOCAL_SIZE", "SLURM_NTASKS_PER_NODE")


def launched_size() -> int:
    """Ranks the launcher started (1 without a launcher), read from the environment."""
    for var in SIZE_VARS:
        if os.environ.get(var, "").isdigit():
            return int(os.environ[var])
    if "SLURM_PROCID" in os.environ and os.environ.get("SLURM_NTASKS", "").isdigit():
        return int(os.environ["SLURM_NTASKS"])
    return 1


def default_threads_per_rank() -> int:
    """Cores available to this process // ranks on this node, at least 1; under SLURM
    ``--cpus-per-task`` (``SLURM_CPUS_PER_TASK``) is the answer. Ranks x threads then
    never exceeds the cores, whatever the launcher."""
    if os.environ.get("SLURM_CPUS_PER_TASK", "").isdigit():
        return max(1, int(os.environ["SLURM_CPUS_PER_TASK"]))
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    local = 1
    for var in LOCAL_SIZE_VARS:
        if os.environ.get(var, "").isdigit():
            local = int(os.environ[var])
            break
    else:
        local = launched_size()
    return max(1, cores // max(1, local))


def share_cores(threads_per_rank: int | None = None) -> None:
    """Numba threads of this rank: ``threads_per_rank`` or, under mpiexec, this node's
    share (:func:`default_threads_per_rank`), so ranks x threads never exceeds the cores.
    Serial without the argument: the global setting stays."""
    if threads_per_rank is None and launched_size() <= 1:
        return
    import numba
    numba.set_num_threads(min(numba.config.NUMBA_NUM_THREADS, threads_per_rank or default_threads_per_rank()))


class SerialComm:
    """Size-1 stand-in for an MPI communicator (mpi4py lower-case API subset)."""

    rank = 0
    size = 1

    def allreduce(self, value, op: str = "sum"):
        return value

    def allgather(self, value) -> list:
        return [value]

    def gather(self, value, root: int = 0) -> list:
        return [value]

    def bcast(self, value, root: int = 0):
        return value

    def barrier(self) -> None:
        pass


class MPIComm:
    """mpi4py's COMM_WORLD with reductions named by string (``"sum"``, ``"min"``,
    ``"max"``); numpy arrays are reduced element-wise with the buffer interface."""

    def __init__(self):
        from mpi4py import MPI

        self.MPI = MPI
        self.comm = MPI.COMM_WORLD
        self.rank = self.comm.Get_rank()
        self.size = self.comm.Get_size()
        self._ops = {"sum": MPI.SUM, "min": MPI.MIN, "max": MPI.MAX}

    def allreduce(self, value, op: str = "sum"):
        if isinstance(value, np.ndarray):
            out = np.empty_like(value)
            self.comm.Allreduce(np.ascontiguousarray(value), out, op=self._ops[op])
            return out
        return self.comm.allreduce(value, op=self._ops[op])

    def allgather(self, value) -> list:
        return self.comm.allgather(value)

    def gather(self, value, root: int = 0):
        return self.comm.gather(value, root=root)

    def bcast(self, value, root: int = 0):
        return self.comm.bcast(value, root=root)

    def barrier(self) -> None:
        self.comm.Barrier()


_WORLD: SerialComm | MPIComm | None = None


def world() -> SerialComm | MPIComm:
    """The run's communicator (created once per process)."""
    global _WORLD
    if _WORLD is None:
        _WORLD = MPIComm() if launched_size() > 1 else SerialComm()
    return _WORLD
