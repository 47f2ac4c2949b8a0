"""SPH smoothing kernels: W(r, h) and dW/dr, selected by name.

The quintic spline of the paper (eq 2) and the Wendland C2 function (Wendland 1995),
which is free of the pairing instability (Dehnen & Aly 2012, MNRAS 425:1068: its
Fourier transform is positive, a B-spline's is not). A kernel is a pair of ``@njit``
functions plus its support radius in units of h, so the physics terms do not change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba as nb

#: LLVM fast-math flags of the pair passes that inline these kernels: 'arcp' turns the
#: division by the loop constant h into a multiplication, 'contract' fuses multiply-adds.
#: Still float64 throughout; no reassociation and no finite-math assumption, so NaN
#: checks keep working. Measured (2D Taylor-Green nx = 100, 1 thread): 19.2 -> 16.1 ms/step.
PAIR_FASTMATH = {"arcp", "contract"}  # a set: Numba refuses a frozenset

#: Quintic-spline normalisation sigma_d / h^d (Morris 1997, support 3h).
#: 3D: 1/(120 pi) as in the paper's eq 2; 2D: 7/(478 pi); 1D: 1/120.
QUINTIC_NORM = {1: 1.0 / 120.0, 2: 7.0 / (478.0 * math.pi), 3: 1.0 / (120.0 * math.pi)}


@nb.njit(cache=True, inline="always")
def quintic_w(r, h, norm):
    """Quintic spline W(r, h), paper eq 2; ``norm`` = sigma_d / h^d.

    Branch-free: the (k - q)_+ terms are clamped at 0 instead of tested. Once the
    particles leave the lattice, which branch a neighbour takes is random and a
    mispredicted branch per pair cost more than the two polynomial terms it skipped
    (measured: the density-gradient pass doubled in time over 400 Taylor-Green steps)."""
    q = r / h
    t3 = max(3.0 - q, 0.0)
    t2 = max(2.0 - q, 0.0)
    t1 = max(1.0 - q, 0.0)
    w = t3 * t3 * t3 * t3 * t3
    w -= 6.0 * t2 * t2 * t2 * t2 * t2
    w += 15.0 * t1 * t1 * t1 * t1 * t1
    return norm * w


@nb.njit(cache=True, inline="always")
def quintic_dw(r, h, norm):
    """dW/dr of the quintic spline (eq 2), <= 0; ``norm`` = sigma_d / h^d. Branch-free
    like :func:`quintic_w`."""
    q = r / h
    t3 = max(3.0 - q, 0.0)
    t2 = max(2.0 - q, 0.0)
    t1 = max(1.0 - q, 0.0)
    d = -5.0 * t3 * t3 * t3 * t3
    d += 30.0 * t2 * t2 * t2 * t2
    d -= 75.0 * t1 * t1 * t1 * t1
    return norm * d / h


@nb.njit(cache=True, inline="always")
def quintic_w_dw(r, h, norm):
    """(W, dW/dr) of the quintic spline (eq 2) from one set of (k - q)_+ powers, for a
    pass that needs both (particle shifting): about a dozen flops per pair fewer than
    the two functions."""
    q = r / h
    t3 = max(3.0 - q, 0.0)
    t2 = max(2.0 - q, 0.0)
    t1 = max(1.0 - q, 0.0)
    p3 = t3 * t3 * t3 * t3
    p2 = t2 * t2 * t2 * t2
    p1 = t1 * t1 * t1 * t1
    w = t3 * p3 - 6.0 * t2 * p2 + 15.0 * t1 * p1
    d = -5.0 * p3 + 30.0 * p2 - 75.0 * p1
    return norm * w, norm * d / h


#: Wendland C2 normalisation sigma_d / h^d (support 2h; Dehnen & Aly 2012 Table 1 with
#: H = 2h): 2D 7/(4 pi), 3D 21/(16 pi). Its 1D form is another polynomial: not provided.
WENDLAND_C2_NORM = {2: 7.0 / (4.0 * math.pi), 3: 21.0 / (16.0 * math.pi)}


@nb.njit(cache=True, inline="always")
def wendland_c2_w(r, h, norm):
    """Wendland C2, W = norm (1 - q/2)^4 (2 q + 1), q = r / h <= 2 (Wendland 1995)."""
    q = r / h
    t = max(1.0 - 0.5 * q, 0.0)
    t2 = t * t
    return norm * t2 * t2 * (2.0 * q + 1.0)


@nb.njit(cache=True, inline="always")
def wendland_c2_dw(r, h, norm):
    """dW/dr of the Wendland C2 function, norm (-5 q (1 - q/2)^3) / h, <= 0."""
    q = r / h
    t = max(1.0 - 0.5 * q, 0.0)
    return norm * (-5.0 * q * t * t * t) / h


@nb.njit(cache=True, inline="always")
def wendland_c2_w_dw(r, h, norm):
    """(W, dW/dr) of the Wendland C2 function from one (1 - q/2)^3."""
    q = r / h
    t = max(1.0 - 0.5 * q, 0.0)
    t3 = t * t * t
    return norm * t3 * t * (2.0 * q + 1.0), norm * (-5.0 * q * t3) / h


#: kernel numbers for :func:`kernel_w` / :func:`kernel_dw`
QUINTIC = 0
WENDLAND_C2 = 1


@nb.njit(cache=True, inline="always")
def kernel_w(kid, r, h, norm):
    """W(r, h) of kernel number ``kid`` (Kernel.id).

    The pair passes are closures that hold ``kid`` as a constant, so the branch folds
    away; they must not hold the kernel's dispatcher itself: Numba keys its on-disk cache
    of a closure by the pickled closure variables, and a dispatcher pickles with a fresh
    uuid per process, so every process compiled every pass again (about 7 s)."""
    if kid == QUINTIC:
        return quintic_w(r, h, norm)
    if kid == WENDLAND_C2:
        return wendland_c2_w(r, h, norm)
    return math.nan


@nb.njit(cache=True, inline="always")
def kernel_dw(kid, r, h, norm):
    """dW/dr of kernel number ``kid`` (see :func:`kernel_w`)."""
    if kid == QUINTIC:
        return quintic_dw(r, h, norm)
    if kid == WENDLAND_C2:
        return wendland_c2_dw(r, h, norm)
    return math.nan


@nb.njit(cache=True, inline="always")
def kernel_w_dw(kid, r, h, norm):
    """(W, dW/dr) of kernel number ``kid`` in one evaluation (see :func:`kernel_w`)."""
    if kid == QUINTIC:
        return quintic_w_dw(r, h, norm)
    if kid == WENDLAND_C2:
        return wendland_c2_w_dw(r, h, norm)
    return math.nan, math.nan


@dataclass(frozen=True)
class Kernel:
    name: str
    id: int  # its number for kernel_w / kernel_dw
    support: float  # radius of the sphere of influence in units of h (R = support * h)
    w: object
    dw: object
    norms: dict

    def norm(self, dim: int, h: float) -> float:
        """sigma_d / h^d, the factor passed to ``w`` and ``dw``."""
        if dim not in self.norms:
            raise ValueError(f"kernel {self.name!r} has no {dim}D form; use one of dim {sorted(self.norms)}")
        return self.norms[dim] / h**dim


KERNELS = {"quintic": Kernel("quintic", QUINTIC, 3.0, quintic_w, quintic_dw, QUINTIC_NORM),
           "wendland_c2": Kernel("wendland_c2", WENDLAND_C2, 2.0, wendland_c2_w, wendland_c2_dw,
                                 WENDLAND_C2_NORM)}


def get_kernel(name: str) -> Kernel:
    try:
        return KERNELS[name]
    except KeyError:
        raise ValueError(f"unknown kernel {name!r}; known: {sorted(KERNELS)}") from None
