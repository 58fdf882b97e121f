"""
Reduced-fidelity model: quasi-static (massless) balls on their no-slip kinematics.

What it keeps, from the same spec as the full model: the Hertz constants and groove geometry
(each ball's two race contacts as one series spring, paper eq. 2 and eq. 3), the hysteretic
damping of eq. 1 (at the impact-velocity floor), the damage profiles of eq. 10 on both races
and on the balls, the imposed speed and load profiles, gravity and the housing (translational
part of eq. 9). The rings move in translation (x, y, z). Cage, ball orbit and ball spin follow
the no-slip kinematics of the model's own geometry (eq. 13), so the cage speed and the fault
frequencies are the kinematic ones.

What it drops: ball and cage inertia and rattle, traction and slip, ring tilt, pocket and land
contacts. The README gives the measured differences to the full model.

State (15): inner ring r (3), v (3); outer ring r (3), v (3); inner-ring angle, cage angle,
ball spin angle (rad, integrated from the speed profile).
"""

import math

from ._jit import jit
from .damage import ring_damage, spall_profile, wrap_angle
from .layout import (
    DM_BALL,
    DM_DEPTH,
    DM_HALF,
    DM_POS,
    DM_SITE,
    O_ACC,
    O_ANG,
    O_CAGE,
    O_POS,
    O_QIN,
    O_SHAFT,
    O_TAU,
    O_TILT,
    P_CEFAC,
    P_D,
    P_G,
    P_NDMG,
    P_OFIX,
    P_SENSOR,
    P_VIMP,
    P_Z,
    SITE_BALL,
    SITE_INNER,
    SITE_OUTER,
)
from .rhs import interp_pl
from .stepper import reset_info

N_RED = 15
R_IN = 0
R_OUT = 6
R_THI = 12
R_THC = 13
R_PHB = 14

# Extra parameters of the reduced model.
RP_KS = 0          # series Hertz constant of eq. 2 (N/m^1.5)
RP_PSI0 = 1        # azimuth of ball 0 at t = 0 (rad)
RP_GAMMA = 2       # D_w / d_pitch
RP_DIC = 3         # inner contact diameter d_pitch - D_w (m)
RP_MI = 4          # inner ring mass (kg)
RP_MO = 5          # outer ring mass (kg)
# Geometry of the element's spring (from the full model's grooves for balls; for cylindrical
# and needle rollers two "groove centres" a large distance G beyond the raceways, so that
# their approach is the radial approach of the raceways).
RP_DRC = 6         # radial distance between the inner and outer centre circles (m)
RP_DZC = 7         # axial offset between them (m)
RP_FREE = 8        # their distance with the element just touching both (m)
RP_N = 9           # load-deflection exponent: 1.5 (balls) or 10/9 (rollers)
N_RP = 10


# Race contacts per ball the reduced model describes: one series spring between the inner
# and the outer groove centre (eq. 2). A four-point bearing (4) is refused by the simulator.
REDUCED_N_RACE = 2
# Rolling elements it describes (one radial spring each): tapered rollers lean on their rib
# and spherical ones tilt in their raceways, so those are full fidelity only.
REDUCED_KINDS = ('ball', 'cylindrical', 'needle')


@jit
def _ball_damage(dmg, ndmg, j, theta):
    h = 0.0
    for k in range(ndmg):
        if int(dmg[k, DM_SITE]) == SITE_BALL and int(dmg[k, DM_BALL]) == j:
            h += spall_profile(wrap_angle(theta - dmg[k, DM_POS]), dmg[k, DM_HALF],
                               dmg[k, DM_DEPTH])
    return h


@jit
def rhs_reduced(t, y, dy, par, rpar, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v, loads):
    """
    Return the derivative of the reduced state; ``loads`` (z,) receives the ball loads (N).

    Ball j sits at azimuth psi_j = theta_cage + psi_0 + 2 pi j / z between its inner and
    outer groove centres; its load is k_s delta^n (1 + f delta_dot / v_floor) (n = 1.5, 10/9
    for rollers) with delta the approach of the two centres beyond their free distance,
    minus the defect depths at the contact points (eq. 10): inner race at psi_j - theta_inner,
    outer race at psi_j, the ball at psi_j - phi and psi_j + pi - phi (phi its spin angle).
    """
    z = int(par[P_Z])
    d = par[P_D]
    free = rpar[RP_FREE]
    expo = rpar[RP_N]
    ndmg = int(par[P_NDMG])
    omega, _ = interp_pl(t, sp_t, sp_v, 0)
    gamma = rpar[RP_GAMMA]
    omega_c = 0.5 * omega * (1.0 - gamma)
    fx_i, _ = interp_pl(t, ld_t, ld_v, 0)
    fy_i, _ = interp_pl(t, ld_t, ld_v, 1)
    fz_i, _ = interp_pl(t, ld_t, ld_v, 2)
    fy_i -= rpar[RP_MI] * par[P_G]
    fx_o, fy_o, fz_o = 0.0, -rpar[RP_MO] * par[P_G], 0.0
    xi, yi, zi = y[R_IN], y[R_IN + 1], y[R_IN + 2]
    vxi, vyi, vzi = y[R_IN + 3], y[R_IN + 4], y[R_IN + 5]
    xo, yo, zo = y[R_OUT], y[R_OUT + 1], y[R_OUT + 2]
    vxo, vyo, vzo = y[R_OUT + 3], y[R_OUT + 4], y[R_OUT + 5]
    th_i, th_c, phi = y[R_THI], y[R_THC], y[R_PHB]
    for j in range(z):
        psi = th_c + rpar[RP_PSI0] + 2.0 * math.pi * j / z
        ex, ey = math.cos(psi), math.sin(psi)
        sx = xi - xo + rpar[RP_DRC] * ex
        sy = yi - yo + rpar[RP_DRC] * ey
        sz = zi - zo + rpar[RP_DZC]
        dist = math.sqrt(sx * sx + sy * sy + sz * sz)
        ux, uy, uz = sx / dist, sy / dist, sz / dist
        delta = dist - free
        if ndmg > 0:
            delta -= ring_damage(dmg, ndmg, SITE_INNER, psi - th_i)
            delta -= ring_damage(dmg, ndmg, SITE_OUTER, psi)
            delta -= _ball_damage(dmg, ndmg, j, psi - phi)
            delta -= _ball_damage(dmg, ndmg, j, psi + math.pi - phi)
        q = 0.0
        if delta > 0.0:
            ddelta = (vxi - vxo) * ux + (vyi - vyo) * uy + (vzi - vzo) * uz
            elastic = delta * math.sqrt(delta) if expo == 1.5 else delta ** expo
            q = rpar[RP_KS] * elastic * (1.0 + par[P_CEFAC] * ddelta / par[P_VIMP])
            if q < 0.0:
                q = 0.0
        loads[j] = q
        fx_i -= q * ux
        fy_i -= q * uy
        fz_i -= q * uz
        fx_o += q * ux
        fy_o += q * uy
        fz_o += q * uz
    dy[R_IN] = vxi
    dy[R_IN + 1] = vyi
    dy[R_IN + 2] = vzi
    dy[R_IN + 3] = fx_i / rpar[RP_MI]
    dy[R_IN + 4] = fy_i / rpar[RP_MI]
    dy[R_IN + 5] = fz_i / rpar[RP_MI]
    if par[P_OFIX] > 0.5:
        for k in range(6):
            dy[R_OUT + k] = 0.0
    else:
        fx_o -= kh[0, 0] * xo + kh[0, 1] * yo + kh[0, 2] * zo + ch[0, 0] * vxo \
            + ch[0, 1] * vyo + ch[0, 2] * vzo
        fy_o -= kh[1, 0] * xo + kh[1, 1] * yo + kh[1, 2] * zo + ch[1, 0] * vxo \
            + ch[1, 1] * vyo + ch[1, 2] * vzo
        fz_o -= kh[2, 0] * xo + kh[2, 1] * yo + kh[2, 2] * zo + ch[2, 0] * vxo \
            + ch[2, 1] * vyo + ch[2, 2] * vzo
        dy[R_OUT] = vxo
        dy[R_OUT + 1] = vyo
        dy[R_OUT + 2] = vzo
        dy[R_OUT + 3] = fx_o / rpar[RP_MO]
        dy[R_OUT + 4] = fy_o / rpar[RP_MO]
        dy[R_OUT + 5] = fz_o / rpar[RP_MO]
    dy[R_THI] = omega
    dy[R_THC] = omega_c
    # Ball spin (absolute, about an axis parallel to z): rolling on both races (eq. 13).
    dy[R_PHB] = omega_c - (omega - omega_c) * rpar[RP_DIC] / d
    return omega


@jit
def advance_reduced(y, t0, h, n_sub, n_samples, sample_dt, par, rpar, kh, ch, dmg, sp_t, sp_v,
                    ld_t, ld_v, k1, k2, k3, k4, ytmp, loads, out, sub, info):
    """
    RK4 over n_samples sample intervals of n_sub steps; outputs as the full model's rows.

    ``sub`` (n_samples, n_sub, 3) receives the sensor ring's acceleration at the start of
    every step (the input of the output's anti-alias filter).
    """
    z = int(par[P_Z])
    n = y.shape[0]
    reset_info(info, n_samples)
    outer_sensor = int(par[P_SENSOR]) == 0
    base = R_OUT if outer_sensor else R_IN          # the sensor ring's state
    gamma = rpar[RP_GAMMA]
    for row in range(n_samples):
        t_row = t0 + row * sample_dt
        for s in range(n_sub):
            t = t_row + s * h
            omega = rhs_reduced(t, y, k1, par, rpar, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v,
                                loads)
            for k in range(3):
                sub[row, s, k] = k1[base + 3 + k]
            if s == 0:
                off = math.sqrt((y[R_IN] - y[R_OUT]) ** 2 + (y[R_IN + 1] - y[R_OUT + 1]) ** 2
                                + (y[R_IN + 2] - y[R_OUT + 2]) ** 2)
                if off > par[P_D]:
                    info[0] = 3.0
                    info[1] = t
                    info[3] = row
                    return 3
                for k in range(3):
                    out[row, O_ACC + k] = k1[base + 3 + k]
                    out[row, O_ANG + k] = 0.0
                    out[row, O_POS + k] = y[R_IN + k] - y[R_OUT + k]
                if not outer_sensor:
                    out[row, O_ANG + 2] = omega
                out[row, O_SHAFT] = omega
                out[row, O_CAGE] = 0.5 * omega * (1.0 - gamma)
                out[row, O_TILT] = 1.0
                out[row, O_TILT + 1] = 0.0
                out[row, O_TILT + 2] = 0.0
                out[row, O_TILT + 3] = 0.0
                out[row, O_TAU] = 0.0
                for j in range(z):
                    out[row, O_QIN + j] = loads[j]
                    out[row, O_QIN + z + j] = loads[j]
            for i in range(n):
                ytmp[i] = y[i] + 0.5 * h * k1[i]
            rhs_reduced(t + 0.5 * h, ytmp, k2, par, rpar, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v,
                        loads)
            for i in range(n):
                ytmp[i] = y[i] + 0.5 * h * k2[i]
            rhs_reduced(t + 0.5 * h, ytmp, k3, par, rpar, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v,
                        loads)
            for i in range(n):
                ytmp[i] = y[i] + h * k3[i]
            rhs_reduced(t + h, ytmp, k4, par, rpar, kh, ch, dmg, sp_t, sp_v, ld_t, ld_v, loads)
            for i in range(n):
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
                if not math.isfinite(y[i]):
                    info[0] = 1.0
                    info[1] = t + h
                    info[2] = i
                    info[3] = row + 1
                    return 1
    return 0
