"""
Roller contacts of the multi-body model (paper 2.1 and 3.1): pure numba functions on arrays.

A roller is a rigid body of revolution about its body z axis, ``a``: radius r(s) along the
axis coordinate s in [-L_w / 2, L_w / 2] (Table 2: straight for cylindrical and needle
rollers, a cone for tapered ones, a circular arc of radius R for spherical ones). Its contacts:

* roller-raceway: the roller is cut into laminae (slices) of width w_k at s_k (Harris &
  Kotzalas, Advanced Concepts, ch. 1 "slicing" of a line contact). A raceway is a surface of
  revolution whose generating curve in the ring's meridional (rho, z) plane is a line (cylinder
  or cone) or a concave circular arc (sphere or torus). The lamina's deflection is its extent
  along the raceway normal n, r_k sqrt(1 - (a . n)^2), minus the distance of its centre from
  the surface along n; so tilt, skew, edge loading and crowned profiles follow from the
  geometry. Each lamina carries Palmgren's line-contact law (paper eq. 1 with n = 10/9,
  Harris & Kotzalas, Essential Concepts, eq. 6.50: delta = 3.84e-5 Q^0.9 / l^0.8 in mm and N)
  in the form q_k = (w_k / L_w) K_L delta_k^(10/9), so that a uniformly loaded roller carries
  exactly Palmgren's load. Damping: eq. 1 per roller-race pair, the impact velocity latched
  on the deepest lamina. Local damage (eq. 10) subtracts the defect depth from every lamina.
* traction, paper eq. 6 per lamina: mu = (A + B du) exp(-C du) + D, du the sliding speed at
  the lamina's contact point (a constant part mu(0) = A + D, if any, is regularised near
  du = 0 by du / sqrt(du^2 + v_s^2): it has no direction at zero slip).
* roller end-flange (rib): a flange face is a surface of revolution too (a plane normal to z
  for cylindrical bearings, a cone normal to the roller axis for the rib of a tapered
  bearing); the roller end is a sphere of radius r_e (its pole the end-face centre), so the
  contact point moves smoothly with tilt and skew; Hertz point contact (n = 3/2, sphere on
  the face) with eq. 6 sliding friction.
* roller-pocket: the pocket is a prism (tapered with a tapered roller) whose two walls are
  normal to the cage's tangential direction; the roller touches each wall along a line,
  sampled at two points near its ends (Palmgren law for half the length each, cage
  modulus), lubricated friction as for balls.

Layout of the roller block of ``par`` (from ``par[P_RBASE]``): see the R_* offsets below.
"""

import math

from ._jit import jit
from .damage import ring_damage_row, spall_profile, wrap_angle
from .layout import (
    B_BALL0,
    B_CAGE,
    DM_BALL,
    DM_DEPTH,
    DM_HALF,
    DM_POS,
    DM_SITE,
    NB,
    P_CEFAC,
    P_FRIC,
    P_MUC,
    P_NDMG,
    P_PFAC,
    P_PKT_BASE,
    P_RBASE,
    P_VIMP,
    P_VSLIP,
    P_Z,
    P_ZROW,
    S_R,
    S_V,
    SITE_BALL,
    SITE_INNER,
    SITE_OUTER,
)

# Offsets inside the roller block.
R_NLAM = 0         # number of laminae
R_TA = 2           # eq. 6 coefficients A, B (s/m), C (s/m), D
R_TB = 3
R_TC = 4
R_TD = 5
R_NFL = 6          # number of flange faces
R_PW = 7           # half the pocket play (m): a wall is r(s) + R_PW from the pocket's centre plane
R_PK = 8           # Palmgren constant of one pocket sample point (N/m^(10/9))
R_PS1 = 9          # axial coordinates s of the two pocket sample points (m)
R_PS2 = 10
R_PR1 = 11         # roller radius at the two pocket sample points (m)
R_PR2 = 12
R_FLK = 13         # Hertz constant of the roller end on a flange (N/m^1.5)
R_LAMOFF = 14      # offset of the laminae in the block (after the raceway entries)
R_RACE = 16        # raceway entries: per row (paper 3.3) inner then outer, N_RACE_F fields
N_RACE_F = 6       # [kind (0 line, 1 arc), x0_rho or c_rho, x0_z or c_z, n_rho or R, n_z, K_L]
N_LAM_F = 3        # laminae (from R_LAMOFF): [s_k, r_k, w_k / L_w] each
N_FLANGE_F = 7     # [ring body, s of the end sphere's centre, x0_rho, x0_z, n_rho, n_z, r_e]
# Axial coordinates s are measured from the roller's centre of mass (the body origin), which
# for a tapered roller lies off its mid-length.


def roller_block_size(n_lam: int, n_flange: int, n_row: int = 1) -> int:
    """Length of the roller block of ``par`` for n_lam laminae and n_flange flange faces."""
    return R_RACE + 2 * n_row * N_RACE_F + N_LAM_F * n_lam + N_FLANGE_F * n_flange


@jit
def traction_eq6(slip, par, rb):
    """
    Mu / slip (s/m) of eq. 6 for slip >= 0.

    Written as (mu(du) - mu(0)) / du + mu(0) / sqrt(du^2 + v_s^2): exact for a curve with
    mu(0) = A + D = 0 (the default), and a curve with mu(0) > 0 (no direction at zero slip)
    is regularised only in its constant part.
    """
    a, b, c, d = par[rb + R_TA], par[rb + R_TB], par[rb + R_TC], par[rb + R_TD]
    mu0 = a + d
    if slip < 1e-9:
        slope = b - a * c
    else:
        slope = ((a + b * slip) * math.exp(-c * slip) - a) / slip
    vs = par[P_VSLIP]
    return slope + mu0 / math.sqrt(slip * slip + vs * vs)


@jit
def _relative_velocity(y, wg, b1, c1x, c1y, c1z, b2, c2x, c2y, c2z):
    """Velocity of body b1's material point at offset c1 minus body b2's at offset c2."""
    o1, o2 = b1 * NB + S_V, b2 * NB + S_V
    return (y[o1] + wg[b1, 1] * c1z - wg[b1, 2] * c1y
            - (y[o2] + wg[b2, 1] * c2z - wg[b2, 2] * c2y),
            y[o1 + 1] + wg[b1, 2] * c1x - wg[b1, 0] * c1z
            - (y[o2 + 1] + wg[b2, 2] * c2x - wg[b2, 0] * c2z),
            y[o1 + 2] + wg[b1, 0] * c1y - wg[b1, 1] * c1x
            - (y[o2 + 2] + wg[b2, 0] * c2y - wg[b2, 1] * c2x))


@jit
def _apply(frc, mom, bj, ring, fbx, fby, fbz, cbx, cby, cbz, crx, cry, crz):
    """Force F on body bj at its offset c_b, -F on ``ring`` at its offset c_r."""
    frc[bj, 0] += fbx
    frc[bj, 1] += fby
    frc[bj, 2] += fbz
    mom[bj, 0] += cby * fbz - cbz * fby
    mom[bj, 1] += cbz * fbx - cbx * fbz
    mom[bj, 2] += cbx * fby - cby * fbx
    frc[ring, 0] -= fbx
    frc[ring, 1] -= fby
    frc[ring, 2] -= fbz
    mom[ring, 0] -= cry * fbz - crz * fby
    mom[ring, 1] -= crz * fbx - crx * fbz
    mom[ring, 2] -= crx * fby - cry * fbx


@jit
def _surface_contact(par, rb, y, rot, wg, frc, mom, bj, ring, ax, ay, az, s, r_s, kind, p1,
                     p2, p3, p4, stiff, expo, damp, fric, sphere):
    """
    Apply the contact of one roller disk with one surface of revolution of ``ring``.

    The disk sits at axial coordinate s with radius r_s; the force is normal (eq. 1) plus
    traction. Returns (deflection, its rate, load).

    Normal load: stiff delta^expo (1 + damp d(delta)/dt), damp = 3 (1 - c_e^2) / (4 v_impact).
    """
    ob = bj * NB
    orr = ring * NB
    # Disk centre, relative to the ring centre (global) and in the ring frame.
    px = y[ob + S_R] + s * ax - y[orr + S_R]
    py = y[ob + S_R + 1] + s * ay - y[orr + S_R + 1]
    pz = y[ob + S_R + 2] + s * az - y[orr + S_R + 2]
    lx = rot[ring, 0, 0] * px + rot[ring, 1, 0] * py + rot[ring, 2, 0] * pz
    ly = rot[ring, 0, 1] * px + rot[ring, 1, 1] * py + rot[ring, 2, 1] * pz
    lz = rot[ring, 0, 2] * px + rot[ring, 1, 2] * py + rot[ring, 2, 2] * pz
    rho = math.sqrt(lx * lx + ly * ly)
    erx, ery = lx / rho, ly / rho
    if kind < 0.5:                       # line: point (p1, p2), normal (p3, p4)
        n_r, n_z = p3, p4
        dist = (p1 - rho) * n_r + (p2 - lz) * n_z
    else:                                # concave arc: centre (p1, p2), radius p3
        e_r, e_z = rho - p1, lz - p2
        e_n = math.sqrt(e_r * e_r + e_z * e_z)
        n_r, n_z = e_r / e_n, e_z / e_n
        dist = p3 - e_n
    nlx, nly, nlz = n_r * erx, n_r * ery, n_z
    nx = rot[ring, 0, 0] * nlx + rot[ring, 0, 1] * nly + rot[ring, 0, 2] * nlz
    ny = rot[ring, 1, 0] * nlx + rot[ring, 1, 1] * nly + rot[ring, 1, 2] * nlz
    nz = rot[ring, 2, 0] * nlx + rot[ring, 2, 1] * nly + rot[ring, 2, 2] * nlz
    if sphere:                           # a sphere of radius r_s: extreme point along n
        delta = r_s - dist
        ux, uy, uz = nx, ny, nz
    else:                                # a disk normal to a: its extreme point along n
        an = ax * nx + ay * ny + az * nz
        perp = math.sqrt(max(1.0 - an * an, 0.0))
        delta = r_s * perp - dist
        if perp > 1e-9:
            ux, uy, uz = (nx - an * ax) / perp, (ny - an * ay) / perp, (nz - an * az) / perp
        else:
            ux, uy, uz = 0.0, 0.0, 0.0
    if delta <= 0.0 or stiff <= 0.0:     # open: no force, and the rate is not needed
        return delta, 0.0, 0.0
    cbx, cby, cbz = s * ax + r_s * ux, s * ay + r_s * uy, s * az + r_s * uz
    crx = y[ob + S_R] - y[orr + S_R] + cbx
    cry = y[ob + S_R + 1] - y[orr + S_R + 1] + cby
    crz = y[ob + S_R + 2] - y[orr + S_R + 2] + cbz
    # Deflection rate: disk centre velocity relative to the ring material there, along n.
    vx, vy, vz = _relative_velocity(y, wg, bj, s * ax, s * ay, s * az, ring, px, py, pz)
    ddelta = vx * nx + vy * ny + vz * nz
    q = stiff * delta ** expo * (1.0 + damp * ddelta)
    if q <= 0.0:
        return delta, ddelta, 0.0
    fbx, fby, fbz = -q * nx, -q * ny, -q * nz
    if fric > 0.5:
        # Slip: the surfaces' velocities at the contact point, tangential part.
        sx, sy, sz = _relative_velocity(y, wg, bj, cbx, cby, cbz, ring, crx, cry, crz)
        sn = sx * nx + sy * ny + sz * nz
        sx, sy, sz = sx - sn * nx, sy - sn * ny, sz - sn * nz
        slip = math.sqrt(sx * sx + sy * sy + sz * sz)
        ft = -traction_eq6(slip, par, rb) * q              # eq. 6, lubricated sliding too
        fbx += ft * sx
        fby += ft * sy
        fbz += ft * sz
    _apply(frc, mom, bj, ring, fbx, fby, fbz, cbx, cby, cbz, crx, cry, crz)
    return delta, ddelta, q


@jit
def roller_contacts(y, par, dmg, vimp, diag, rot, wg, frc, mom, race_ring0, race_ring1):
    """
    Apply all roller-raceway, roller-flange and roller-pocket contacts.

    Fills ``diag`` like the ball contacts: contact ic = race z + j (race 0 inner, 1 outer),
    pockets at 2 z + j; deflection (deepest lamina), rate (at the deepest lamina), total load.
    Roller j belongs to row j // z_row (rigid coupling: shared rings and cage, each row with
    its own raceway entries).
    """
    z = int(par[P_Z])
    rb = int(par[P_RBASE])
    n_lam = int(par[rb + R_NLAM])
    lam0 = rb + int(par[rb + R_LAMOFF])
    z_row = int(par[P_ZROW])
    fric = par[P_FRIC]
    cefac = par[P_CEFAC]
    floor = par[P_VIMP]
    ndmg = int(par[P_NDMG])
    ten9 = 10.0 / 9.0
    row, k_row = 0, -1
    for j in range(z):
        k_row += 1                       # row j // z_row and place k_row in it, by counting
        if k_row == z_row:
            k_row = 0
            row += 1
        bj = B_BALL0 + j
        ob = bj * NB
        ax, ay, az = rot[bj, 0, 2], rot[bj, 1, 2], rot[bj, 2, 2]
        for race in range(2):
            ring = race_ring0 if race == 0 else race_ring1
            orr = ring * NB
            ro = rb + R_RACE + (2 * row + race) * N_RACE_F
            kind, p1, p2, p3, p4 = par[ro], par[ro + 1], par[ro + 2], par[ro + 3], par[ro + 4]
            k_l = par[ro + 5]
            ic = race * z + j
            # Damage depth at the roller's azimuth in the ring frame (eq. 10), and on the
            # roller at the azimuth of the contact direction about its axis.
            h = 0.0
            if ndmg > 0:
                dxg = y[ob + S_R] - y[orr + S_R]
                dyg = y[ob + S_R + 1] - y[orr + S_R + 1]
                dzg = y[ob + S_R + 2] - y[orr + S_R + 2]
                lx = rot[ring, 0, 0] * dxg + rot[ring, 1, 0] * dyg + rot[ring, 2, 0] * dzg
                ly = rot[ring, 0, 1] * dxg + rot[ring, 1, 1] * dyg + rot[ring, 2, 1] * dzg
                site = SITE_INNER if race == 0 else SITE_OUTER
                h = ring_damage_row(dmg, ndmg, site, row, math.atan2(ly, lx))
                # Roller defect: direction from the roller towards this ring's centre line
                # (inner) or away from it (outer), in the roller frame.
                gx = -dxg if race == 0 else dxg
                gy = -dyg if race == 0 else dyg
                ux = rot[bj, 0, 0] * gx + rot[bj, 1, 0] * gy
                uy = rot[bj, 0, 1] * gx + rot[bj, 1, 1] * gy
                az_b = math.atan2(uy, ux)
                for k in range(ndmg):
                    if int(dmg[k, DM_SITE]) == SITE_BALL and int(dmg[k, DM_BALL]) == j:
                        h += spall_profile(wrap_angle(az_b - dmg[k, DM_POS]), dmg[k, DM_HALF],
                                           dmg[k, DM_DEPTH])
            # eq. 1 damping factor of this roller-race pair (impact velocity latched by the
            # stepper on the deepest lamina of the previous evaluation).
            damp = cefac / max(vimp[0, ic], floor)
            d_max = -1e30
            rate_max = 0.0
            total = 0.0
            for k in range(n_lam):
                lo = lam0 + k * N_LAM_F
                s_k, r_k, w_k = par[lo], par[lo + 1], par[lo + 2]
                d, dd, q = _surface_contact(par, rb, y, rot, wg, frc, mom, bj, ring, ax, ay,
                                            az, s_k, r_k - h, kind, p1, p2, p3, p4,
                                            k_l * w_k, ten9, damp, fric, False)
                total += q
                if d > d_max:
                    d_max = d
                    rate_max = dd
            diag[ic] = d_max
            diag[3 * z + ic] = rate_max
            diag[6 * z + ic] = total

        # Flanges (ribs).
        n_fl = int(par[rb + R_NFL])
        fo0 = lam0 + N_LAM_F * n_lam
        for f in range(n_fl):
            fo = fo0 + f * N_FLANGE_F
            ring = int(par[fo])
            s_e = par[fo + 1]
            _surface_contact(par, rb, y, rot, wg, frc, mom, bj, ring, ax, ay, az, s_e,
                             par[fo + 6], 0.0, par[fo + 2], par[fo + 3], par[fo + 4],
                             par[fo + 5], par[rb + R_FLK], 1.5, cefac / floor, fric, True)

        # Prism pocket: two walls normal to the cage's tangential direction at the roller.
        oc = B_CAGE * NB
        pk = int(par[P_PKT_BASE]) + 2 * k_row       # (cos, sin) of the pocket's angle
        tlx, tly = -par[pk + 1], par[pk]
        # Tangential direction of this pocket, global.
        tx = rot[B_CAGE, 0, 0] * tlx + rot[B_CAGE, 0, 1] * tly
        ty = rot[B_CAGE, 1, 0] * tlx + rot[B_CAGE, 1, 1] * tly
        tz = rot[B_CAGE, 2, 0] * tlx + rot[B_CAGE, 2, 1] * tly
        icp = 2 * z + j
        d_max = -1e30
        rate_max = 0.0
        total = 0.0
        for side in range(2):
            s_p = par[rb + R_PS1] if side == 0 else par[rb + R_PS2]
            r_p = par[rb + R_PR1] if side == 0 else par[rb + R_PR2]
            px = y[ob + S_R] + s_p * ax - y[oc + S_R]
            py = y[ob + S_R + 1] + s_p * ay - y[oc + S_R + 1]
            pz = y[ob + S_R + 2] + s_p * az - y[oc + S_R + 2]
            # Signed distance from the pocket's centre plane (through the cage axis).
            lx = rot[B_CAGE, 0, 0] * px + rot[B_CAGE, 1, 0] * py + rot[B_CAGE, 2, 0] * pz
            ly = rot[B_CAGE, 0, 1] * px + rot[B_CAGE, 1, 1] * py + rot[B_CAGE, 2, 1] * pz
            tau = lx * tlx + ly * tly
            sg = 1.0 if tau >= 0.0 else -1.0
            nx, ny, nz = sg * tx, sg * ty, sg * tz
            an = ax * nx + ay * ny + az * nz
            delta = abs(tau) + r_p * math.sqrt(max(1.0 - an * an, 0.0)) - r_p - par[rb + R_PW]
            perp = math.sqrt(max(1.0 - an * an, 0.0))
            ux = (nx - an * ax) / perp
            uy = (ny - an * ay) / perp
            uz = (nz - an * az) / perp
            cbx, cby, cbz = s_p * ax + r_p * ux, s_p * ay + r_p * uy, s_p * az + r_p * uz
            ccx = y[ob + S_R] - y[oc + S_R] + cbx
            ccy = y[ob + S_R + 1] - y[oc + S_R + 1] + cby
            ccz = y[ob + S_R + 2] - y[oc + S_R + 2] + cbz
            sx, sy, sz = _relative_velocity(y, wg, bj, cbx, cby, cbz, B_CAGE, ccx, ccy, ccz)
            sn = sx * nx + sy * ny + sz * nz
            if delta > d_max:
                d_max = delta
                rate_max = sn
            if delta <= 0.0:
                continue
            q = par[rb + R_PK] * delta ** ten9
            q *= 1.0 + par[P_PFAC] * sn / max(vimp[0, icp], floor)
            if q <= 0.0:
                continue
            total += q
            fbx, fby, fbz = -q * nx, -q * ny, -q * nz
            if fric > 0.5 and par[P_MUC] > 0.0:
                sx, sy, sz = sx - sn * nx, sy - sn * ny, sz - sn * nz
                slip = math.sqrt(sx * sx + sy * sy + sz * sz)
                vs = par[P_VSLIP]
                ft = -par[P_MUC] * q / math.sqrt(slip * slip + vs * vs)
                fbx += ft * sx
                fby += ft * sy
                fbz += ft * sz
            _apply(frc, mom, bj, B_CAGE, fbx, fby, fbz, cbx, cby, cbz, ccx, ccy, ccz)
        diag[icp] = d_max
        diag[3 * z + icp] = rate_max
        diag[6 * z + icp] = total
