"""
Hertz point-contact constants from the exact ellipticity (build time, not a kernel).

References
----------
Harris & Kotzalas, *Rolling Bearing Analysis* (5th ed., Essential Concepts), ch. 6:
curvature sum and difference (eq. 6.1-6.3), ellipticity from the complete elliptic integrals
(eq. 6.15-6.17) and the load-deflection relation delta = 2 K / (pi m_a) ... (eq. 6.43); written
here in the equivalent Hamrock-Brewe form

    Q = pi kappa E' sqrt(2 E R / (9 K^3)) delta^(3/2),

with R the effective radius 1 / (1/R_x + 1/R_y), kappa = a / b, K and E the complete elliptic
integrals of the first and second kind with parameter m = 1 - 1/kappa^2, and
E' = 2 / ((1 - nu_1^2)/E_1 + (1 - nu_2^2)/E_2).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from ..errors import ModelError
from .solve import bisect, ellipke


@dataclass(frozen=True)
class PointContact:
    """Hertz constants of one point contact (SI)."""

    k_n: float          # Q = k_n delta^1.5 (N/m^1.5)
    kappa: float        # ellipticity a / b (>= 1)
    r_x: float          # effective radius in the rolling direction (m)
    r_y: float          # effective radius across the rolling direction (m)
    e_modulus: float    # E' (Pa)
    a_star: float       # a = a_star * Q^(1/3): semi-axis across rolling (m / N^(1/3))
    b_star: float       # b = b_star * Q^(1/3): semi-axis along rolling (m / N^(1/3))
    ell_e: float        # complete elliptic integral of the second kind E(m)


def effective_modulus(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """Return E' = 2 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) (Pa)."""
    return 2.0 / ((1.0 - nu1 * nu1) / e1 + (1.0 - nu2 * nu2) / e2)


def ellipticity(r_x: float, r_y: float) -> float:
    """
    Return the exact ellipticity kappa = a / b for curvature radii r_x <= r_y.

    The ratio of principal relative curvatures fixes kappa through (Harris & Kotzalas
    eq. 6.15-6.17; Hamrock & Brewe 1983)

        r_y / r_x = (kappa^2 E(m) - K(m)) ... written as
        (1/r_x) / (1/r_y) = (E(m)/(1-m) - K(m)) / (K(m) - E(m)),  m = 1 - 1/kappa^2,

    where the major semi-axis a lies along the direction of the larger radius r_y.
    """
    if not (r_x > 0.0 and r_y > 0.0):
        raise ModelError(f'Hertz radii must be positive, got r_x={r_x!r}, r_y={r_y!r}.')
    ratio = r_y / r_x
    if ratio < 1.0 + 1e-12:
        return 1.0

    def residual(m: float) -> float:
        k, e = ellipke(m)
        return (e / (1.0 - m) - k) / (k - e) - ratio

    m = bisect(residual, 1e-12, 1.0 - 1e-15, xtol=1e-15, rtol=1e-14)
    return 1.0 / math.sqrt(1.0 - m)


def point_contact(rho_x1: float, rho_y1: float, rho_x2: float, rho_y2: float,
                  e_modulus: float) -> PointContact:
    """
    Hertz constants of two bodies with principal curvatures rho (1/m, concave negative).

    x is the rolling direction. Sum of curvatures per direction gives 1/R_x and 1/R_y.
    """
    inv_rx = rho_x1 + rho_x2
    inv_ry = rho_y1 + rho_y2
    if inv_rx <= 0.0 or inv_ry <= 0.0:
        raise ModelError('Conforming surfaces: a curvature sum is not positive '
                         f'(1/R_x={inv_rx!r}, 1/R_y={inv_ry!r}); the contact is not Hertzian.')
    r_x, r_y = 1.0 / inv_rx, 1.0 / inv_ry
    small, large = min(r_x, r_y), max(r_x, r_y)
    kappa = ellipticity(small, large)
    m = 1.0 - 1.0 / (kappa * kappa)
    kk, ee = ellipke(m)
    r_eff = 1.0 / (inv_rx + inv_ry)
    k_n = math.pi * kappa * e_modulus * math.sqrt(2.0 * ee * r_eff / (9.0 * kk ** 3))
    # Semi-axes (Hamrock & Brewe): a = (6 kappa^2 E Q R / (pi E'))^(1/3), b = a / kappa.
    a_star = (6.0 * kappa * kappa * ee * r_eff / (math.pi * e_modulus)) ** (1.0 / 3.0)
    return PointContact(k_n=k_n, kappa=kappa, r_x=r_x, r_y=r_y, e_modulus=e_modulus,
                        a_star=a_star, b_star=a_star / kappa, ell_e=ee)


def series_stiffness(k_i: float, k_o: float, n: float = 1.5) -> float:
    """Paper eq. 2: k_n = [1 / ((1/k_i)^(1/n) + (1/k_o)^(1/n))]^n."""
    return (1.0 / ((1.0 / k_i) ** (1.0 / n) + (1.0 / k_o) ** (1.0 / n))) ** n
