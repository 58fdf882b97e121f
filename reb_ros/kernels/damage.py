"""Local damage of paper eq. 10: depth profiles of race and rolling-element defects (numba)."""

import math

from ._jit import jit
from .layout import DM_BALL, DM_DEPTH, DM_HALF, DM_POS, DM_SITE, SITE_BALL


@jit
def spall_profile(dist, half, depth):
    """
    Depth of a defect at angular distance ``dist`` from its centre (paper eq. 10, Fig. 6).

    Two cubic Hermite curves (Kulkarni & Sahasrabudhe, the paper's ref. [21]) meet at the
    centre: depth * (1 - 3 u^2 + 2 u^3), u = |dist| / half, zero slope at the edges and at the
    bottom. ``depth`` > 0 removes material (spall), < 0 adds it (debris).
    """
    u = abs(dist) / half
    if u >= 1.0:
        return 0.0
    return depth * (1.0 - u * u * (3.0 - 2.0 * u))


@jit
def wrap_angle(a):
    """Wrap an angle to (-pi, pi]."""
    return a - 2.0 * math.pi * math.floor((a + math.pi) / (2.0 * math.pi))


@jit
def ring_damage(dmg, ndmg, site, theta):
    """Sum of the depths of the defects of a race (all rows) at ring-frame azimuth theta (m)."""
    return ring_damage_row(dmg, ndmg, site, -1, theta)


@jit
def ring_damage_row(dmg, ndmg, site, row, theta):
    """
    Sum of the depths of the defects of one row's race at ring-frame azimuth theta (m).

    A race defect's row is stored in the DM_BALL column (0 for a single-row bearing); row < 0
    takes the defects of every row.
    """
    h = 0.0
    for k in range(ndmg):
        if int(dmg[k, DM_SITE]) == site and (row < 0 or int(dmg[k, DM_BALL]) == row):
            h += spall_profile(wrap_angle(theta - dmg[k, DM_POS]), dmg[k, DM_HALF],
                               dmg[k, DM_DEPTH])
    return h


@jit
def ball_damage(dmg, ndmg, j, ux, uy, uz):
    """Depth of the defects of ball j at the body-frame surface direction (ux, uy, uz) (m)."""
    h = 0.0
    for k in range(ndmg):
        if int(dmg[k, DM_SITE]) == SITE_BALL and int(dmg[k, DM_BALL]) == j:
            c = math.cos(dmg[k, DM_POS]) * ux + math.sin(dmg[k, DM_POS]) * uy
            c = min(1.0, max(-1.0, c))
            h += spall_profile(math.acos(c), dmg[k, DM_HALF], dmg[k, DM_DEPTH])
    return h


@jit
def element_damage(dmg, ndmg, j, theta):
    """
    Depth of the defects of rolling element j at azimuth theta about its axis (m).

    For a roller (its axis the body z axis) and the reduced model's ball (spin about an axis
    parallel to z): the defect's DM_POS is its azimuth in the element frame.
    """
    h = 0.0
    for k in range(ndmg):
        if int(dmg[k, DM_SITE]) == SITE_BALL and int(dmg[k, DM_BALL]) == j:
            h += spall_profile(wrap_angle(theta - dmg[k, DM_POS]), dmg[k, DM_HALF],
                               dmg[k, DM_DEPTH])
    return h
