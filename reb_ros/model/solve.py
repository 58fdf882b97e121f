"""
The numerical solvers of a run's start: complete elliptic integrals, scalar and vector roots,
non-negative least squares.

They are here instead of scipy's because every process that builds a model needs them before
its first sample, and importing ``scipy.optimize``, ``scipy.special`` and
``scipy.spatial`` took 0.4-0.6 s of a node's start-up (docs/performance.md). :func:`root`
falls back to scipy's MINPACK ``hybr`` (imported then) where its Newton iteration does not
converge, so a start that scipy solved is still solved.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Callable

import numpy as np

#: Relative step of the forward-difference Jacobian: sqrt of the double precision epsilon.
FD_STEP = math.sqrt(np.finfo(float).eps)
NEWTON_MAXITER = 200
#: Backtracking: the step is halved until the residual norm falls by this fraction of it.
ARMIJO = 1e-4
MIN_DAMPING = 1e-10


def ellipke(m: float) -> tuple[float, float]:
    """
    Return the complete elliptic integrals K(m) and E(m) of the parameter m (0 <= m < 1).

    The arithmetic-geometric mean of 1 and sqrt(1 - m) (Abramowitz & Stegun 17.6.1-17.6.4):
    K = pi / (2 a_N), E = K (1 - sum_n 2^(n-1) c_n^2) with c_0^2 = m and
    c_(n+1) = (a_n - b_n) / 2; it converges quadratically, to within a few units of the
    last place of scipy.special.ellipk and ellipe (test/test_solve.py).
    """
    if not 0.0 <= m < 1.0:
        raise ValueError(f'm={m!r} must be in [0, 1).')
    a, b = 1.0, math.sqrt(1.0 - m)
    total = 0.5 * m                      # 2^-1 c_0^2
    power = 0.5
    while True:
        c = 0.5 * (a - b)
        a, b = 0.5 * (a + b), math.sqrt(a * b)
        power *= 2.0
        total += power * c * c
        # The next c is about c^2 / (4 a), below the last place: a is the limit.
        if c < 1e-9 * a:
            break
    k = math.pi / (2.0 * a)
    return k, k * (1.0 - total)


def bisect(fun: Callable[[float], float], a: float, b: float, xtol: float,
           rtol: float) -> float:
    """
    Return a root of a continuous fun that changes sign on [a, b], to within
    xtol + rtol |x| (bisection: it cannot fail on a bracket).

    Raises
    ------
    ValueError
        When fun(a) and fun(b) have the same sign.
    """
    fa, fb = fun(a), fun(b)
    if fa == 0.0:
        return a
    if fb == 0.0:
        return b
    if (fa > 0.0) == (fb > 0.0):
        raise ValueError(f'f({a!r}) = {fa!r} and f({b!r}) = {fb!r} have the same sign.')
    while True:
        mid = 0.5 * (a + b)
        if abs(b - a) <= 2.0 * (xtol + rtol * abs(mid)) or mid in (a, b):
            return mid
        fm = fun(mid)
        if fm == 0.0:
            return mid
        if (fm > 0.0) == (fa > 0.0):
            a, fa = mid, fm
        else:
            b = mid


@dataclass(frozen=True)
class RootResult:
    """
    A root of a vector function: x, whether it converged, the function evaluations, the
    method that found it (``newton`` or ``hybr``), and whether fun was flat at x0 (a zero
    Jacobian: no method can move from there).
    """

    x: np.ndarray
    success: bool
    nfev: int
    method: str
    flat: bool = False


def _jacobian(fun, x: np.ndarray, f: np.ndarray) -> np.ndarray:
    jac = np.empty((f.size, x.size))
    for k in range(x.size):
        step = FD_STEP * max(abs(x[k]), 1.0)
        trial = x.copy()
        trial[k] += step
        jac[:, k] = (np.asarray(fun(trial), dtype=float) - f) / (trial[k] - x[k])
    return jac


def newton(fun: Callable[[np.ndarray], np.ndarray], x0, xtol: float) -> RootResult:
    """
    Damped quasi-Newton iteration for fun(x) = 0 (square system).

    The Jacobian is taken by forward differences and then carried by Broyden's update
    (Dennis & Schnabel, Numerical Methods for Unconstrained Optimization and Nonlinear
    Equations, 1983, alg. 8.1.1) from step to step, as MINPACK's hybr does; it is taken anew
    where a step lowered |f| by less than half, or where no step along the carried one
    lowers it. Each step solves J dx = -f and is halved until |f| falls by ARMIJO of the
    step's share (ibid., alg. 6.3.5, on |f|). Converged, as hybr, when a step, taken or tried
    on a fresh Jacobian, is at most xtol of |x| (the callers check the residual they need);
    not converged when no step down to MIN_DAMPING of Newton's lowers |f|, or after
    NEWTON_MAXITER steps.
    """
    x = np.array(x0, dtype=float)
    f = np.asarray(fun(x), dtype=float)
    nfev = 1
    jac: np.ndarray | None = None
    fresh = False
    for it in range(NEWTON_MAXITER):
        if not np.all(np.isfinite(f)):
            break
        norm_f = float(np.linalg.norm(f))
        if norm_f == 0.0:
            return RootResult(x, True, nfev, 'newton')
        if jac is None:
            jac = _jacobian(fun, x, f)
            nfev += x.size
            fresh = True
            if it == 0 and not np.any(jac):
                return RootResult(x, False, nfev, 'newton', flat=True)
        try:
            dx = np.linalg.solve(jac, -f)
        except np.linalg.LinAlgError:
            dx = np.linalg.lstsq(jac, -f, rcond=None)[0]
        if not np.all(np.isfinite(dx)):
            break
        tol = xtol * max(float(np.linalg.norm(x)), xtol)
        size = float(np.linalg.norm(dx))
        t = 1.0
        accepted = False
        while t * size > tol and t >= MIN_DAMPING:
            trial = x + t * dx
            f_trial = np.asarray(fun(trial), dtype=float)
            nfev += 1
            if (np.all(np.isfinite(f_trial))
                    and np.linalg.norm(f_trial) <= (1.0 - ARMIJO * t) * norm_f):
                accepted = True
                break
            t *= 0.5
        if not accepted:
            if not fresh:
                jac = None                   # the carried Jacobian's direction: take it anew
                continue
            # The step has shrunk to xtol of |x| without lowering |f| (at its round-off near
            # a root): hybr's success rule, as its trust region does; or no step lowers |f|.
            return RootResult(x, t * size <= tol, nfev, 'newton')
        step = trial - x
        jac = jac + np.outer(f_trial - f - jac @ step, step) / float(step @ step)
        fresh = False
        if np.linalg.norm(f_trial) > 0.5 * norm_f:
            jac = None                       # slow progress: a fresh Jacobian next
        x, f = trial, f_trial
        if t * size <= tol:
            return RootResult(x, True, nfev, 'newton')
    return RootResult(x, False, nfev, 'newton')


def root(fun: Callable[[np.ndarray], np.ndarray], x0, xtol: float) -> RootResult:
    """
    Solve fun(x) = 0: :func:`newton`, or where it does not converge (and fun is not flat at
    x0) scipy's MINPACK hybr from x0 (``scipy.optimize.root(fun, x0, method='hybr',
    options={'xtol': xtol})``, imported then).
    """
    sol = newton(fun, x0, xtol)
    if sol.success or sol.flat:
        return sol
    from scipy.optimize import root as scipy_root

    hybr = scipy_root(fun, np.array(x0, dtype=float), method='hybr', options={'xtol': xtol})
    return RootResult(np.asarray(hybr.x, dtype=float), bool(hybr.success),
                      sol.nfev + int(hybr.nfev), 'hybr')


def nnls(a: np.ndarray, b: np.ndarray, maxiter: int) -> np.ndarray:
    """
    Return x >= 0 minimising |a x - b| (Lawson & Hanson, Solving Least Squares Problems,
    1974, ch. 23, algorithm NNLS: the active-set method of scipy.optimize.nnls).

    Raises
    ------
    RuntimeError
        When the iteration limit is reached.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    n = a.shape[1]
    x = np.zeros(n)
    passive = np.zeros(n, dtype=bool)
    tol = 10.0 * max(a.shape) * np.finfo(float).eps * float(np.abs(a).sum(axis=0).max())
    w = a.T @ (b - a @ x)
    iterations = 0
    while not passive.all() and np.max(np.where(passive, -np.inf, w)) > tol:
        passive[int(np.argmax(np.where(passive, -np.inf, w)))] = True
        while True:
            iterations += 1
            if iterations > maxiter:
                raise RuntimeError(f'nnls did not converge in maxiter={maxiter} iterations.')
            s = np.zeros(n)
            s[passive] = np.linalg.lstsq(a[:, passive], b, rcond=None)[0]
            if s[passive].min() > 0.0:
                break
            blocking = passive & (s <= 0.0)
            alpha = float(np.min(x[blocking] / (x[blocking] - s[blocking])))
            x = x + alpha * (s - x)
            passive &= x > tol
            x[~passive] = 0.0
        x = s
        w = a.T @ (b - a @ x)
    return x
