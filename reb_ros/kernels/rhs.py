"""
Right-hand side of the multi-body bearing model: pure functions on arrays, no allocation.

Bodies (outer ring, inner ring, cage, z balls) are rigid with 6 DOF, state per body
[r, q, v, omega_body] (see :mod:`layout`). Newton-Euler equations in the body frame (Euler's
equations for principal inertias), quaternion kinematics q_dot = q (x) (0, omega) / 2.

Contacts (paper section 2.1):

* ball-race: Hertz point contact, deflection from the distance between the ball centre and the
  groove curvature centre (eq. 3), series stiffness of eq. 2 is not used in the dynamics (each
  race contact is its own spring; eq. 2 is used by the static start), hysteretic damping of
  eq. 1 with a floor on the impact velocity, local damage by eq. 10;
* traction, eq. 4-5: mu = tau_e / p sinh^-1(eta_0 exp(alpha p) du / (h_c tau_e)) with the
  Hamrock-Dowson central film thickness h_c, applied at the contact point (so rolling and
  drilling moments follow), plus a drilling (spin) moment 3 mu Q a E(m) / 8 (Harris &
  Kotzalas, Advanced Concepts, eq. 7.13 for the spinning friction of an elliptical contact);
* ball-pocket: Hertz contact of the ball with the cylindrical pocket wall, lubricated friction;
* cage-ring: the gap spring of eq. 7-8 between the centres;
* housing: rigid, or eq. 9 with a 6x6 stiffness and damping on the outer ring;
* flexible row coupling (paper 3.3, Fig. 5): each row's rings and cage are bodies of their
  own, neighbouring rows' bodies joined by 6x6 springs K_o, K_i, K_g and dampers
  (:func:`row_spring`); ball bearings only.
"""

import math

from ._jit import jit
from .damage import ball_damage, ring_damage_row
from .layout import (
    B_BALL0,
    B_CAGE,
    B_IN,
    B_OUT,
    N_CPL,
    N_RT,
    NB,
    P_ALPHA,
    P_CA,
    P_CEFAC,
    P_CGD,
    P_CPL_BASE,
    P_CR,
    P_D,
    P_DEFER,
    P_DRIVE,
    P_ETA0,
    P_FLEX,
    P_FRIC,
    P_G,
    P_GUIDE,
    P_INFREE,
    P_KA,
    P_KP,
    P_KR,
    P_MUC,
    P_MUMAX,
    P_NDMG,
    P_NRACE,
    P_NROW,
    P_OFIX,
    P_PCLR,
    P_PFAC,
    P_PKT_BASE,
    P_RACE_BASE,
    P_ROLLER,
    P_ROW_BASE,
    P_TAUE,
    P_UFLOOR,
    P_VIMP,
    P_VSLIP,
    P_VSLIPI,
    P_Z,
    P_ZHOLD,
    P_ZROW,
    RT_A,
    RT_APHI,
    RT_APLO,
    RT_EE,
    RT_HC,
    RT_K,
    RT_KE,
    RT_PM,
    RT_RC,
    RT_RE,
    RT_RG,
    RT_RING,
    RT_SITE,
    RT_WHI,
    RT_WLO,
    RT_ZC,
    S_Q,
    S_R,
    S_V,
    S_W,
    TC_A,
    TC_BODY,
    TC_C,
    TC_CN,
    TC_EL,
    TC_KS,
    TC_MUA,
    TC_N,
    TC_Q,
    TC_QP,
    TC_U,
    TC_UN,
    TC_UP,
    TC_VR,
    TC_WN,
)
from .roller import roller_contacts


@jit
def quat_to_rot(y, o, rot, b):
    """Write the rotation matrix (body to bearing frame) of the unit quaternion y[o:o+4]."""
    w, x, yy, z = y[o], y[o + 1], y[o + 2], y[o + 3]
    s = 1.0 / (w * w + x * x + yy * yy + z * z)
    rot[b, 0, 0] = 1.0 - 2.0 * s * (yy * yy + z * z)
    rot[b, 0, 1] = 2.0 * s * (x * yy - z * w)
    rot[b, 0, 2] = 2.0 * s * (x * z + yy * w)
    rot[b, 1, 0] = 2.0 * s * (x * yy + z * w)
    rot[b, 1, 1] = 1.0 - 2.0 * s * (x * x + z * z)
    rot[b, 1, 2] = 2.0 * s * (yy * z - x * w)
    rot[b, 2, 0] = 2.0 * s * (x * z - yy * w)
    rot[b, 2, 1] = 2.0 * s * (yy * z + x * w)
    rot[b, 2, 2] = 1.0 - 2.0 * s * (x * x + yy * yy)


@jit
def interp_pl(t, ts, vs, col):
    """Piecewise-linear profile value and slope at t (held constant outside the table)."""
    n = ts.shape[0]
    if n == 1 or t <= ts[0]:
        return vs[0, col], 0.0
    if t >= ts[n - 1]:
        return vs[n - 1, col], 0.0
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if ts[mid] <= t:
            lo = mid
        else:
            hi = mid
    dt = ts[hi] - ts[lo]
    slope = (vs[hi, col] - vs[lo, col]) / dt
    return vs[lo, col] + slope * (t - ts[lo]), slope


@jit
def eyring_parameters(p_mean, h_c, par, floor):
    """
    Return (mu_a, v_ref) of eq. 5: mu = mu_a sinh^-1(du / v_ref).

    mu_a = tau_e / p capped at ``P_MUMAX``; v_ref = h_c tau_e / (eta_0 exp(alpha p)) floored at
    ``floor`` (the physical value, ~1e-8 m/s or less, is far stiffer than any explicit step
    can follow, NOTES-NUMERICS: RK4 takes ``P_VSLIP``; the imex stepper, which solves the
    traction implicitly, ``P_VSLIPI``).
    """
    mu_a = min(par[P_TAUE] / p_mean, par[P_MUMAX])
    eta = par[P_ETA0] * math.exp(min(par[P_ALPHA] * p_mean, 60.0))
    return mu_a, max(h_c * par[P_TAUE] / eta, floor)


@jit
def traction_coefficient(slip, q, p_mean, h_c, par):
    """Eyring traction of eq. 5 per unit slip: returns mu / slip (s/m) for slip >= 0."""
    mu_a, v_ref = eyring_parameters(p_mean, h_c, par, par[P_VSLIP])
    x = slip / v_ref
    if x < 1e-6:
        return mu_a / v_ref
    return mu_a * math.asinh(x) / slip


@jit
def body_count(par):
    """Return the number of bodies: 3 + z, plus three per extra row with flexible coupling."""
    fb = int(par[P_FLEX])
    if fb == 0:
        return 3 + int(par[P_Z])
    return fb + 3 * (int(par[P_NROW]) - 1)


@jit
def quat_relative(y, oa, ob):
    """Return conj(q_a) (x) q_b (w, x, y, z) of the bodies whose states start at oa and ob."""
    aw, ax, ay, az = y[oa + S_Q], -y[oa + S_Q + 1], -y[oa + S_Q + 2], -y[oa + S_Q + 3]
    bw, bx, by, bz = y[ob + S_Q], y[ob + S_Q + 1], y[ob + S_Q + 2], y[ob + S_Q + 3]
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


@jit
def rotation_vector(qw, qx, qy, qz):
    """Return the rotation vector (rad) of a unit quaternion, taken the shorter way round."""
    if qw < 0.0:
        qw, qx, qy, qz = -qw, -qx, -qy, -qz
    sv = math.sqrt(qx * qx + qy * qy + qz * qz)
    fac = 2.0 * math.atan2(sv, qw) / sv if sv > 1e-12 else 2.0
    return fac * qx, fac * qy, fac * qz


@jit
def row_spring(y, par, rot, wg, frc, mom, a, b, kb):
    """
    6x6 spring and damper between body a (row r - 1) and body b (row r), paper Fig. 5.

    In the body frame of a: u = (R_a^T (r_b - r_a), theta) with theta the rotation vector of
    q_a^-1 (x) q_b (the relative rotation), its rate (R_a^T (v_b - v_a), R_a^T (w_b - w_a));
    (F, M) = -K u - C u_dot (K at par[kb], C at par[kb + 36], row-major) acts on b, -(F, M)
    on a, plus the couple -(r_b - r_a) x F on a (the two forces act at the two centres), so
    the pair carries no net force or moment about any point.
    """
    oa, ob = a * NB, b * NB
    dx = y[ob + S_R] - y[oa + S_R]
    dyy = y[ob + S_R + 1] - y[oa + S_R + 1]
    dz = y[ob + S_R + 2] - y[oa + S_R + 2]
    dvx = y[ob + S_V] - y[oa + S_V]
    dvy = y[ob + S_V + 1] - y[oa + S_V + 1]
    dvz = y[ob + S_V + 2] - y[oa + S_V + 2]
    dwx, dwy, dwz = wg[b, 0] - wg[a, 0], wg[b, 1] - wg[a, 1], wg[b, 2] - wg[a, 2]
    qw, qx, qy, qz = quat_relative(y, oa, ob)
    tx, ty, tz = rotation_vector(qw, qx, qy, qz)
    u6 = (rot[a, 0, 0] * dx + rot[a, 1, 0] * dyy + rot[a, 2, 0] * dz,
          rot[a, 0, 1] * dx + rot[a, 1, 1] * dyy + rot[a, 2, 1] * dz,
          rot[a, 0, 2] * dx + rot[a, 1, 2] * dyy + rot[a, 2, 2] * dz,
          tx, ty, tz)
    v6 = (rot[a, 0, 0] * dvx + rot[a, 1, 0] * dvy + rot[a, 2, 0] * dvz,
          rot[a, 0, 1] * dvx + rot[a, 1, 1] * dvy + rot[a, 2, 1] * dvz,
          rot[a, 0, 2] * dvx + rot[a, 1, 2] * dvy + rot[a, 2, 2] * dvz,
          rot[a, 0, 0] * dwx + rot[a, 1, 0] * dwy + rot[a, 2, 0] * dwz,
          rot[a, 0, 1] * dwx + rot[a, 1, 1] * dwy + rot[a, 2, 1] * dwz,
          rot[a, 0, 2] * dwx + rot[a, 1, 2] * dwy + rot[a, 2, 2] * dwz)
    fl0 = fl1 = fl2 = fl3 = fl4 = fl5 = 0.0
    for r6 in range(6):
        acc = 0.0
        for c6 in range(6):
            acc -= par[kb + 6 * r6 + c6] * u6[c6] + par[kb + 36 + 6 * r6 + c6] * v6[c6]
        if r6 == 0:
            fl0 = acc
        elif r6 == 1:
            fl1 = acc
        elif r6 == 2:
            fl2 = acc
        elif r6 == 3:
            fl3 = acc
        elif r6 == 4:
            fl4 = acc
        else:
            fl5 = acc
    fx = rot[a, 0, 0] * fl0 + rot[a, 0, 1] * fl1 + rot[a, 0, 2] * fl2
    fy = rot[a, 1, 0] * fl0 + rot[a, 1, 1] * fl1 + rot[a, 1, 2] * fl2
    fz = rot[a, 2, 0] * fl0 + rot[a, 2, 1] * fl1 + rot[a, 2, 2] * fl2
    mx = rot[a, 0, 0] * fl3 + rot[a, 0, 1] * fl4 + rot[a, 0, 2] * fl5
    my = rot[a, 1, 0] * fl3 + rot[a, 1, 1] * fl4 + rot[a, 1, 2] * fl5
    mz = rot[a, 2, 0] * fl3 + rot[a, 2, 1] * fl4 + rot[a, 2, 2] * fl5
    frc[b, 0] += fx
    frc[b, 1] += fy
    frc[b, 2] += fz
    mom[b, 0] += mx
    mom[b, 1] += my
    mom[b, 2] += mz
    frc[a, 0] -= fx
    frc[a, 1] -= fy
    frc[a, 2] -= fz
    mom[a, 0] -= mx + (dyy * fz - dz * fy)
    mom[a, 1] -= my + (dz * fx - dx * fz)
    mom[a, 2] -= mz + (dx * fy - dyy * fx)


@jit
def ehl_contact(q, u_roll, rt, par):
    """
    Return (h_c, p_mean, a) of race contact row rt under the load q (N) at rolling speed u_roll.

    Hamrock-Dowson h_c = RT_HC U^0.67 Q^-0.067, p = RT_PM Q^(1/3), a = RT_A Q^(1/3) (the
    constants from the spec, model/build.py); the explicit branch and the imex table share it.
    """
    q13 = q ** (1.0 / 3.0)
    return (par[rt + RT_HC] * u_roll ** 0.67 * q ** -0.067, par[rt + RT_PM] * q13,
            par[rt + RT_A] * q13)


@jit
def _surface_speeds(vbx, vby, vbz, cbx, cby, cbz, crx, cry, crz, nx, ny, nz, wg, bj, ring, y,
                    orr, u_floor):
    """
    Ball and ring surface velocities at a race contact point and the rolling speed.

    cb, cr: the contact point from the ball and the ring centre. The rolling speed is the mean
    surface speed relative to the contact point, which moves with the ball centre (U of eq.
    5), floored at ``u_floor``. Returns (ub (3), ur (3), u_roll).
    """
    wbx, wby, wbz = wg[bj, 0], wg[bj, 1], wg[bj, 2]
    ubx = vbx + wby * cbz - wbz * cby
    uby = vby + wbz * cbx - wbx * cbz
    ubz = vbz + wbx * cby - wby * cbx
    wrx, wry, wrz = wg[ring, 0], wg[ring, 1], wg[ring, 2]
    urx = y[orr + S_V] + wry * crz - wrz * cry
    ury = y[orr + S_V + 1] + wrz * crx - wrx * crz
    urz = y[orr + S_V + 2] + wrx * cry - wry * crx
    ax_ = 0.5 * (ubx + urx) - vbx
    ay_ = 0.5 * (uby + ury) - vby
    az_ = 0.5 * (ubz + urz) - vbz
    an = ax_ * nx + ay_ * ny + az_ * nz
    ax_, ay_, az_ = ax_ - an * nx, ay_ - an * ny, az_ - an * nz
    u_roll = max(math.sqrt(ax_ * ax_ + ay_ * ay_ + az_ * az_), u_floor)
    return ubx, uby, ubz, urx, ury, urz, u_roll


@jit
def _defer_traction(tc, j, race, rt, q, nx, ny, nz, r_ball, vbx, vby, vbz, wg, bj, ring, y,
                    orr, dxg, dyg, dzg, par):
    """
    Write the eq. 5 traction data of a race contact to the traction table (imex stepper).

    The same film, pressure and ellipse as the explicit branch of :func:`rhs`.
    """
    cbx, cby, cbz = r_ball * nx, r_ball * ny, r_ball * nz
    crx, cry, crz = dxg + cbx, dyg + cby, dzg + cbz
    _, _, _, urx, ury, urz, u_roll = _surface_speeds(
        vbx, vby, vbz, cbx, cby, cbz, crx, cry, crz, nx, ny, nz, wg, bj, ring, y, orr,
        par[P_UFLOOR])
    tc[j, race, TC_Q] = q
    tc[j, race, TC_U] = urx
    tc[j, race, TC_U + 1] = ury
    tc[j, race, TC_U + 2] = urz
    tc[j, race, TC_WN] = wg[ring, 0] * nx + wg[ring, 1] * ny + wg[ring, 2] * nz
    # Film, pressure and ellipse change little from step to step: they are recomputed only
    # when the load has moved 0.1 % or the rolling speed 1 % since (mu_a and a then err by
    # 0.03 % at most, v_ref by 1.3 % where it is above its floor).
    qp, up = tc[j, race, TC_QP], tc[j, race, TC_UP]
    if abs(q - qp) <= 1e-3 * qp and abs(u_roll - up) <= 1e-2 * up:
        return
    h_c, p_mean, a_semi = ehl_contact(q, u_roll, rt, par)
    mu_a, v_ref = eyring_parameters(p_mean, h_c, par, par[P_VSLIPI])
    tc[j, race, TC_MUA] = mu_a
    tc[j, race, TC_VR] = v_ref
    tc[j, race, TC_KS] = 0.375 * a_semi * par[rt + RT_EE]
    tc[j, race, TC_A] = a_semi
    tc[j, race, TC_QP] = q
    tc[j, race, TC_UP] = u_roll


@jit
def rhs(t, y, dy, par, mass, inertia, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v, vimp, diag,
        rot, frc, mom, wg, tc):
    """
    Time derivative dy of the state y at time t; fills ``diag`` with contact data.

    Parameters
    ----------
    t : float (s). y, dy : (13 nbody,) state and derivative, nbody = 3 + z (+ 3 per row
    after the first with flexible coupling, see layout.P_FLEX).
    par : (N_PAR,) scalars, see layout. mass : (nbody,) kg. inertia : (nbody, 3) principal
    moments in the body frame (kg m^2). kh, ch : (6, 6) housing stiffness and damping.
    dmg : (ndmg, N_DM) defect table. sp_t, sp_v : speed profile (s, rad/s as (m, 1)).
    ld_t, ld_v : load profile (s; (k, 6) force N and moment N m on the inner ring).
    par also holds the race table (layout.RT_*, n_race rows per bearing row from
    par[P_RACE_BASE]) and the row table (pocket axial positions from par[P_ROW_BASE]). Ball j
    belongs to row j // z_row (paper 3.3, rigid coupling: all rows share the ring and cage
    bodies, each row's grooves and pockets at its own axial position).
    vimp : (2, (n_race + 1) z) impact velocity and open flag per contact: race c of ball j at
    c z + j, pockets at n_race z + j.
    diag : (3 (n_race + 1) z + 1,) out: deflections, deflection rates, loads of all contacts
    (same order), then the drive torque.
    rot, frc, mom, wg : (nbody, 3, 3), (nbody, 3), (nbody, 3), (nbody, 3) work arrays.
    tc : (z, n_race, N_TC) traction table, written only when par[P_DEFER] is set (the
    ball-race traction is then left to the imex stepper's implicit solve); any shape
    otherwise.

    Returns
    -------
    int : 0.
    """
    z = int(par[P_Z])
    nbody = body_count(par)
    fb = int(par[P_FLEX])
    n_row = int(par[P_NROW])
    d_ball = par[P_D]
    r_ball = 0.5 * d_ball
    ndmg = int(par[P_NDMG])
    fric = par[P_FRIC]
    defer = par[P_DEFER] > 0.5 and fric > 0.5
    for b in range(nbody):
        quat_to_rot(y, b * NB + S_Q, rot, b)
        for k in range(3):
            frc[b, k] = 0.0
            mom[b, k] = 0.0
        frc[b, 1] -= mass[b] * par[P_G]

    omega_in, domega_in = interp_pl(t, sp_t, sp_v, 0)
    oi = B_IN * NB
    if par[P_DRIVE] > 0.5:
        y[oi + S_W + 2] = omega_in
        if fb > 0:                       # one shaft: every row's inner ring
            for r in range(1, n_row):
                y[(fb + 3 * (r - 1) + B_IN) * NB + S_W + 2] = omega_in

    # Global angular velocities.
    for b in range(nbody):
        o = b * NB + S_W
        for k in range(3):
            wg[b, k] = rot[b, k, 0] * y[o] + rot[b, k, 1] * y[o + 1] + rot[b, k, 2] * y[o + 2]

    # External load on the inner ring.
    for k in range(3):
        fv, _ = interp_pl(t, ld_t, ld_v, k)
        frc[B_IN, k] += fv
        mv, _ = interp_pl(t, ld_t, ld_v, 3 + k)
        mom[B_IN, k] += mv

    # Rolling elements: rollers (roller.py: laminae, flanges, prism pockets) or balls.
    zb = z
    if par[P_ROLLER] > 0.5:
        roller_contacts(y, par, dmg, vimp, diag, rot, wg, frc, mom, B_IN, B_OUT)
        zb = 0

    # ---------------------------------------------------------------- ball-race contacts
    n_race = int(par[P_NRACE])
    rt0 = int(par[P_RACE_BASE])
    z_row = int(par[P_ZROW])
    nc = (n_race + 1) * z
    # Row of ball j (j // z_row) by counting: a division per ball costs ~3 % of the step.
    row, k_row = 0, -1
    for j in range(zb):
        k_row += 1
        if k_row == z_row:
            k_row = 0
            row += 1
        bj = B_BALL0 + j
        ob = bj * NB
        rtr = rt0 + row * n_race * N_RT
        px, py, pz = y[ob + S_R], y[ob + S_R + 1], y[ob + S_R + 2]
        vbx, vby, vbz = y[ob + S_V], y[ob + S_V + 1], y[ob + S_V + 2]
        for race in range(n_race):
            rt = rtr + race * N_RT
            ring = int(par[rt + RT_RING])
            orr = ring * NB
            r_c, r_g, z_c, k_n = par[rt + RT_RC], par[rt + RT_RG], par[rt + RT_ZC], par[rt + RT_K]
            dxg = px - y[orr + S_R]
            dyg = py - y[orr + S_R + 1]
            dzg = pz - y[orr + S_R + 2]
            # Ball centre in the ring frame.
            lx = rot[ring, 0, 0] * dxg + rot[ring, 1, 0] * dyg + rot[ring, 2, 0] * dzg
            ly = rot[ring, 0, 1] * dxg + rot[ring, 1, 1] * dyg + rot[ring, 2, 1] * dzg
            lz = rot[ring, 0, 2] * dxg + rot[ring, 1, 2] * dyg + rot[ring, 2, 2] * dzg
            rho = math.sqrt(lx * lx + ly * ly)
            erx, ery = lx / rho, ly / rho
            d_rho = rho - r_c
            d_z = lz - z_c
            r_psi = math.sqrt(d_rho * d_rho + d_z * d_z)
            delta = r_psi + r_ball - r_g                       # eq. 3
            nlx, nly, nlz = d_rho * erx / r_psi, d_rho * ery / r_psi, d_z / r_psi
            # Contact window (paper 3.2, Table 3): outside [lo, hi] the groove is cut away and
            # the ball meets the shoulder edge at the window limit, rounded to a torus of
            # radius r_e tangent to the groove there (its centre r_g + r_e from the groove
            # centre), so the deflection is continuous across the limit. A limit that is a
            # gothic-arch apex (four-point bearings) has no edge: beyond it this arc's surface
            # lies inside the other arc's groove, so there is no contact (the other arc
            # carries the ball). The window is stored as sines: sin(beta) = nlz.
            ic = race * z + j
            if defer:
                tc[j, race, TC_Q] = 0.0
                tc[j, race, TC_EL] = 0.0
            w_lo, w_hi = par[rt + RT_WLO], par[rt + RT_WHI]
            open_ = False
            if nlz < w_lo or nlz > w_hi:
                low = nlz < w_lo
                if par[rt + (RT_APLO if low else RT_APHI)] > 0.5:
                    open_ = True
                else:
                    s_lim = w_lo if low else w_hi
                    c_lim = math.sqrt(max(0.0, 1.0 - s_lim * s_lim))
                    s_rho = 1.0 if d_rho >= 0.0 else -1.0
                    r_e = par[rt + RT_RE]
                    e_rho = rho - (r_c + (r_g + r_e) * c_lim * s_rho)
                    e_z = lz - (z_c + (r_g + r_e) * s_lim)
                    dist_e = math.sqrt(e_rho * e_rho + e_z * e_z)
                    k_n = par[rt + RT_KE]
                    delta = r_ball + r_e - dist_e
                    nlx, nly, nlz = -e_rho * erx / dist_e, -e_rho * ery / dist_e, -e_z / dist_e
            if open_:
                # Recorded as a gap of one ball radius: the contact is open (eq. 1 re-latches
                # the impact velocity when it closes again).
                diag[ic] = -r_ball
                diag[nc + ic] = 0.0
                diag[2 * nc + ic] = 0.0
                continue
            nx = rot[ring, 0, 0] * nlx + rot[ring, 0, 1] * nly + rot[ring, 0, 2] * nlz
            ny = rot[ring, 1, 0] * nlx + rot[ring, 1, 1] * nly + rot[ring, 1, 2] * nlz
            nz = rot[ring, 2, 0] * nlx + rot[ring, 2, 1] * nly + rot[ring, 2, 2] * nlz
            if ndmg > 0:
                site = int(par[rt + RT_SITE])
                h = ring_damage_row(dmg, ndmg, site, row, math.atan2(ly, lx))
                # Ball defect at the contact direction n, in the ball frame.
                ux = rot[bj, 0, 0] * nx + rot[bj, 1, 0] * ny + rot[bj, 2, 0] * nz
                uy = rot[bj, 0, 1] * nx + rot[bj, 1, 1] * ny + rot[bj, 2, 1] * nz
                uz = rot[bj, 0, 2] * nx + rot[bj, 1, 2] * ny + rot[bj, 2, 2] * nz
                h += ball_damage(dmg, ndmg, j, ux, uy, uz)
                delta -= h                                      # eq. 10
            # Contact point (on the ball surface) relative to the ball and ring centres.
            cbx, cby, cbz = r_ball * nx, r_ball * ny, r_ball * nz
            crx, cry, crz = dxg + cbx, dyg + cby, dzg + cbz
            # Velocity of the groove-centre material point: rate of r_psi along n.
            gx = rot[ring, 0, 0] * r_c * erx + rot[ring, 0, 1] * r_c * ery + rot[ring, 0, 2] * z_c
            gy = rot[ring, 1, 0] * r_c * erx + rot[ring, 1, 1] * r_c * ery + rot[ring, 1, 2] * z_c
            gz = rot[ring, 2, 0] * r_c * erx + rot[ring, 2, 1] * r_c * ery + rot[ring, 2, 2] * z_c
            vgx = y[orr + S_V] + wg[ring, 1] * gz - wg[ring, 2] * gy
            vgy = y[orr + S_V + 1] + wg[ring, 2] * gx - wg[ring, 0] * gz
            vgz = y[orr + S_V + 2] + wg[ring, 0] * gy - wg[ring, 1] * gx
            ddelta = (vbx - vgx) * nx + (vby - vgy) * ny + (vbz - vgz) * nz
            diag[ic] = delta
            diag[nc + ic] = ddelta
            if delta > 0.0:
                elastic = k_n * delta * math.sqrt(delta)
                q = elastic * (1.0 + par[P_CEFAC] * ddelta / max(vimp[0, ic], par[P_VIMP]))
                if q < 0.0:
                    q = 0.0
            else:
                q = 0.0
            diag[2 * nc + ic] = q
            if defer:
                # The imex stepper applies this contact: the normal force (elastic part at
                # these positions, eq. 1 damping at the new velocity) and the traction.
                if delta > 0.0:
                    tc[j, race, TC_EL] = elastic
                    tc[j, race, TC_CN] = elastic * par[P_CEFAC] / max(vimp[0, ic], par[P_VIMP])
                    tc[j, race, TC_UN] = vgx * nx + vgy * ny + vgz * nz
                    tc[j, race, TC_N] = nx
                    tc[j, race, TC_N + 1] = ny
                    tc[j, race, TC_N + 2] = nz
                    tc[j, race, TC_BODY] = ring
                    tc[j, race, TC_C] = dxg + r_ball * nx
                    tc[j, race, TC_C + 1] = dyg + r_ball * ny
                    tc[j, race, TC_C + 2] = dzg + r_ball * nz
                    if q > 0.0:
                        _defer_traction(tc, j, race, rt, q, nx, ny, nz, r_ball, vbx, vby, vbz,
                                        wg, bj, ring, y, orr, dxg, dyg, dzg, par)
                continue
            if q <= 0.0:
                continue
            fbx, fby, fbz = -q * nx, -q * ny, -q * nz
            mbx, mby, mbz = 0.0, 0.0, 0.0
            if fric > 0.5:
                ubx, uby, ubz, urx, ury, urz, u_roll = _surface_speeds(
                    vbx, vby, vbz, cbx, cby, cbz, crx, cry, crz, nx, ny, nz, wg, bj, ring, y,
                    orr, par[P_UFLOOR])
                wbx, wby, wbz = wg[bj, 0], wg[bj, 1], wg[bj, 2]
                wrx, wry, wrz = wg[ring, 0], wg[ring, 1], wg[ring, 2]
                h_c, p_mean, a_semi = ehl_contact(q, u_roll, rt, par)
                ell_e = par[rt + RT_EE]
                sx, sy, sz = ubx - urx, uby - ury, ubz - urz
                sn = sx * nx + sy * ny + sz * nz
                sx, sy, sz = sx - sn * nx, sy - sn * ny, sz - sn * nz
                slip = math.sqrt(sx * sx + sy * sy + sz * sz)
                mu_per_slip = traction_coefficient(slip, q, p_mean, h_c, par)
                ft = -mu_per_slip * q                           # eq. 4, per unit slip
                fbx += ft * sx
                fby += ft * sy
                fbz += ft * sz
                mbx += cby * ft * sz - cbz * ft * sy
                mby += cbz * ft * sx - cbx * ft * sz
                mbz += cbx * ft * sy - cby * ft * sx
                # Drilling moment from the relative spin about the normal.
                spin = (wbx - wrx) * nx + (wby - wry) * ny + (wbz - wrz) * nz
                v_spin = abs(spin) * a_semi
                mu_s = traction_coefficient(v_spin, q, p_mean, h_c, par) * v_spin
                ms = -0.375 * mu_s * q * a_semi * ell_e
                if spin < 0.0:
                    ms = -ms
                mbx += ms * nx
                mby += ms * ny
                mbz += ms * nz
            frc[bj, 0] += fbx
            frc[bj, 1] += fby
            frc[bj, 2] += fbz
            mom[bj, 0] += mbx
            mom[bj, 1] += mby
            mom[bj, 2] += mbz
            frc[ring, 0] -= fbx
            frc[ring, 1] -= fby
            frc[ring, 2] -= fbz
            # Moment on the ring about its centre: -(c_r x F_b) minus the spin moment part
            # (which is the ball moment minus c_b x F_b).
            mom[ring, 0] -= cry * fbz - crz * fby + (mbx - (cby * fbz - cbz * fby))
            mom[ring, 1] -= crz * fbx - crx * fbz + (mby - (cbz * fbx - cbx * fbz))
            mom[ring, 2] -= crx * fby - cry * fbx + (mbz - (cbx * fby - cby * fbx))

    # ---------------------------------------------------------------- ball-pocket contacts
    cg = B_CAGE
    oc = cg * NB
    # The cage's rotation matrix in scalars (reloaded when a flexible row has its own cage).
    c00, c01, c02 = rot[cg, 0, 0], rot[cg, 0, 1], rot[cg, 0, 2]
    c10, c11, c12 = rot[cg, 1, 0], rot[cg, 1, 1], rot[cg, 1, 2]
    c20, c21, c22 = rot[cg, 2, 0], rot[cg, 2, 1], rot[cg, 2, 2]
    rb0 = int(par[P_ROW_BASE])
    pk0 = int(par[P_PKT_BASE])
    row, k_row = 0, -1
    for j in range(zb):
        k_row += 1
        if k_row == z_row:
            k_row = 0
            row += 1
            if fb > 0:                    # flexible coupling: the row's own cage
                cg = fb + 3 * (row - 1) + B_CAGE
                oc = cg * NB
                c00, c01, c02 = rot[cg, 0, 0], rot[cg, 0, 1], rot[cg, 0, 2]
                c10, c11, c12 = rot[cg, 1, 0], rot[cg, 1, 1], rot[cg, 1, 2]
                c20, c21, c22 = rot[cg, 2, 0], rot[cg, 2, 1], rot[cg, 2, 2]
        bj = B_BALL0 + j
        ob = bj * NB
        dxg = y[ob + S_R] - y[oc + S_R]
        dyg = y[ob + S_R + 1] - y[oc + S_R + 1]
        dzg = y[ob + S_R + 2] - y[oc + S_R + 2]
        lx = c00 * dxg + c10 * dyg + c20 * dzg
        ly = c01 * dxg + c11 * dyg + c21 * dzg
        lz = c02 * dxg + c12 * dyg + c22 * dzg
        ax_, ay_ = par[pk0 + 2 * k_row], par[pk0 + 2 * k_row + 1]
        along = lx * ax_ + ly * ay_
        wx, wy, wz = lx - along * ax_, ly - along * ay_, lz - par[rb0 + row]
        dist = math.sqrt(wx * wx + wy * wy + wz * wz)
        ic = n_race * z + j
        delta = dist - par[P_PCLR]
        if dist > 0.0:
            nlx, nly, nlz = wx / dist, wy / dist, wz / dist
        else:
            nlx, nly, nlz = 0.0, 0.0, 1.0
        nx = c00 * nlx + c01 * nly + c02 * nlz
        ny = c10 * nlx + c11 * nly + c12 * nlz
        nz = c20 * nlx + c21 * nly + c22 * nlz
        cbx, cby, cbz = r_ball * nx, r_ball * ny, r_ball * nz
        ccx, ccy, ccz = dxg + cbx, dyg + cby, dzg + cbz
        wbx, wby, wbz = wg[bj, 0], wg[bj, 1], wg[bj, 2]
        wcx, wcy, wcz = wg[cg, 0], wg[cg, 1], wg[cg, 2]
        ubx = y[ob + S_V] + wby * cbz - wbz * cby
        uby = y[ob + S_V + 1] + wbz * cbx - wbx * cbz
        ubz = y[ob + S_V + 2] + wbx * cby - wby * cbx
        ucx = y[oc + S_V] + wcy * ccz - wcz * ccy
        ucy = y[oc + S_V + 1] + wcz * ccx - wcx * ccz
        ucz = y[oc + S_V + 2] + wcx * ccy - wcy * ccx
        sx, sy, sz = ubx - ucx, uby - ucy, ubz - ucz
        sn = sx * nx + sy * ny + sz * nz
        diag[ic] = delta
        diag[nc + ic] = sn
        if delta <= 0.0:
            diag[2 * nc + ic] = 0.0
            continue
        q = par[P_KP] * delta * math.sqrt(delta)
        q *= 1.0 + par[P_PFAC] * sn / max(vimp[0, ic], par[P_VIMP])
        if q < 0.0:
            q = 0.0
        diag[2 * nc + ic] = q
        fbx, fby, fbz = -q * nx, -q * ny, -q * nz
        mbx, mby, mbz = 0.0, 0.0, 0.0
        if fric > 0.5 and par[P_MUC] > 0.0:
            sx, sy, sz = sx - sn * nx, sy - sn * ny, sz - sn * nz
            slip = math.sqrt(sx * sx + sy * sy + sz * sz)
            ft = -par[P_MUC] * q / math.sqrt(slip * slip + par[P_VSLIP] * par[P_VSLIP])
            fbx += ft * sx
            fby += ft * sy
            fbz += ft * sz
            mbx = cby * ft * sz - cbz * ft * sy
            mby = cbz * ft * sx - cbx * ft * sz
            mbz = cbx * ft * sy - cby * ft * sx
        frc[bj, 0] += fbx
        frc[bj, 1] += fby
        frc[bj, 2] += fbz
        mom[bj, 0] += mbx
        mom[bj, 1] += mby
        mom[bj, 2] += mbz
        frc[cg, 0] -= fbx
        frc[cg, 1] -= fby
        frc[cg, 2] -= fbz
        mom[cg, 0] -= ccy * fbz - ccz * fby
        mom[cg, 1] -= ccz * fbx - ccx * fbz
        mom[cg, 2] -= ccx * fby - ccy * fbx

    # ---------------------------------------------------------------- cage-ring gap spring
    # Each row's cage on its own guiding ring (one pair for rigid coupling).
    g0 = int(par[P_GUIDE])
    for r in range(n_row if fb > 0 else 1):
        c = B_CAGE if r == 0 else fb + 3 * (r - 1) + B_CAGE
        g = g0 if r == 0 else fb + 3 * (r - 1) + g0
        oc = c * NB
        og = g * NB
        dxg = y[oc + S_R] - y[og + S_R]
        dyg = y[oc + S_R + 1] - y[og + S_R + 1]
        dzg = y[oc + S_R + 2] - y[og + S_R + 2]
        dvx = y[oc + S_V] - y[og + S_V]
        dvy = y[oc + S_V + 1] - y[og + S_V + 1]
        dvz = y[oc + S_V + 2] - y[og + S_V + 2]
        lx = rot[g, 0, 0] * dxg + rot[g, 1, 0] * dyg + rot[g, 2, 0] * dzg
        ly = rot[g, 0, 1] * dxg + rot[g, 1, 1] * dyg + rot[g, 2, 1] * dzg
        lz = rot[g, 0, 2] * dxg + rot[g, 1, 2] * dyg + rot[g, 2, 2] * dzg
        fx, fy, fz = 0.0, 0.0, 0.0
        r_r = math.sqrt(lx * lx + ly * ly)
        if r_r > par[P_CR]:                                          # eq. 7
            erx = (rot[g, 0, 0] * lx + rot[g, 0, 1] * ly) / r_r
            ery = (rot[g, 1, 0] * lx + rot[g, 1, 1] * ly) / r_r
            erz = (rot[g, 2, 0] * lx + rot[g, 2, 1] * ly) / r_r
            fr = -par[P_KR] * (r_r - par[P_CR]) - par[P_CGD] * (dvx * erx + dvy * ery + dvz * erz)
            fx += fr * erx
            fy += fr * ery
            fz += fr * erz
        if abs(lz) > par[P_CA]:                                      # eq. 8
            eax, eay, eaz = rot[g, 0, 2], rot[g, 1, 2], rot[g, 2, 2]
            sgn = 1.0 if lz > 0.0 else -1.0
            fa = -par[P_KA] * (abs(lz) - par[P_CA]) * sgn - par[P_CGD] * (
                dvx * eax + dvy * eay + dvz * eaz)
            fx += fa * eax
            fy += fa * eay
            fz += fa * eaz
        frc[c, 0] += fx
        frc[c, 1] += fy
        frc[c, 2] += fz
        frc[g, 0] -= fx
        frc[g, 1] -= fy
        frc[g, 2] -= fz
        # Reaction couple on the ring so the pair of forces carries no net moment (the paper
        # sets the cage-ring moments to zero; this keeps angular momentum exact).
        mom[g, 0] -= dyg * fz - dzg * fy
        mom[g, 1] -= dzg * fx - dxg * fz
        mom[g, 2] -= dxg * fy - dyg * fx

    # ---------------------------------------------------------------- housing (eq. 9)
    oo = B_OUT * NB
    if par[P_OFIX] < 0.5:
        tx, ty, tz = rotation_vector(y[oo + S_Q], y[oo + S_Q + 1], y[oo + S_Q + 2],
                                     y[oo + S_Q + 3])
        u6 = (y[oo + S_R], y[oo + S_R + 1], y[oo + S_R + 2], tx, ty, tz)
        v6 = (y[oo + S_V], y[oo + S_V + 1], y[oo + S_V + 2], wg[B_OUT, 0], wg[B_OUT, 1],
              wg[B_OUT, 2])
        for r6 in range(6):
            acc = 0.0
            for c6 in range(6):
                acc -= kh[r6, c6] * u6[c6] + ch[r6, c6] * v6[c6]
            if r6 < 3:
                frc[B_OUT, r6] += acc
            else:
                mom[B_OUT, r6 - 3] += acc

    # ---------------------------------------------------------------- row coupling (Fig. 5)
    if fb > 0:
        kb = int(par[P_CPL_BASE])
        for r in range(1, n_row):
            for kind in range(3):                 # B_OUT, B_IN, B_CAGE: K_o, K_i, K_g
                a = kind if r == 1 else fb + 3 * (r - 2) + kind
                row_spring(y, par, rot, wg, frc, mom, a, fb + 3 * (r - 1) + kind,
                           kb + (r - 1) * N_CPL + 72 * kind)

    # ---------------------------------------------------------------- Newton-Euler
    for b in range(nbody):
        o = b * NB
        fixed = (b == B_OUT and par[P_OFIX] > 0.5)
        if fixed:
            for k in range(NB):
                dy[o + k] = 0.0
            continue
        inner = b == B_IN or (fb > 0 and b >= fb and (b - fb) % 3 == B_IN)
        held = (inner and par[P_INFREE] < 0.5)
        for k in range(3):
            dy[o + S_R + k] = 0.0 if held else y[o + S_V + k]
            dy[o + S_V + k] = 0.0 if held else frc[b, k] / mass[b]
        if inner and par[P_ZHOLD] > 0.5:
            dy[o + S_R + 2] = 0.0
            dy[o + S_V + 2] = 0.0
        w1, w2, w3 = y[o + S_W], y[o + S_W + 1], y[o + S_W + 2]
        qw, qx, qy, qz = y[o + S_Q], y[o + S_Q + 1], y[o + S_Q + 2], y[o + S_Q + 3]
        dy[o + S_Q] = 0.5 * (-qx * w1 - qy * w2 - qz * w3)
        dy[o + S_Q + 1] = 0.5 * (qw * w1 + qy * w3 - qz * w2)
        dy[o + S_Q + 2] = 0.5 * (qw * w2 + qz * w1 - qx * w3)
        dy[o + S_Q + 3] = 0.5 * (qw * w3 + qx * w2 - qy * w1)
        # Moment in the body frame.
        m1 = rot[b, 0, 0] * mom[b, 0] + rot[b, 1, 0] * mom[b, 1] + rot[b, 2, 0] * mom[b, 2]
        m2 = rot[b, 0, 1] * mom[b, 0] + rot[b, 1, 1] * mom[b, 1] + rot[b, 2, 1] * mom[b, 2]
        m3 = rot[b, 0, 2] * mom[b, 0] + rot[b, 1, 2] * mom[b, 1] + rot[b, 2, 2] * mom[b, 2]
        i1, i2, i3 = inertia[b, 0], inertia[b, 1], inertia[b, 2]
        if held:
            dy[o + S_W] = 0.0
            dy[o + S_W + 1] = 0.0
        else:
            dy[o + S_W] = (m1 - (i3 - i2) * w2 * w3) / i1
            dy[o + S_W + 1] = (m2 - (i1 - i3) * w3 * w1) / i2
        if inner and par[P_DRIVE] > 0.5:
            dy[o + S_W + 2] = domega_in
            tau = i3 * domega_in + (i2 - i1) * w1 * w2 - m3
            if b == B_IN:
                diag[3 * nc] = tau
            else:                                 # flexible rows: the shaft drives them all
                diag[3 * nc] += tau
        else:
            dy[o + S_W + 2] = (m3 - (i2 - i1) * w1 * w2) / i3
            if b == B_IN:
                diag[3 * nc] = 0.0
    return 0
