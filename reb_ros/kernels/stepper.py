"""
Fixed-step classical Runge-Kutta (RK4) over a whole block of output samples, in one call.

Why RK4 (NOTES-NUMERICS): it keeps the 1-3 kHz ring resonance undamped (low-order L-stable
schemes lose 2-3 dB), it is stable for the regularised traction law when h |lambda| < 2.78, and
one call advances thousands of steps without Python. Between steps the Euler parameters are
renormalised and the imposed ring speed is re-applied exactly; the impact velocities of eq. 1
are latched at the first step on which a contact closes.
"""

import math

import numpy as np

from ._jit import jit
from .layout import (
    B_CAGE,
    B_IN,
    B_OUT,
    N_TC,
    NB,
    O_ACC,
    O_ANG,
    O_CAGE,
    O_POS,
    O_QIN,
    O_SHAFT,
    O_TAU,
    O_TILT,
    P_D,
    P_DRIVE,
    P_FLEX,
    P_MAXPEN,
    P_NRACE,
    P_NROW,
    P_SENSOR,
    P_VIMP,
    P_Z,
    S_Q,
    S_R,
    S_V,
    S_W,
)
from .rhs import body_count, interp_pl, quat_relative, rhs

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_PENETRATION = 2
STATUS_DETACHED = 3


@jit
def ring_offset(y):
    """Distance (m) between the inner- and outer-ring centres."""
    oi, oo = B_IN * NB + S_R, B_OUT * NB + S_R
    return math.sqrt((y[oi] - y[oo]) ** 2 + (y[oi + 1] - y[oo + 1]) ** 2
                     + (y[oi + 2] - y[oo + 2]) ** 2)


@jit
def _renormalise(y, nbody):
    for b in range(nbody):
        o = b * NB + S_Q
        s = math.sqrt(y[o] ** 2 + y[o + 1] ** 2 + y[o + 2] ** 2 + y[o + 3] ** 2)
        for k in range(4):
            y[o + k] /= s


@jit
def _record(t, y, k1, diag, rot, wg, par, out, row):
    """Write one output row from the state y and its derivative k1 at time t."""
    z = int(par[P_Z])
    sb = int(par[P_SENSOR])
    for k in range(3):
        out[row, O_ACC + k] = k1[sb * NB + S_V + k]
        out[row, O_ANG + k] = wg[sb, k]
    out[row, O_SHAFT] = wg[B_IN, 2]
    out[row, O_CAGE] = wg[B_CAGE, 2]
    oi, oo = B_IN * NB, B_OUT * NB
    for k in range(3):
        out[row, O_POS + k] = y[oi + S_R + k] - y[oo + S_R + k]
    # Relative rotation q_rel = conj(q_o) (x) q_i, then its swing part (spin about z removed).
    rw, rx, ry, rz = quat_relative(y, oo, oi)
    tn = math.sqrt(rw * rw + rz * rz)
    if tn > 1e-15:
        tw, tz = rw / tn, rz / tn
    else:
        tw, tz = 1.0, 0.0
    # swing = q_rel (x) conj(twist), twist = (tw, 0, 0, tz)
    out[row, O_TILT] = rw * tw + rz * tz
    out[row, O_TILT + 1] = rx * tw - ry * tz
    out[row, O_TILT + 2] = ry * tw + rx * tz
    out[row, O_TILT + 3] = rz * tw - rw * tz
    n_race = int(par[P_NRACE])
    nc = (n_race + 1) * z
    out[row, O_TAU] = diag[3 * nc]
    for ic in range(n_race * z):
        out[row, O_QIN + ic] = diag[2 * nc + ic]


@jit
def _latch_impacts(diag, vimp, nc, floor):
    """Eq. 1 needs the impact velocity of each contact: latch it when the contact closes."""
    for c in range(nc):
        if diag[c] <= 0.0:
            vimp[1, c] = 1.0
        elif vimp[1, c] > 0.5:
            vimp[0, c] = max(diag[nc + c], floor)
            vimp[1, c] = 0.0


@jit
def _max_penetration(diag, nc, limit):
    for c in range(nc):
        if diag[c] > limit:
            return c
    return -1


@jit
def reset_info(info, n_samples):
    """Start a call's ``info``: status ok, no time or place, all n_samples rows valid."""
    info[0] = 0.0
    info[1] = 0.0
    info[2] = -1.0
    info[3] = n_samples


@jit
def sample_checks(t, y, diag, nc, par, info, row):
    """
    Check the state at an output sample; return the status.

    STATUS_DETACHED if the ring centres are more than a ball diameter apart,
    STATUS_PENETRATION if a deflection exceeds ``P_MAXPEN``, else STATUS_OK; on failure
    ``info`` says when, where and which rows are valid.
    """
    if ring_offset(y) > par[P_D]:
        info[0] = STATUS_DETACHED
        info[1] = t
        info[2] = -1
        info[3] = row
        return STATUS_DETACHED
    bad = _max_penetration(diag, nc, par[P_MAXPEN])
    if bad >= 0:
        info[0] = STATUS_PENETRATION
        info[1] = t
        info[2] = bad
        info[3] = row
        return STATUS_PENETRATION
    return STATUS_OK


@jit
def advance_rk4(y, t0, h, n_sub, n_samples, sample_dt, par, mass, inertia, kh, ch, dmg,
                sp_t, sp_v, ld_t, ld_v, vimp, diag, rot, frc, mom, wg, k1, k2, k3, k4, ytmp,
                out, sub, info):
    """
    Advance y from t0 through n_samples sample intervals of n_sub RK4 steps of size h.

    Row k of ``out`` holds the outputs at t0 + k * sample_dt (before the k-th interval);
    ``sub`` (n_samples, n_sub, 3) the sensor body's acceleration at the start of every step
    (the input of the output's anti-alias filter).
    ``info`` (out, 4): [status, time of failure (s), contact or state index, rows of ``out``
    that are valid]. Returns the
    status: 0 ok, 1 non-finite state, 2 a deflection beyond ``P_MAXPEN``, 3 the rings came
    apart (centres more than a ball diameter apart: the load cannot be carried). On failure y holds
    the last finite state and rows up to the failing one are valid.
    """
    z = int(par[P_Z])
    nbody = body_count(par)
    fb = int(par[P_FLEX])
    nc = (int(par[P_NRACE]) + 1) * z
    n = y.shape[0]
    floor = par[P_VIMP]
    tc = np.zeros((1, 1, N_TC))          # unused: RK4 applies the traction itself
    sb = int(par[P_SENSOR])
    reset_info(info, n_samples)
    for row in range(n_samples):
        t_row = t0 + row * sample_dt
        for s in range(n_sub):
            t = t_row + s * h
            rhs(t, y, k1, par, mass, inertia, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v, vimp,
                diag, rot, frc, mom, wg, tc)
            for k in range(3):
                sub[row, s, k] = k1[sb * NB + S_V + k]
            if s == 0:
                status = sample_checks(t, y, diag, nc, par, info, row)
                if status != STATUS_OK:
                    return status
                _record(t, y, k1, diag, rot, wg, par, out, row)
            _latch_impacts(diag, vimp, nc, floor)
            for i in range(n):
                ytmp[i] = y[i] + 0.5 * h * k1[i]
            rhs(t + 0.5 * h, ytmp, k2, par, mass, inertia, kh, ch, dmg, sp_t, sp_v, ld_t,
                ld_v, vimp, diag, rot, frc, mom, wg, tc)
            for i in range(n):
                ytmp[i] = y[i] + 0.5 * h * k2[i]
            rhs(t + 0.5 * h, ytmp, k3, par, mass, inertia, kh, ch, dmg, sp_t, sp_v, ld_t,
                ld_v, vimp, diag, rot, frc, mom, wg, tc)
            for i in range(n):
                ytmp[i] = y[i] + h * k3[i]
            rhs(t + h, ytmp, k4, par, mass, inertia, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v,
                vimp, diag, rot, frc, mom, wg, tc)
            finite = True
            for i in range(n):
                ytmp[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                if not math.isfinite(ytmp[i]):
                    finite = False
                    info[2] = i
                    break
            if not finite:
                info[0] = STATUS_NONFINITE
                info[1] = t + h
                info[3] = row + 1
                return STATUS_NONFINITE
            for i in range(n):
                y[i] = ytmp[i]
            _renormalise(y, nbody)
            if par[P_DRIVE] > 0.5:
                om, _ = interp_pl(t + h, sp_t, sp_v, 0)
                y[B_IN * NB + S_W + 2] = om
                if fb > 0:                   # every row's inner ring (one shaft)
                    for r in range(1, int(par[P_NROW])):
                        y[(fb + 3 * (r - 1) + B_IN) * NB + S_W + 2] = om
    # Leave diag and the work arrays describing the final state.
    rhs(t0 + n_samples * sample_dt, y, k1, par, mass, inertia, kh, ch, dmg, sp_t, sp_v, ld_t,
        ld_v, vimp, diag, rot, frc, mom, wg, tc)
    return STATUS_OK


@jit
def evaluate(t, y, dy, par, mass, inertia, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v, vimp, diag,
             rot, frc, mom, wg):
    """Evaluate the right-hand side once (for tests, statics and diagnostics)."""
    tc = np.zeros((int(par[P_Z]), int(par[P_NRACE]) + 1, N_TC))
    return rhs(t, y, dy, par, mass, inertia, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v, vimp, diag,
               rot, frc, mom, wg, tc)
