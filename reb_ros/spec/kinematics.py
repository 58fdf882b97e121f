"""
Kinematic (no-slip) fault frequencies of a bearing with a rotating inner ring.

The pitch diameter is the model's own, d_pitch = (d_i + d_o) / 2 from the spec's raceways, not
a catalogue value: the simulated signal follows the simulated geometry (the paper's
"theoretical" ER16K values use the catalogue 38.5 mm instead of its Table 4 raceways' mean,
39.32 mm).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
import math

from reb_ros.errors import ModelError
from reb_ros.spec.schema import CLEARANCE_TOL, BearingSpec

__all__ = ['FaultFrequencies', 'fault_frequencies', 'free_contact_angle',
           'row_fault_frequencies']


@dataclass(frozen=True)
class FaultFrequencies:
    """
    Fault frequencies of a bearing at one shaft speed (outer ring fixed).

    Attributes
    ----------
    shaft_hz : float
        Inner-ring rotation frequency n (Hz).
    ftf_hz : float
        Fundamental train (cage) frequency (Hz); omega_cage = 2 pi ftf_hz.
    bpfo_hz, bpfi_hz : float
        Ball pass frequencies of the outer and inner race (Hz).
    bsf_hz : float
        Ball spin frequency relative to the cage (Hz).
    bsf2_hz : float
        Twice the ball spin frequency (Hz), where a ball defect shows (it hits both races).
    contact_angle : float
        Contact angle used (rad).
    d_pitch : float
        Pitch diameter used (m).

    """

    shaft_hz: float
    ftf_hz: float
    bpfo_hz: float
    bpfi_hz: float
    bsf_hz: float
    bsf2_hz: float
    contact_angle: float
    d_pitch: float

    def as_dict(self) -> dict[str, float]:
        """
        Return the fields as a plain dict.

        Returns
        -------
        dict of str to float
            Field name to value, in declaration order.

        """
        return asdict(self)


def free_contact_angle(spec: BearingSpec) -> float:
    """
    Return the free (unloaded) contact angle of the spec's geometry.

    Harris & Kotzalas, *Essential Concepts of Bearing Technology*, 5th ed., eq. (2.10):
    ``cos(alpha_0) = 1 - P_d / (2 B D)`` with ``B = f_o + f_i - 1``, ``f = r / D`` and P_d the
    diametral clearance ``d_o - d_i - 2 D``.

    Parameters
    ----------
    spec : BearingSpec
        A validated spec.

    Returns
    -------
    float
        alpha_0 (rad), in [0, pi/2); 0 for zero (below 1e-12 m) or negative clearance.

    """
    if spec.configuration == 'thrust':
        return 0.5 * math.pi                      # washers load the balls axially
    if spec.configuration == 'four_point':
        # Gothic arch: the angle of a diagonal contact pair (see BearingSpec.four_point_centres).
        return spec.four_point_centres()[2]
    if spec.rolling_element.kind != 'ball':
        # Rollers. Tapered: the mid-length contacts lie at rho_m -+ (D_w / 2) cos(gamma),
        # gamma = cup angle - roller half-angle the roller-axis angle (reb_ros.model.roller),
        # so gamma plays the contact angle's part in eq. 11-13. Others: 0.
        if spec.rolling_element.kind == 'tapered' and spec.contact_angle is not None:
            return spec.contact_angle - spec.rolling_element.cone_angle
        # Spherical: the rollers' axes are normal to the contact lines at the contact angle.
        return spec.contact_angle or 0.0
    d_ball = spec.rolling_element.diameter
    clearance = spec.clearance
    if clearance <= CLEARANCE_TOL:
        return 0.0
    # 2 B D = 2 (r_o + r_i - D): twice the distance between the groove curvature centres.
    two_bd = 2.0 * (spec.inner_ring.groove_radius + spec.outer_ring.groove_radius - d_ball)
    cos_alpha = 1.0 - clearance / two_bd
    return math.acos(min(1.0, max(0.0, cos_alpha)))


def fault_frequencies(spec: BearingSpec, shaft_speed: float,
                      contact_angle: float | None = None) -> FaultFrequencies:
    """
    Compute the kinematic fault frequencies, paper eqs. (11)-(13).

    Z is the number of rolling elements of one row (``rolling_element.count``): a multi-row
    bearing's balls pass a defect of one row's raceway at that row's frequencies (see
    :func:`row_fault_frequencies`).

    With n the shaft speed in rev/s and gamma = D cos(alpha) / d_pitch:
    FTF = n/2 (1 - gamma) (eq. 13), BPFO = Z FTF (eq. 11), BPFI = Z n/2 (1 + gamma) (eq. 12),
    BSF = d_pitch / (2 D) n (1 - gamma^2) (no-slip ball spin, Harris & Kotzalas), 2xBSF = 2 BSF.

    Parameters
    ----------
    spec : BearingSpec
        A validated spec; d_pitch = (d_i + d_o) / 2 of its raceways.
    shaft_speed : float
        Inner-ring angular speed (rad/s), >= 0; the outer ring is fixed.
    contact_angle : float, optional
        Contact angle (rad) in [0, pi/2); default :func:`free_contact_angle`.

    Returns
    -------
    FaultFrequencies
        The frequencies in Hz, with the contact angle and pitch diameter used.

    Raises
    ------
    ModelError
        The shaft speed is negative or not finite, or the contact angle is out of range.

    """
    if not (math.isfinite(shaft_speed) and shaft_speed >= 0.0):
        msg = f'shaft_speed = {shaft_speed!r} rad/s must be a finite, non-negative number.'
        raise ModelError(msg)
    if contact_angle is None:
        contact_angle = free_contact_angle(spec)
    elif not (math.isfinite(contact_angle) and 0.0 <= contact_angle < 0.5 * math.pi):
        msg = f'contact_angle = {contact_angle!r} rad must lie in [0, pi/2).'
        raise ModelError(msg)
    z = spec.rolling_element.count
    d_ball = spec.rolling_element.diameter
    d_pitch = spec.d_pitch
    n = shaft_speed / (2.0 * math.pi)
    gamma = d_ball * math.cos(contact_angle) / d_pitch
    ftf = 0.5 * n * (1.0 - gamma)
    bsf = d_pitch / (2.0 * d_ball) * n * (1.0 - gamma * gamma)
    return FaultFrequencies(
        shaft_hz=n,
        ftf_hz=ftf,
        bpfo_hz=z * ftf,
        bpfi_hz=0.5 * z * n * (1.0 + gamma),
        bsf_hz=bsf,
        bsf2_hz=2.0 * bsf,
        contact_angle=contact_angle,
        d_pitch=d_pitch,
    )


def row_fault_frequencies(spec: BearingSpec, shaft_speed: float,
                          contact_angle: float | None = None) -> tuple[FaultFrequencies, ...]:
    """
    Compute the fault frequencies of every row of a multi-row bearing (paper 3.3).

    The rows of a spec share the single-row geometry (count, ball, raceway sections and the
    magnitude of the free contact angle; the arrangement only mirrors it), so identical rows
    give identical frequencies; the tuple has ``spec.rows`` entries, row 0 first.

    Parameters
    ----------
    spec : BearingSpec
        A validated spec.
    shaft_speed : float
        Inner-ring angular speed (rad/s), >= 0.
    contact_angle : float, optional
        Contact angle (rad) in [0, pi/2), the same for every row; default
        :func:`free_contact_angle`.

    Returns
    -------
    tuple of FaultFrequencies
        One per row.

    """
    one = fault_frequencies(spec, shaft_speed, contact_angle)
    return (one,) * spec.rows
