"""
Fixed-step classical Runge-Kutta (RK4) over a whole block of output samples, in one call.

Why RK4 (docs/integrators.md): it keeps the 1-3 kHz ring resonance undamped (low-order
L-stable schemes lost 2-3 dB of it on a planar prototype of this model), it is stable for the
regularised traction law when h |lambda| < 2.78, and one call advances thousands of steps
without Python. Between steps the Euler parameters are
renormalised and the imposed ring speed is re-applied exactly; the impact velocities of eq. 1
are latched at the first step on which a contact closes.
"""

import math

from ._jit import jit
from .layout import (
    B_CAGE,
    B_IN,
    B_OUT,
    DG_DELTA,
    DG_LOAD,
    DG_RATE,
    DG_TAU,
    INFO_ROWS,
    INFO_STATUS,
    INFO_TIME,
    INFO_WHERE,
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
    P_MAXPEN,
    P_NRACE,
    P_SENSOR,
    P_VIMP,
    P_Z,
    S_Q,
    S_R,
    S_V,
    VI_OPEN,
    VI_V,
)
from .bodies import body_count, impose_shaft_speed, interp_pl, quat_relative
from .rhs import rhs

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
def _record(t, y, k1, work, par, out, row):
    """Write one output row from the state y and its derivative k1 at time t."""
    diag, wg = work.diag, work.wg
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
    out[row, O_TAU] = diag[DG_TAU * nc]
    for ic in range(n_race * z):
        out[row, O_QIN + ic] = diag[DG_LOAD * nc + ic]


@jit
def _latch_impacts(diag, vimp, nc, floor):
    """Eq. 1 needs the impact velocity of each contact: latch it when the contact closes."""
    for c in range(nc):
        if diag[DG_DELTA * nc + c] <= 0.0:
            vimp[VI_OPEN, c] = 1.0
        elif vimp[VI_OPEN, c] > 0.5:
            vimp[VI_V, c] = max(diag[DG_RATE * nc + c], floor)
            vimp[VI_OPEN, c] = 0.0


@jit
def _max_penetration(diag, nc, limit):
    for c in range(nc):
        if diag[DG_DELTA * nc + c] > limit:
            return c
    return -1


@jit
def fail(info, status, t, where, rows):
    """Record a failure in ``info`` (status, time (s), contact or state index, valid rows)."""
    info[INFO_STATUS] = status
    info[INFO_TIME] = t
    info[INFO_WHERE] = where
    info[INFO_ROWS] = rows
    return status


@jit
def rk4_stage(ytmp, y, a, k, n):
    """An RK4 stage's argument: ytmp = y + a k (the first n numbers)."""
    for i in range(n):
        ytmp[i] = y[i] + a * k[i]


@jit
def after_forces(t, y, acc, sample, row, par, work, output):
    """
    At every step, once the forces at t are known (acc: the derivative or the kick's).

    At an output sample (``sample``): the checks of :func:`sample_checks` and the output row;
    then the impact velocities of the contacts that closed (eq. 1). Returns the status.
    """
    nc = (int(par[P_NRACE]) + 1) * int(par[P_Z])
    if sample:
        status = sample_checks(t, y, work.diag, nc, par, output.info, row)
        if status != STATUS_OK:
            return status
        _record(t, y, acc, work, par, output.out, row)
    _latch_impacts(work.diag, work.vimp, nc, par[P_VIMP])
    return STATUS_OK


@jit
def reset_info(info, n_samples):
    """Start a call's ``info``: status ok, no time or place, all n_samples rows valid."""
    info[INFO_STATUS] = STATUS_OK
    info[INFO_TIME] = 0.0
    info[INFO_WHERE] = -1.0
    info[INFO_ROWS] = n_samples


@jit
def sample_checks(t, y, diag, nc, par, info, row):
    """
    Check the state at an output sample; return the status.

    STATUS_DETACHED if the ring centres are more than a ball diameter apart,
    STATUS_PENETRATION if a deflection exceeds ``P_MAXPEN``, else STATUS_OK; on failure
    ``info`` says when, where and which rows are valid.
    """
    if ring_offset(y) > par[P_D]:
        return fail(info, STATUS_DETACHED, t, -1, row)
    bad = _max_penetration(diag, nc, par[P_MAXPEN])
    if bad >= 0:
        return fail(info, STATUS_PENETRATION, t, bad, row)
    return STATUS_OK


@jit
def advance_rk4(y, block, model, cmd, work, stages, output):
    """
    Advance y from block.t0 through block.n_samples sample intervals of n_sub RK4 steps.

    y : (13 nbody,) state, advanced in place. block : state.Block (t0, h, n_sub, n_samples,
    sample_dt). model, cmd, work : state.ModelArrays, Commands, Scratch (the right-hand side's,
    :func:`rhs.rhs`; work.tc is not used: RK4 applies the traction itself). stages :
    state.Rk4Stages. output : state.Output; row k of ``output.out`` holds the outputs at
    t0 + k sample_dt (before the k-th interval); ``output.sub`` (n_samples, n_sub, 3) the sensor
    body's acceleration at the start of every step (the input of the output's anti-alias
    filter); ``output.info`` (N_INFO,) [status, time of failure (s), contact or state index,
    rows of ``out`` that are valid] (layout.INFO_*).

    Returns the status: 0 ok, 1 non-finite state, 2 a deflection beyond ``P_MAXPEN``, 3 the
    rings came apart (centres more than a ball diameter apart: the load cannot be carried).
    On failure y holds the last finite state and rows up to the failing one are valid.
    """
    t0, h, n_sub, n_samples, sample_dt = (block.t0, block.h, block.n_sub, block.n_samples,
                                          block.sample_dt)
    k1, k2, k3, k4, ytmp = stages.k1, stages.k2, stages.k3, stages.k4, stages.ytmp
    sub, info = output.sub, output.info
    par = model.par
    sp_t, sp_v = cmd.sp_t, cmd.sp_v
    nbody = body_count(par)
    n = y.shape[0]
    sb = int(par[P_SENSOR])
    reset_info(info, n_samples)
    for row in range(n_samples):
        t_row = t0 + row * sample_dt
        for s in range(n_sub):
            t = t_row + s * h
            rhs(t, y, k1, model, cmd, work)
            for k in range(3):
                sub[row, s, k] = k1[sb * NB + S_V + k]
            status = after_forces(t, y, k1, s == 0, row, par, work, output)
            if status != STATUS_OK:
                return status
            rk4_stage(ytmp, y, 0.5 * h, k1, n)
            rhs(t + 0.5 * h, ytmp, k2, model, cmd, work)
            rk4_stage(ytmp, y, 0.5 * h, k2, n)
            rhs(t + 0.5 * h, ytmp, k3, model, cmd, work)
            rk4_stage(ytmp, y, h, k3, n)
            rhs(t + h, ytmp, k4, model, cmd, work)
            for i in range(n):
                ytmp[i] = y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                if not math.isfinite(ytmp[i]):
                    return fail(info, STATUS_NONFINITE, t + h, i, row + 1)
            for i in range(n):
                y[i] = ytmp[i]
            _renormalise(y, nbody)
            if par[P_DRIVE] > 0.5:
                om, _ = interp_pl(t + h, sp_t, sp_v, 0)
                impose_shaft_speed(y, par, om)
    # Leave diag and the work arrays describing the final state.
    rhs(t0 + n_samples * sample_dt, y, k1, model, cmd, work)
    return STATUS_OK


@jit
def evaluate(t, y, dy, model, cmd, work):
    """Evaluate the right-hand side once (for tests, statics and diagnostics)."""
    return rhs(t, y, dy, model, cmd, work)
