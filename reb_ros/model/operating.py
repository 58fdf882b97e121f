"""
Operating contact angles: the contact angles of the loaded race contacts at the static start.

A bearing's fault frequencies (paper eqs. 11-13) depend on the contact angle the balls run
at, which the load sets: a deep-groove bearing with clearance runs near 0 deg under a radial
load although its free angle is not 0, and an angular-contact bearing's angle grows with the
axial load (Harris & Kotzalas, *Essential Concepts of Bearing Technology*, 5th ed., ch. 7:
under a thrust load F_a, F_a = Z K_n (B D)^1.5 sin(alpha) (cos(alpha_0) / cos(alpha) - 1)^1.5).
Here the angles are read from the state the run starts from (:func:`initial_state`, the
quasi-static load distribution refined with the kernel's contact geometry), so they follow
every configuration the model has (rows, four-point arches, applied moments) without a formula
per case.

The contact angle beta of a race contact is the angle, from the radial plane and positive
towards +z, of the direction from the groove's curvature centre to the ball centre (the
kernel's eq. 3 geometry, in the ring's frame). The bearing's operating angle is the mean of
|beta| over the loaded contacts weighted by their loads, the balls at the bottom of the load
zone counting most, as they carry the impacts a spectrum shows.

The same start says when a load cannot be carried: a loaded contact beyond its race's window
(the groove is cut away there) means the static solution has the ball over the shoulder, which
the dynamic model cannot continue from; :func:`check_start` refuses it with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np

from ..errors import ModelError
from ..kernels import layout as L
from ..kernels.bodies import quat_to_rot
from ..spec.kinematics import fault_frequencies, free_contact_angle
from ..spec.schema import BearingSpec
from .build import Model, build

__all__ = ['ContactAngles', 'OperatingPoint', 'check_start', 'contact_angles',
           'operating_fault_frequencies', 'operating_point']

#: Loads (N) below this fraction of the largest one do not count as loaded.
LOADED_FRACTION = 1e-9


@dataclass(frozen=True)
class ContactAngles:
    """
    Race contacts of a state: (n_race rows, z) arrays, row c of the race table per column.

    Attributes
    ----------
    sin_beta : ndarray
        sin(beta) of each race contact of each element.
    load : ndarray
        Hertz load K_n delta^1.5 (N), 0 where the contact is open.
    window : ndarray
        (n_race, z, 2): the sines of the race window's lower and upper limit.
    edge : ndarray of bool
        (n_race, z, 2): whether the lower / upper limit is a shoulder edge (not an arch apex).
    """

    sin_beta: np.ndarray
    load: np.ndarray
    window: np.ndarray
    edge: np.ndarray

    @property
    def loaded(self) -> np.ndarray:
        """Mask of the loaded contacts."""
        return _loaded(self.load)

    def operating_angle(self) -> float | None:
        """Load-weighted mean |beta| of the loaded contacts (rad); None when none is loaded."""
        return _weighted_angle(np.arcsin(np.clip(self.sin_beta, -1.0, 1.0)), self.load)


def _loaded(load: np.ndarray) -> np.ndarray:
    """Mask of the contacts whose load is above LOADED_FRACTION of the largest."""
    peak = float(load.max()) if load.size else 0.0
    return load > LOADED_FRACTION * peak if peak > 0.0 else np.zeros_like(load, dtype=bool)


def _weighted_angle(beta: np.ndarray, load: np.ndarray) -> float | None:
    """The operating angle: mean |beta| (rad) of the loaded contacts weighted by their load."""
    mask = _loaded(load)
    if not mask.any():
        return None
    return float(np.average(np.abs(beta[mask]), weights=load[mask]))


def _race_table(model: Model) -> np.ndarray:
    par = model.par
    return par[int(par[L.P_RACE_BASE]):].reshape(-1, L.N_RT)


def contact_angles(model: Model, y: np.ndarray) -> ContactAngles:
    """
    Return the race contacts' angles and loads of a ball bearing's state.

    Parameters
    ----------
    model : Model
        A ball bearing's model (rollers have no point contacts: a ModelError).
    y : ndarray
        A state vector of the model (for instance the static start).

    Returns
    -------
    ContactAngles
        Per race contact of every ball, without defects or shoulder edges (the groove only).

    """
    if model.roller is not None:
        raise ModelError('contact_angles: a roller bearing has line contacts; its contact '
                         'angle is set by its geometry.')
    par = model.par
    rt = _race_table(model)
    n_race, z = model.n_race, model.z
    z_row = z // model.n_row
    r_ball = 0.5 * par[L.P_D]
    sin_beta = np.zeros((n_race, z))
    load = np.zeros((n_race, z))
    window = np.zeros((n_race, z, 2))
    edge = np.zeros((n_race, z, 2), dtype=bool)
    frame = np.empty((1, 3, 3))
    y = np.ascontiguousarray(y, dtype=float)
    for j in range(z):
        ob = (L.B_BALL0 + j) * L.NB
        ball = y[ob + L.S_R:ob + L.S_R + 3]
        for c in range(n_race):
            row = rt[(j // z_row) * n_race + c]
            ring = int(row[L.RT_RING]) * L.NB
            quat_to_rot(y, ring + L.S_Q, frame, 0)
            rot = frame[0]
            local = rot.T @ (ball - y[ring + L.S_R:ring + L.S_R + 3])
            d_rho = math.hypot(local[0], local[1]) - row[L.RT_RC]
            d_z = local[2] - row[L.RT_ZC]
            r_psi = math.hypot(d_rho, d_z)
            delta = r_psi + r_ball - row[L.RT_RG]            # eq. 3
            sin_beta[c, j] = d_z / r_psi
            load[c, j] = row[L.RT_K] * max(delta, 0.0) ** 1.5
            window[c, j] = row[L.RT_WLO], row[L.RT_WHI]
            edge[c, j] = row[L.RT_APLO] < 0.5, row[L.RT_APHI] < 0.5
    return ContactAngles(sin_beta, load, window, edge)


def check_start(model: Model, y: np.ndarray, force: Sequence[float]) -> None:
    """
    Refuse a static start whose loaded balls sit beyond a shoulder of their race.

    Parameters
    ----------
    model : Model
        The bearing's model; roller bearings pass unchecked.
    y : ndarray
        Its static start.
    force : sequence of 3 floats
        The force (N) on the inner ring the start balances, for the message.

    Raises
    ------
    ModelError
        Naming the load, the element, the race, its angle and the window.

    """
    if model.roller is not None:
        return
    angles = contact_angles(model, y)
    lo, hi = angles.window[..., 0], angles.window[..., 1]
    beyond = angles.loaded & (((angles.sin_beta < lo) & angles.edge[..., 0])
                              | ((angles.sin_beta > hi) & angles.edge[..., 1]))
    if not beyond.any():
        return
    c, j = (int(i[0]) for i in np.nonzero(beyond))
    race = L.race_names(model.n_race)[c]
    deg = math.degrees(math.asin(float(np.clip(angles.sin_beta[c, j], -1.0, 1.0))))
    win = [math.degrees(math.asin(float(v))) for v in angles.window[c, j]]
    msg = (f'force={[float(f) for f in force]} N: the static load distribution puts element '
           f'{j} on its {race} race at a contact angle of {deg:.1f} deg, beyond the race '
           f'window [{win[0]:.1f}, {win[1]:.1f}] deg (over the shoulder), so the bearing '
           'cannot carry this load.')
    raise ModelError(msg)


@dataclass(frozen=True)
class OperatingPoint:
    """
    The contact angle a bearing runs at under a load.

    Attributes
    ----------
    contact_angle : float
        Operating contact angle (rad): the load-weighted mean |beta| of the static start's
        loaded contacts (the free angle when none is loaded, and for rollers).
    free_contact_angle : float
        The unloaded geometry's angle (rad), Harris & Kotzalas eq. 2.10.
    loaded_elements : int
        Rolling elements with a loaded race contact (0 for rollers, which are not resolved).
    """

    contact_angle: float
    free_contact_angle: float
    loaded_elements: int


def operating_point(spec: BearingSpec, force: Sequence[float],
                    moment: Sequence[float] = (0.0, 0.0, 0.0)) -> OperatingPoint:
    """
    Solve the static start of ``spec`` under ``force`` and ``moment`` and read its angle.

    Parameters
    ----------
    spec : BearingSpec
        A validated spec.
    force, moment : sequences of 3 floats
        Force (N) and moment (N m) on the inner ring, bearing frame (gravity is added as the
        run adds it).

    Returns
    -------
    OperatingPoint

    Raises
    ------
    ModelError
        The load has no static solution. (Whether a loaded ball sits over a shoulder is the
        run's start's check, :func:`check_start`; two-race bearings are not checked here.)

    """
    free = free_contact_angle(spec)
    if spec.rolling_element.kind != 'ball':
        return OperatingPoint(free, free, 0)
    model = build(spec)
    force = np.asarray(force, dtype=float)
    moment = np.asarray(moment, dtype=float)
    if model.n_race == 2 and not model.flexible:
        beta, load = _centre_line(model, force, moment)
    else:
        from .initial import initial_state     # four-point arches: the kernel's static solve
        angles = contact_angles(model, initial_state(model, force, 0.0, moment=moment))
        beta = np.arcsin(np.clip(angles.sin_beta, -1.0, 1.0))
        load = angles.load
    angle = _weighted_angle(beta, load)
    if angle is None:
        return OperatingPoint(free, free, 0)
    loaded = _loaded(load).reshape(-1, model.z).any(axis=0)
    return OperatingPoint(angle, free, int(loaded.sum()))


def _centre_line(model: Model, force: np.ndarray,
                 moment: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """
    Contact angles (rad) and loads (N) of a two-race ball bearing's quasi-static solution.

    The solution of the static start before its refinement (:mod:`reb_ros.model.initial`:
    Harris & Kotzalas' ball loads along the lines through the two groove centres, the inner
    ring's weight added as the run adds it, the ring posed as the start poses it:
    ``initial.static_ring``), without the kernels, so that a tool that only
    wants frequencies (the monitor, ``reb frequencies``) compiles nothing. The refinement
    moves the loads by a few per cent and the angles far less.
    """
    from .initial import groove_centres, static_ring
    from .start import load_line_azimuth

    par = model.par
    total = force + np.array([0.0, -model.mass[L.B_IN] * par[L.P_G], 0.0])
    z_row = model.z // model.n_row
    psi = load_line_azimuth(total) + 2.0 * math.pi * (np.arange(model.z) % z_row) / z_row
    u, tilt = static_ring(model, total, moment, psi, np.zeros(3))
    ci, co = groove_centres(model, u, psi, None, tilt)
    sep = ci - co
    dist = np.linalg.norm(sep, axis=1)
    free = (par[L.P_RGI] - 0.5 * par[L.P_D]) + (par[L.P_RGO] - 0.5 * par[L.P_D])
    load = model.k_series * np.clip(dist - free, 0.0, None) ** 1.5
    radial = sep[:, 0] * np.cos(psi) + sep[:, 1] * np.sin(psi)
    return np.arctan2(sep[:, 2], radial), load


def operating_fault_frequencies(spec: BearingSpec, shaft_speed: float, force: Sequence[float],
                                moment: Sequence[float] = (0.0, 0.0, 0.0)):
    """
    Return the fault frequencies (paper eqs. 11-13) at the operating contact angle.

    Parameters
    ----------
    spec : BearingSpec
    shaft_speed : float
        Inner-ring speed (rad/s), >= 0.
    force, moment : sequences of 3 floats
        The load on the inner ring (N, N m), as the run applies it.

    Returns
    -------
    tuple of (FaultFrequencies, OperatingPoint)

    """
    point = operating_point(spec, force, moment)
    return fault_frequencies(spec, shaft_speed, point.contact_angle), point
