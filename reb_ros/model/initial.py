"""
Initial state: quasi-static load distribution, then kinematic (no-slip) velocities.

The static problem (Harris & Kotzalas, Essential Concepts, ch. 7, eq. 7.4-7.20 in vector form):
find the inner-ring displacement u such that the ball loads Q_j = k_n delta_j^1.5, with k_n
the series constant of eq. 2 and delta_j the approach of the two groove curvature centres of
ball j beyond their unloaded distance, balance the applied force. Each ball is then placed on
the line between its two groove centres where the inner and outer deflections carry the same
load, so the dynamic run starts without a large transient.
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from ..errors import ModelError
from ..kernels import layout as L
from .build import Model
from .defect import Defect
from .housing import core_bodies, static_offsets, with_housing
from .operating import check_start
from .solve import root
from .start import load_line_azimuth, start_azimuth


def groove_centres(model: Model, u: np.ndarray, psi: np.ndarray,
                   u_outer: np.ndarray | None = None,
                   tilt: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """
    Inner and outer groove-centre positions (z, 3) for ring translations u, u_outer.

    Multi-row bearings (paper 3.3): ball j's groove centres are those of its row (race-table
    rows). ``tilt`` (2,): a small rotation (rad) of the inner ring about x and y.
    """
    par = model.par
    e = np.stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)], axis=1)
    if model.n_row == 1 and tilt is None:
        ci = par[L.P_RCI] * e + np.array([0.0, 0.0, par[L.P_ZCI]]) + u
        co = par[L.P_RCO] * e + np.array([0.0, 0.0, par[L.P_ZCO]])
    else:
        rci, zci, rco, zco = row_grooves(model)
        ci = rci[:, None] * e
        ci[:, 2] = zci
        if tilt is not None:
            ci = ci @ _rotation(tilt).T
        ci = ci + u
        co = rco[:, None] * e
        co[:, 2] = zco
    if u_outer is not None:
        co = co + u_outer
    return ci, co


def row_grooves(model: Model) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """
    Per-ball groove-centre circle radii and axial positions (z,) each: R_ci, z_ci, R_co, z_co.

    Read from the race table (two race contacts per ball: inner, outer), ball j in row
    j // z_row.
    """
    par = model.par
    rt = par[int(par[L.P_RACE_BASE]):].reshape(-1, L.N_RT)
    n_race = model.n_race
    z_row = model.z // model.n_row
    rows = np.arange(model.z) // z_row
    inner = rt[rows * n_race]
    outer = rt[rows * n_race + n_race - 1]
    return inner[:, L.RT_RC], inner[:, L.RT_ZC], outer[:, L.RT_RC], outer[:, L.RT_ZC]


def row_contact_signs(model: Model) -> np.ndarray:
    """
    Per-ball orientation of the contact angle (z,): +1 with the inner groove centre at +z.

    0 where both centres lie in one plane (radial bearings).
    """
    _, zci, _, zco = row_grooves(model)
    return np.sign(zci - zco)


def _rotation(tilt: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector (tilt[0], tilt[1], 0)."""
    v = np.array([tilt[0], tilt[1], 0.0])
    ang = float(np.linalg.norm(v))
    if ang < 1e-300:
        return np.eye(3)
    k = v / ang
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(ang) * kx + (1.0 - math.cos(ang)) * kx @ kx


def _ball_loads(model: Model, u: np.ndarray, psi: np.ndarray, u_outer=None, tilt=None):
    par = model.par
    ci, co = groove_centres(model, u, psi, u_outer, tilt)
    sep = ci - co
    dist = np.linalg.norm(sep, axis=1)
    free = (par[L.P_RGI] - 0.5 * par[L.P_D]) + (par[L.P_RGO] - 0.5 * par[L.P_D])
    delta = dist - free
    q = model.k_series * np.clip(delta, 0.0, None) ** 1.5
    unit = sep / dist[:, None]
    return q, unit, delta, ci, co


def static_displacement(model: Model, force: np.ndarray, psi: np.ndarray,
                        u_outer: np.ndarray | None = None) -> np.ndarray:
    """Inner-ring translation (m) that balances ``force`` (N) on the ring, balls at psi."""
    force = np.asarray(force, dtype=float)
    if not np.any(force):
        return np.zeros(3)
    scale = 1e-5

    def residual(x):
        q, unit, _, _, _ = _ball_loads(model, x * scale, psi, u_outer)
        # Force of the balls on the inner ring is -Q along the centre-to-centre unit vector.
        return (force - (q[:, None] * unit).sum(axis=0)) / max(np.abs(force).max(), 1.0)

    fdir = force / np.linalg.norm(force)
    best = None
    for guess in (1.0, 3.0, 0.3, 10.0):
        sol = root(residual, guess * fdir, xtol=1e-13)
        if sol.success and np.max(np.abs(residual(sol.x))) < 1e-9:
            best = sol.x * scale
            break
    if best is None:
        raise ModelError(f'The static load distribution for the force {force.tolist()} N has '
                         'no solution (the bearing cannot carry it in this configuration).')
    return best


def tilting(model: Model, force: np.ndarray, u: np.ndarray, psi: np.ndarray,
             u_outer: np.ndarray) -> bool:
    """
    Whether the balls' loads at translation ``u`` leave a tilting moment on the inner ring.

    A single row whose contact lines do not all pass through the ring's centre (an angular-
    contact bearing under combined load: Harris & Kotzalas, Advanced Concepts, ch. 1) tilts
    the free ring; the start must then solve the pose (:func:`static_pose`), or the ring starts
    off its equilibrium by the whole moment. A radial load on contacts in the ring's plane
    leaves none (the moment's x, y parts are exactly zero there).
    """
    q, unit, _, ci, _ = _ball_loads(model, u, psi, u_outer)
    fb = -q[:, None] * unit
    m = np.cross(ci - u, fb).sum(axis=0)[:2]
    scale = max(float(np.linalg.norm(force)), 1.0) * 0.5 * model.d_pitch
    return float(np.linalg.norm(m)) > 1e-9 * scale


def static_ring(model: Model, force: np.ndarray, moment: np.ndarray, psi: np.ndarray,
                u_outer: np.ndarray) -> tuple[np.ndarray, np.ndarray | None]:
    """
    The inner ring's static translation (m) and tilt (rad about x and y, None: level).

    The tilt is solved (:func:`static_pose`) for several rows, an applied moment, or a single
    row that the level solution leaves with a tilting moment (:func:`tilting`); otherwise
    the ring stays level (:func:`static_displacement`). The start and the operating angles
    (:mod:`reb_ros.model.operating`) both take the ring from here.
    """
    if model.n_row > 1 or np.any(moment[:2]):
        return static_pose(model, force, moment, psi, u_outer)
    u = static_displacement(model, force, psi, u_outer)
    if tilting(model, force, u, psi, u_outer):
        return static_pose(model, force, moment, psi, u_outer)
    return u, None


def static_pose(model: Model, force: np.ndarray, moment: np.ndarray, psi: np.ndarray,
                u_outer: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """
    Inner-ring translation (m) and tilt (rad, about x and y) balancing ``force`` and ``moment``.

    The ball of each row pushes on the inner ring with -Q_j along the line through its two
    groove centres, so its moment about the ring centre is c_i,j x (-Q_j n_j) (Harris &
    Kotzalas, Advanced Concepts, ch. 1: five-DOF ring equilibrium; the moment about z is
    not resisted by frictionless contacts and is left out). Needed for multi-row bearings,
    whose rows carry a tilting moment as a couple, and for any applied moment.
    """
    force = np.asarray(force, dtype=float)
    moment = np.asarray(moment, dtype=float)
    if not (np.any(force) or np.any(moment[:2])):
        return np.zeros(3), np.zeros(2)
    r_arm = 0.5 * model.d_pitch
    f_scale = max(np.abs(force).max(), np.abs(moment[:2]).max() / r_arm, 1.0)
    s_u, s_t = 1e-5, 1e-5 / r_arm

    def residual(x):
        u, tilt = x[:3] * s_u, x[3:] * s_t
        q, unit, _, ci, _ = _ball_loads(model, u, psi, u_outer, tilt)
        fb = -q[:, None] * unit
        rel = ci - u
        res_f = force + fb.sum(axis=0)
        res_m = moment[:2] + np.cross(rel, fb).sum(axis=0)[:2]
        return np.concatenate([res_f, res_m / r_arm]) / f_scale

    fdir = force / max(np.linalg.norm(force), 1e-300)
    mdir = moment[:2] / max(np.linalg.norm(moment[:2]), 1e-300)
    for guess in (1.0, 3.0, 0.3, 10.0):
        sol = root(residual, np.concatenate([guess * fdir, guess * mdir]), xtol=1e-13)
        if np.all(np.isfinite(sol.x)) and np.max(np.abs(residual(sol.x))) < 1e-9:
            return sol.x[:3] * s_u, sol.x[3:] * s_t
    raise ModelError(f'The static load distribution for the force {force.tolist()} N and the '
                     f'moment {moment.tolist()} N m has no solution (the bearing cannot carry '
                     'it in this configuration).')


def initial_state(model: Model, force: np.ndarray, omega: float,
                  load_azimuth: float | None = None, static: bool = True,
                  moment: np.ndarray | None = None,
                  defects: Sequence[Defect] = ()) -> np.ndarray:
    """
    State vector at t = 0: the bearing's (:func:`_bearing_state`), then the housing body.

    The housing body (if any) starts at rest at its static offset
    (:func:`reb_ros.model.housing.static_offsets`), the outer ring at its own.
    """
    y = _bearing_state(model, force, omega, load_azimuth, static, moment, defects)
    if int(model.par[L.P_HOUSING]) == 0:
        return y
    total = np.asarray(force, dtype=float) + np.array(
        [0.0, -model.mass[L.B_IN] * model.par[L.P_G], 0.0])
    return with_housing(model, y, static_offsets(model, total)[1])


def _bearing_state(model: Model, force: np.ndarray, omega: float,
                   load_azimuth: float | None = None, static: bool = True,
                   moment: np.ndarray | None = None,
                   defects: Sequence[Defect] = ()) -> np.ndarray:
    """
    State vector of the bearing's bodies (all but the housing body) at t = 0.

    Ball 0 sits at azimuth ``load_azimuth``; by default on the line of action of the radial
    part of ``force`` (or -y), turned by part of the ball pitch where a ball would start on one
    of ``defects`` (:func:`reb_ros.model.start.start_azimuth`). Cage and balls get the no-slip
    kinematic velocities of the model's own geometry (paper eq. 13 with d_pitch from the
    raceways).
    ``moment`` (N m, 3) on the inner ring: with it, or with more than one row, the inner
    ring's tilt is solved too (:func:`static_pose`); the balls of every row sit at the same
    azimuths (ball k of each row at psi_k).
    """
    force = np.asarray(force, dtype=float)
    if load_azimuth is None:
        load_azimuth = start_azimuth(load_line_azimuth(force), model.z, model.n_row, defects)
    if model.flexible:
        return _flexible_start(model, force, omega, load_azimuth, static, moment)
    par = model.par
    z = model.z
    d = par[L.P_D]
    if model.roller is not None:
        from .roller import roller_initial_state
        return roller_initial_state(model, force, omega, load_azimuth, static)
    z_row = z // model.n_row
    psi = load_azimuth + 2.0 * math.pi * (np.arange(z) % z_row) / z_row
    total = force + np.array([0.0, -model.mass[L.B_IN] * par[L.P_G], 0.0])
    u_outer = static_offsets(model, total)[0]
    moment = np.zeros(3) if moment is None else np.asarray(moment, dtype=float)
    tilted = model.n_race == 2 and (model.n_row > 1 or np.any(moment[:2]))
    tilt = None
    if model.n_race == 2:
        if not static:
            u = np.zeros(3)
        else:
            u, tilt = static_ring(model, total, moment, psi, u_outer)
            tilted = tilt is not None
        q, unit, delta, ci, co = _ball_loads(model, u, psi, u_outer, tilt)
        # Split the approach between the two contacts so both carry the same load.
        d_out = np.where(delta > 0.0, (q / par[L.P_KO]) ** (2.0 / 3.0), 0.5 * delta)
        s = (par[L.P_RGO] - 0.5 * d) + d_out
        balls = co + s[:, None] * unit
    else:
        u = np.zeros(3)
        balls = arch_midpoints(model, u, psi, u_outer)

    y = np.zeros(L.NB * (3 + z))
    for b in range(3 + z):
        y[b * L.NB + L.S_Q] = 1.0
    oi = L.B_IN * L.NB
    y[oi + L.S_R:oi + L.S_R + 3] = u + u_outer
    if tilt is not None:
        y[oi + L.S_Q:oi + L.S_Q + 4] = _tilt_quaternion(tilt)
    y[oi + L.S_W + 2] = omega
    oo = L.B_OUT * L.NB
    y[oo + L.S_R:oo + L.S_R + 3] = u_outer
    gamma = d * math.cos(model.alpha0) / model.d_pitch
    omega_cage = 0.5 * omega * (1.0 - gamma)
    oc = L.B_CAGE * L.NB
    half = 0.5 * load_azimuth
    y[oc + L.S_Q] = math.cos(half)
    y[oc + L.S_Q + 3] = math.sin(half)
    y[oc + L.S_W + 2] = omega_cage
    if par[L.P_GUIDE] == L.B_OUT:
        y[oc + L.S_R:oc + L.S_R + 3] = u_outer
    # Ball spin: rolling on both races without slip about the axis normal to the contact
    # line, (-sin a e_rho + cos a e_z), plus the orbital rotation omega_cage e_z (for a = 0 an
    # axis parallel to z, for a thrust bearing a radial one).
    # A mirrored row (back-to-back, face-to-face pairs) has the mirrored axis.
    d_inner_contact = model.d_pitch - d * math.cos(model.alpha0)
    omega_roll = -(omega - omega_cage) * d_inner_contact / d
    signs = row_contact_signs(model) if model.n_row > 1 else np.ones(z)
    for j in range(z):
        alpha = model.alpha0 * (-1.0 if signs[j] < 0.0 else 1.0)
        ob = (L.B_BALL0 + j) * L.NB
        p = balls[j]
        y[ob + L.S_R:ob + L.S_R + 3] = p
        y[ob + L.S_V] = -omega_cage * p[1]
        y[ob + L.S_V + 1] = omega_cage * p[0]
        e_rho = p[:2] / math.hypot(p[0], p[1])
        y[ob + L.S_W] = -omega_roll * math.sin(alpha) * e_rho[0]
        y[ob + L.S_W + 1] = -omega_roll * math.sin(alpha) * e_rho[1]
        y[ob + L.S_W + 2] = omega_cage + omega_roll * math.cos(alpha)
    if static and (np.any(total) or np.any(moment[:2])):
        if model.n_race != 2:
            y = solve_arches(model, y, force, psi, u_outer)
        y = refine_static(model, y, force, moment if tilted else None)
        check_start(model, y, total)
    return y


def rigid_view(model: Model) -> Model:
    """
    Return the rigid-coupling model of a flexible multi-row model.

    One ring and cage body for all rows, each with the sum of the rows' masses and inertias
    (so exactly the rigid build).
    """
    fb = int(model.par[L.P_FLEX])
    par = model.par.copy()
    par[L.P_FLEX] = 0.0
    rt = par[int(par[L.P_RACE_BASE]):].reshape(-1, L.N_RT)      # a view into par
    for c in range(rt.shape[0]):
        ring = int(rt[c, L.RT_RING])
        if ring >= fb:
            rt[c, L.RT_RING] = (ring - fb) % 3
    nb = 3 + model.z
    mass, inertia = model.mass[:nb].copy(), model.inertia[:nb].copy()
    for kind in (L.B_OUT, L.B_IN, L.B_CAGE):
        bodies = [L.row_body(fb, r, kind) for r in range(model.n_row)]
        mass[kind] = model.mass[bodies].sum()
        inertia[kind] = model.inertia[bodies].sum(axis=0)
    hb = int(model.par[L.P_HOUSING])
    if hb > 0:                                   # the housing body stays, last
        par[L.P_HOUSING] = nb
        mass = np.append(mass, model.mass[hb])
        inertia = np.vstack([inertia, model.inertia[hb]])
    return model._replace(par=par, mass=mass, inertia=inertia, flexible=False)


def _flexible_start(model: Model, force, omega, load_azimuth, static, moment) -> np.ndarray:
    """
    Start flexible rows from the rigid-coupling static start.

    Each further row's ring and cage bodies are placed on row 0's (no coupling deflection).
    The coupling springs then take up their share in a short transient (measured in
    test/test_flexible_rows.py); the loads of the rows start at the rigid solution, which is
    the flexible one in the limit of stiff K.
    """
    rigid = rigid_view(model)
    y_r = _bearing_state(rigid, force, omega, load_azimuth, static, moment)
    nb = core_bodies(model)
    y = np.zeros(L.NB * nb)
    y[:y_r.size] = y_r
    fb = int(model.par[L.P_FLEX])
    for r in range(1, model.n_row):
        for kind in (L.B_OUT, L.B_IN, L.B_CAGE):
            b = L.row_body(fb, r, kind)
            y[b * L.NB:(b + 1) * L.NB] = y_r[kind * L.NB:(kind + 1) * L.NB]
    return y


def _tilt_quaternion(tilt: np.ndarray) -> np.ndarray:
    """Return the unit quaternion (w, x, y, z) of the rotation vector (tilt[0], tilt[1], 0)."""
    ang = math.hypot(tilt[0], tilt[1])
    if ang < 1e-300:
        return np.array([1.0, 0.0, 0.0, 0.0])
    s = math.sin(0.5 * ang) / ang
    return np.array([math.cos(0.5 * ang), s * tilt[0], s * tilt[1], 0.0])


def arch_seats(model: Model) -> tuple[float, float]:
    """
    Radii of the ball centre touching both arcs of the inner / outer gothic arch (m).

    The ball centre lies r - D_w / 2 from both curvature centres of a ring, which are L4 apart
    axially on the circle R_c: it sits in the radial plane at R_c -/+ sqrt((r - D_w/2)^2 -
    L4^2 / 4) (inner / outer).
    """
    par = model.par
    half_l4 = 0.5 * par[L.P_L4]
    r_b = 0.5 * par[L.P_D]
    seat_i = par[L.P_RCI] - math.sqrt((par[L.P_RGI] - r_b) ** 2 - half_l4 ** 2)
    seat_o = par[L.P_RCO] + math.sqrt((par[L.P_RGO] - r_b) ** 2 - half_l4 ** 2)
    return seat_i, seat_o


def arch_midpoints(model: Model, u: np.ndarray, psi: np.ndarray,
                   u_outer: np.ndarray) -> np.ndarray:
    """Ball centres (z, 3) half-way between the inner seat (moved by u) and the outer seat."""
    seat_i, seat_o = arch_seats(model)
    e = np.stack([np.cos(psi), np.sin(psi), np.zeros_like(psi)], axis=1)
    return 0.5 * ((seat_i * e + u + u_outer) + (seat_o * e + u_outer))


def _static_evaluator(model: Model, force: np.ndarray, moment: np.ndarray | None = None):
    """Return a frictionless, undamped right-hand side at rest with ``force`` on the ring."""
    from ..kernels.state import Commands, scratch
    from ..kernels.stepper import evaluate

    z = model.z
    par = model.par.copy()
    par[L.P_FRIC] = 0.0
    par[L.P_CEFAC] = 0.0
    par[L.P_PFAC] = 0.0
    par[L.P_DRAG] = 0.0
    par[L.P_MAXPEN] = np.inf
    # The bearing's bodies only: the outer ring stays where the state puts it.
    par[L.P_HOUSING] = 0.0
    nbody = 3 + z
    vimp = np.zeros((L.N_VI, L.n_contacts(z, model.n_race)))
    vimp[L.VI_V] = par[L.P_VIMP]
    work = scratch(nbody, vimp, np.zeros(L.n_diag(z, model.n_race)))
    arrays = model.arrays(par)
    mom = np.zeros(3) if moment is None else np.asarray(moment, dtype=float)
    ld_v = np.concatenate([np.asarray(force, dtype=float), mom]).reshape(1, 6)
    commands = Commands(np.zeros(1), np.zeros((1, 1)), np.zeros(1), ld_v)

    def run(s: np.ndarray, dy: np.ndarray) -> np.ndarray:
        evaluate(0.0, s, dy, arrays, commands, work)
        return work.diag

    return run


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product a (x) b of quaternions (w, x, y, z)."""
    return np.array([a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                     a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                     a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                     a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]])


def _at_rest(model: Model, y: np.ndarray) -> np.ndarray:
    base = y.copy()
    for b in range(3 + model.z):                 # a static evaluation: no velocities
        base[b * L.NB + L.S_V:b * L.NB + L.S_V + 6] = 0.0
    return base


def solve_arches(model: Model, y: np.ndarray, force: np.ndarray, psi: np.ndarray,
                 u_outer: np.ndarray) -> np.ndarray:
    """
    Solve the static start of a four-point bearing with the kernel's own contacts.

    A ball in two gothic arches has up to four contacts, which of them close depends on the
    load (pure radial: all four, axial: one diagonal pair), so there is no single series
    spring per ball as in eq. 2. Solved here instead: the inner-ring translation and the
    radial and axial position of every ball (relative to the point half-way between its two
    seats) such that the frictionless right-hand side gives zero force on them. A weak spring
    (1 N/mm) holds the balls that no contact reaches; :func:`refine_static` then removes it
    from the loaded balls.
    """
    z = model.z
    run = _static_evaluator(model, force)
    base = _at_rest(model, y)
    dy = np.zeros_like(base)
    oi = L.B_IN * L.NB
    radial = np.stack([np.cos(psi), np.sin(psi)], axis=1)
    scale = 1e-6
    f_scale = max(float(np.linalg.norm(force)), 1.0)
    k_hold = 1e3

    def state(x: np.ndarray) -> np.ndarray:
        s = base.copy()
        u = x[:3] * scale
        mids = arch_midpoints(model, u, psi, u_outer)
        s[oi:oi + 3] = u + u_outer
        for j in range(z):
            ob = (L.B_BALL0 + j) * L.NB
            s[ob:ob + 2] = mids[j, :2] + radial[j] * x[3 + 2 * j] * scale
            s[ob + 2] = mids[j, 2] + x[4 + 2 * j] * scale
        return s

    def residual(x: np.ndarray) -> np.ndarray:
        run(state(x), dy)
        r = np.empty(3 + 2 * z)
        r[:3] = model.mass[L.B_IN] * dy[oi + L.S_V:oi + L.S_V + 3]
        for j in range(z):
            ob = (L.B_BALL0 + j) * L.NB
            m_b = model.mass[L.B_BALL0 + j]
            r[3 + 2 * j] = m_b * float(np.dot(dy[ob + L.S_V:ob + L.S_V + 2], radial[j])) \
                - k_hold * x[3 + 2 * j] * scale
            r[4 + 2 * j] = m_b * dy[ob + L.S_V + 2] - k_hold * x[4 + 2 * j] * scale
        return r / f_scale

    fdir = np.asarray(force, dtype=float) / f_scale
    # Guesses (um) beyond the internal play (tens of um), where contacts close.
    best, best_res = None, np.inf
    for guess in (30.0, 100.0, 10.0, 300.0):
        x0 = np.zeros(3 + 2 * z)
        x0[:3] = guess * fdir
        sol = root(residual, x0, xtol=1e-12)
        res = np.max(np.abs(residual(sol.x))) if np.all(np.isfinite(sol.x)) else np.inf
        if res < best_res:
            best, best_res = sol.x, res
        if res < 1e-9:
            break
    # The solve may stall a little short on the kinks of the contact law (contacts opening):
    # 1e-5 of the load is kept, refine_static then polishes the loaded balls.
    if best_res < 1e-5:
        out = state(best)
        for b in range(3 + z):                   # restore the kinematic velocities
            o = b * L.NB + L.S_V
            out[o:o + 6] = y[o:o + 6]
        return out
    raise ModelError(f'The static load distribution of the four-point bearing for the force '
                     f'{np.asarray(force).tolist()} N has no solution (the bearing cannot carry '
                     'it, or the solver found none).')


def refine_static(model: Model, y: np.ndarray, force: np.ndarray,
                  moment: np.ndarray | None = None) -> np.ndarray:
    """
    Refine the static start with the kernel's own contact geometry.

    The centre-line solution above takes the inner groove centre at the ball's azimuth about
    the bearing axis; the kernel (eq. 3) takes it in the ball's radial plane of the displaced
    ring, which changes the off-axis loads by a few per cent. Here the inner-ring translation
    and the radial and axial position of every loaded ball are solved so that the frictionless
    right-hand side gives zero force on them (tangential ball forces are left to the cage).
    With ``moment`` (multi-row bearings, applied moments, a tilting single row) the inner
    ring's tilt about x and y is solved too, so that the moment on it vanishes.

    The balls solved for are those loaded on both races at the centre-line start; where the
    refined ring then presses a further ball on either race (a tilted ring: the SKF 7205 at
    2000 N radial and 300 N axial touches two more on the inner race, each pushed into its
    pocket with about 1.7 kN), the solve is repeated with those balls too, up to
    :data:`REFINE_PASSES` times.
    """
    run = _static_evaluator(model, force, moment)
    solved: list[int] = []
    out = y
    for _ in range(REFINE_PASSES):
        touching = _loaded_balls(model, run, out, both=not solved)
        todo = sorted(set(solved) | set(touching))
        if todo == solved:
            break
        refined = _refine(model, run, out, force, moment, todo,
                          REFINE_TOL if not solved else REFINE_TOL_ADDED)
        if refined is None:
            break                                # keep the last start that solved
        out, solved = refined, todo
    return out


#: At most this many solves of :func:`refine_static` (each adding the balls it left touching).
REFINE_PASSES = 4
#: The largest residual force (relative to the load) a solve of :func:`refine_static` may
#: leave: the first pass; the passes that add balls, where a ball that only just touches a
#: race stalls the solve on its flat Hertz law (SKF 7205, 2000 N radial, 300 N axial: 5.7e-6, a
#: force of 0.011 N on a 2.0 g ball, against the 1.7 kN of the unsolved start).
REFINE_TOL = 1e-6
REFINE_TOL_ADDED = 1e-4


def _loaded_balls(model: Model, run, y: np.ndarray, both: bool) -> list[int]:
    """The balls loaded at y at rest: on both races (``both``) or on either."""
    z = model.z
    base = _at_rest(model, y)
    diag = run(base.copy(), np.zeros_like(base))
    # Race loads (n_race, z): the inner races are the first half of the rows.
    nc = L.n_contacts(z, model.n_race)
    half = model.n_race // 2
    q = diag[2 * nc:2 * nc + model.n_race * z].reshape(model.n_race, z)
    if both:
        return [j for j in range(z) if q[:half, j].max() > 0.0 and q[half:, j].max() > 0.0]
    return [j for j in range(z) if q[:, j].max() > 0.0]


def _refine(model: Model, run, y: np.ndarray, force: np.ndarray, moment: np.ndarray | None,
            loaded: list[int], tol: float) -> np.ndarray | None:
    """One solve of :func:`refine_static` for the balls ``loaded`` (None if it fails)."""
    if not loaded:
        return None
    z = model.z
    nbody = 3 + z
    base = _at_rest(model, y)
    dy = np.zeros_like(base)
    radial = []
    for j in loaded:
        p = base[(L.B_BALL0 + j) * L.NB:(L.B_BALL0 + j) * L.NB + 2]
        radial.append(p / np.linalg.norm(p))
    scale = 1e-6
    f_scale = max(float(np.linalg.norm(force)), 1.0)
    oi = L.B_IN * L.NB
    n_x = 3 + 2 * len(loaded)
    r_arm = 0.5 * model.d_pitch
    if moment is not None:
        f_scale = max(f_scale, float(np.linalg.norm(moment[:2])) / r_arm)
        q0 = base[oi + L.S_Q:oi + L.S_Q + 4].copy()

    def state(x):
        s = base.copy()
        s[oi:oi + 3] += x[:3] * scale
        for k, j in enumerate(loaded):
            ob = (L.B_BALL0 + j) * L.NB
            s[ob:ob + 2] += radial[k] * x[3 + 2 * k] * scale
            s[ob + 2] += x[4 + 2 * k] * scale
        if moment is not None:
            s[oi + L.S_Q:oi + L.S_Q + 4] = _quat_mul(
                _tilt_quaternion(x[n_x:] * scale / r_arm), q0)
        return s

    def residual(x):
        run(state(x), dy)
        r = [model.mass[L.B_IN] * dy[oi + L.S_V + k] for k in range(3)]
        for k, j in enumerate(loaded):
            ob = (L.B_BALL0 + j) * L.NB
            m_b = model.mass[L.B_BALL0 + j]
            r.append(m_b * float(np.dot(dy[ob + L.S_V:ob + L.S_V + 2], radial[k])))
            r.append(m_b * dy[ob + L.S_V + 2])
        if moment is not None:
            # At rest the body-frame moment is I dw/dt; the tilt is small, so body x, y are
            # the bearing x, y to first order (the moment vanishes at the solution anyway).
            r.append(model.inertia[L.B_IN, 0] * dy[oi + L.S_W] / r_arm)
            r.append(model.inertia[L.B_IN, 1] * dy[oi + L.S_W + 1] / r_arm)
        return np.asarray(r) / f_scale

    x = np.zeros(n_x + (2 if moment is not None else 0))
    for _ in range(3):               # restarted where a contact opening stalled the solve
        sol = root(residual, x, xtol=1e-12)
        if not np.all(np.isfinite(sol.x)):
            return None
        x = sol.x
        if np.max(np.abs(residual(x))) <= tol:
            break
    else:
        return None
    out = state(x)
    for b in range(nbody):                       # restore the kinematic velocities
        out[b * L.NB + L.S_V:b * L.NB + L.S_V + 6] = y[b * L.NB + L.S_V:b * L.NB + L.S_V + 6]
    return out
