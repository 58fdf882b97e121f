"""
Roller bearing geometry for the kernels (build time): raceways, laminae, flanges, pockets.

Conventions (bearing frame z along the shaft; the meridional plane of a roller holds the axis
and the roller centre, coordinates (rho, z)):

* the roller axis ``a`` = (-sin gamma, cos gamma) points towards the roller's small end (for
  cylindrical, needle and spherical rollers gamma = 0 and a = +z). gamma = alpha_o - alpha_r
  for a tapered roller with cup angle alpha_o (``contact_angle``) and half-angle alpha_r
  (``rolling_element.cone_angle``); its cone raceway is at alpha_i = gamma - alpha_r. All cone
  apices meet on the bearing axis only approximately (the spec gives the mid-length diameters);
  the large roller ends face -z, where the inner ring's rib is (the bearing carries an axial
  force along +z on the inner ring, like the angular-contact ball bearings here);
* raceway normals point from the roller into the ring: outer (cos alpha_o, sin alpha_o),
  inner (-cos alpha_i, -sin alpha_i); each raceway line passes through the spec's raceway
  diameter at the height of the nominal mid-length contact, so the spec's diameters are those
  at the roller's mid-length (catalogue "pitch" geometry) and the play splits equally;
* spherical roller bearings (single row, contact angle 0 here): the outer raceway is a sphere
  of diameter ``outer_ring.raceway_diameter`` about the bearing centre, the inner raceway a
  torus of profile radius ``inner_ring.groove_radius``.

Line-contact stiffness: Palmgren (Harris & Kotzalas, Essential Concepts, eq. 6.50),
delta = 3.84e-5 Q^0.9 / l^0.8 (mm, N), i.e. Q = K_L delta^(10/9), K_L = (1e3 l_mm^0.8 /
3.84e-5)^(10/9) N/m^(10/9) for steel on steel, scaled by E' / E'_steel for other materials
(the law is linear in E' by dimensional analysis).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from ..kernels import layout as L
from ..kernels import roller as R
from ..spec.schema import BearingSpec
from . import hertz
from .solve import root

E_PALMGREN = hertz.effective_modulus(207e9, 0.3, 207e9, 0.3)
LOG_CROWN_K = 0.99        # shape factor of the logarithmic crown (finite drop at the ends)


def palmgren_constant(length: float, e_modulus: float) -> float:
    """K_L of Q = K_L delta^(10/9) for a line contact of effective length ``length`` (m)."""
    l_mm = length * 1e3
    return (1e3 * l_mm ** 0.8 / 3.84e-5) ** (10.0 / 9.0) * e_modulus / E_PALMGREN


@dataclass(frozen=True)
class RollerGeometry:
    """Derived roller-bearing geometry (SI, meridional-plane coordinates)."""

    s_cm: float                  # centre of mass on the axis from the mid-length (m)
    mass: float
    inertia: tuple               # (I_t, I_t, I_axial) about the centre of mass
    block: np.ndarray            # the roller block of par
    k_line: float                # K_L of the whole roller on either raceway (N/m^(10/9))
    # Per row (paper 3.3): roller-axis angle and mid-length centre (rho, z) of its rollers.
    row_gamma: tuple
    row_centre: tuple

    @property
    def gamma(self) -> float:
        """Roller-axis angle to the bearing axis (rad) of row 0 (the others mirror it)."""
        return self.row_gamma[0]

    @property
    def rho_m(self) -> float:
        """Radius of the rollers' mid-length centres (m), the same for every row."""
        return self.row_centre[0][0]


def profile(spec: BearingSpec, s: np.ndarray) -> np.ndarray:
    """Roller radius r(s) (m) at axial coordinates s from the mid-length (Table 2)."""
    re_ = spec.rolling_element
    r = 0.5 * re_.diameter - s * math.tan(re_.cone_angle)
    if re_.profile_radius is not None:
        big = re_.profile_radius
        r = r - (big - np.sqrt(np.maximum(big * big - s * s, 0.0)))
    if re_.crown_drop > 0.0:                       # logarithmic crowning (schema.py)
        u2 = (2.0 * s / re_.length) ** 2
        r = r - re_.crown_drop * np.log(1.0 / (1.0 - LOG_CROWN_K * u2)) / math.log(
            1.0 / (1.0 - LOG_CROWN_K))
    return r


def default_flanges(spec: BearingSpec, ring: str) -> str:
    """Flanges of a ring when the spec leaves them out (see Ring.flanges)."""
    value = getattr(spec, ring).flanges
    if value is not None:
        return value
    kind = spec.rolling_element.kind
    if kind in ('cylindrical', 'needle'):
        return 'both' if ring == 'outer_ring' else 'none'
    if kind == 'tapered':
        return 'minus_z' if ring == 'inner_ring' else 'none'
    return 'none'


def axially_located(spec: BearingSpec) -> bool:
    """
    Whether the flanges locate the inner ring axially in both directions through the rollers.

    Moving the inner ring along +z, its minus_z flange pushes the rollers onto the outer
    ring's plus_z flange (and the converse). Where this does not hold (NU, N, NJ designs, a
    single tapered roller bearing) the shaft is located by another bearing: the model holds
    the inner ring's axial translation, and the holding force is the bearing's axial
    reaction (for a tapered bearing the thrust induced by a radial load).
    """
    if spec.rolling_element.kind == 'tapered':
        return False
    if spec.rolling_element.kind == 'spherical' and spec.rows == 2:
        return True                      # the two rows' opposed contact angles locate it
    sides = {'none': set(), 'both': {'plus_z', 'minus_z'}}
    fi = default_flanges(spec, 'inner_ring')
    fo = default_flanges(spec, 'outer_ring')
    inner = sides.get(fi, {fi})
    outer = sides.get(fo, {fo})
    return ('minus_z' in inner and 'plus_z' in outer) and ('plus_z' in inner
                                                           and 'minus_z' in outer)


def roller_geometry(spec: BearingSpec) -> RollerGeometry:
    """Build the roller block of ``par`` and the roller's mass properties."""
    re_, ir, orr, mat, cage = (spec.rolling_element, spec.inner_ring, spec.outer_ring,
                               spec.material, spec.cage)
    length = re_.length
    r_m = 0.5 * re_.diameter
    alpha_r = re_.cone_angle
    alpha_o = spec.contact_angle if re_.kind == 'tapered' else 0.0
    gamma = alpha_o - alpha_r
    alpha_i = gamma - alpha_r
    a = np.array([-math.sin(gamma), math.cos(gamma)])
    d_i, d_o = ir.raceway_diameter, orr.raceway_diameter
    rho_m = 0.25 * (d_i + d_o)
    p_m = np.array([rho_m, 0.0])

    # Mass properties of the body of revolution (Simpson-exact enough at 401 points).
    s = np.linspace(-0.5 * length, 0.5 * length, 401)
    r = profile(spec, s)
    rho = mat.density
    area = math.pi * r * r
    mass = rho * np.trapezoid(area, s)
    s_cm = float(np.trapezoid(area * s, s) * rho / mass)
    i_ax = rho * np.trapezoid(0.5 * math.pi * r ** 4, s)
    i_t = rho * np.trapezoid(area * (0.25 * r * r + (s - s_cm) ** 2), s)
    if re_.mass is not None:                      # keep the shape, scale to the given mass
        f = re_.mass / mass
        mass, i_ax, i_t = re_.mass, i_ax * f, i_t * f

    e_rr = hertz.effective_modulus(mat.elastic_modulus, mat.poisson_ratio,
                                   mat.elastic_modulus, mat.poisson_ratio)
    k_l = palmgren_constant(length, e_rr)

    def perp_unit(n: np.ndarray) -> np.ndarray:
        v = n - float(n @ a) * a
        return v / np.linalg.norm(v)

    races = []
    row_gamma, row_centre = [gamma], [(rho_m, 0.0)]
    if re_.kind == 'spherical':
        # Outer raceway: one sphere of radius d_o / 2 about the bearing centre for every row.
        # Row r (sign -1 for the row at -z, +1 at +z; one row: +1 at contact angle 0) has its
        # contact line at the angle sigma alpha through the sphere centre, n = (cos a, sigma
        # sin a): the outer contact at (d_o / 2) n, the inner one where that line crosses
        # the inner raceway diameter, rho = d_i / 2; the roller axis is normal to n
        # (gamma = sigma alpha) with its centre half-way between the two contacts; the inner
        # raceway is a torus of profile radius r_g whose centre lies r_g beyond the inner
        # contact along n.
        alpha = spec.contact_angle or 0.0
        signs = (1.0,) if spec.rows == 1 else tuple(-1.0 if r < 0.5 * (spec.rows - 1) else 1.0
                                                    for r in range(spec.rows))
        row_gamma, row_centre = [], []
        for sigma in signs:
            n = np.array([math.cos(alpha), sigma * math.sin(alpha)])
            x_o = 0.5 * d_o * n
            x_i = 0.5 * d_i / math.cos(alpha) * n
            c_i = x_i + ir.groove_radius * n
            races.append((1.0, c_i[0], c_i[1], ir.groove_radius, 0.0, k_l))
            races.append((1.0, 0.0, 0.0, 0.5 * d_o, 0.0, k_l))
            row_gamma.append(sigma * alpha)
            mid = 0.5 * (x_i + x_o)
            row_centre.append((float(mid[0]), float(mid[1])))
    else:
        n_i = np.array([-math.cos(alpha_i), -math.sin(alpha_i)])
        n_o = np.array([math.cos(alpha_o), math.sin(alpha_o)])
        x_i = p_m + r_m * perp_unit(n_i)
        x_o = p_m + r_m * perp_unit(n_o)
        races.append((0.0, 0.5 * d_i, x_i[1], n_i[0], n_i[1], k_l))
        races.append((0.0, 0.5 * d_o, x_o[1], n_o[0], n_o[1], k_l))

    flanges = []
    r_e = re_.end_radius if re_.end_radius is not None else re_.diameter
    for ring_name, body in (('inner_ring', L.B_IN), ('outer_ring', L.B_OUT)):
        ring = getattr(spec, ring_name)
        value = default_flanges(spec, ring_name)
        sides = {'none': (), 'both': (1.0, -1.0), 'plus_z': (1.0,), 'minus_z': (-1.0,)}[value]
        for e in sides:
            n_f = e * a                                   # from the roller end into the flange
            x0 = p_m + e * (0.5 * length + 0.5 * ring.flange_clearance) * a
            # The roller end is a sphere of radius r_e whose pole is the end-face centre: its
            # centre lies r_e inside the roller on the axis (smooth under tilt and skew).
            s_centre = e * (0.5 * length - r_e)
            flanges.append((float(body), s_centre - s_cm, x0[0], x0[1], n_f[0], n_f[1], r_e))
    k_flange = hertz.point_contact(1.0 / r_e, 1.0 / r_e, 0.0, 0.0, e_rr).k_n

    n_lam = spec.solver.roller_slices
    n_row = len(row_gamma)
    block = np.zeros(R.roller_block_size(n_lam, len(flanges), n_row))
    lam0 = R.R_RACE + 2 * n_row * R.N_RACE_F
    block[R.R_LAMOFF] = lam0
    block[R.R_NLAM] = n_lam
    lub = spec.lubricant
    block[R.R_TA] = lub.traction_a
    block[R.R_TB] = lub.traction_b
    block[R.R_TC] = lub.traction_c
    block[R.R_TD] = lub.traction_d
    block[R.R_NFL] = len(flanges)
    block[R.R_PW] = 0.5 * cage.pocket_clearance
    e_rc = hertz.effective_modulus(mat.elastic_modulus, mat.poisson_ratio,
                                   cage.elastic_modulus, cage.poisson_ratio)
    block[R.R_PK] = palmgren_constant(0.5 * length, e_rc)
    sp = np.array([0.35 * length, -0.35 * length])
    rp = profile(spec, sp)
    block[R.R_PS1], block[R.R_PS2] = sp - s_cm
    block[R.R_PR1], block[R.R_PR2] = rp
    block[R.R_FLK] = k_flange
    for k, race in enumerate(races):
        block[R.R_RACE + k * R.N_RACE_F:R.R_RACE + (k + 1) * R.N_RACE_F] = race
    w = length / n_lam
    s_k = -0.5 * length + (np.arange(n_lam) + 0.5) * w
    r_k = profile(spec, s_k)
    for k in range(n_lam):
        o = lam0 + k * R.N_LAM_F
        block[o:o + 3] = (s_k[k] - s_cm, r_k[k], 1.0 / n_lam)
    fo = lam0 + R.N_LAM_F * n_lam
    for f, fl in enumerate(flanges):
        block[fo + f * R.N_FLANGE_F:fo + (f + 1) * R.N_FLANGE_F] = fl
    return RollerGeometry(s_cm=s_cm, mass=float(mass),
                          inertia=(float(i_t), float(i_t), float(i_ax)), block=block, k_line=k_l,
                          row_gamma=tuple(row_gamma), row_centre=tuple(row_centre))


def roller_quaternion(psi: float, gamma: float) -> tuple:
    """Orientation of a roller at azimuth psi: body z along its axis, tilted by gamma."""
    # Rotation about the tangential direction t = (-sin psi, cos psi, 0) by -gamma takes +z
    # to (-sin gamma e_rho + cos gamma e_z), the axis a.
    h = -0.5 * gamma
    return (math.cos(h), -math.sin(h) * math.sin(psi), math.sin(h) * math.cos(psi), 0.0)


def _rot(q) -> np.ndarray:
    w, x, y, z = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def roller_initial_state(model, force: np.ndarray, omega: float, load_azimuth: float,
                         static: bool = True) -> np.ndarray:
    """
    Return the state at t = 0 for a roller bearing.

    Rollers on their nominal circle (roller 0 on the line of the radial load), kinematic
    (no-slip) velocities, then the static equilibrium of the frictionless kernel right-hand
    side itself (inner-ring translation, every roller's
    radial and axial position and, for tapered rollers, its tilt about the tangential axis).
    Unloaded rollers are held at their place by a weak spring (pass 1), which pass 2 removes
    from the rollers that carry load on both raceways.
    """
    from ..kernels.state import Commands, scratch
    from ..kernels.stepper import evaluate

    geo = model.roller
    par = model.par
    z = model.z
    z_row = int(par[L.P_ZROW])
    rows = np.arange(z) // z_row                     # row of each roller (paper 3.3)
    psi = load_azimuth + 2.0 * math.pi * (np.arange(z) % z_row) / z_row
    gam = np.array([geo.row_gamma[r] for r in rows])  # roller-axis angle of each roller
    gamma = geo.gamma
    d = par[L.P_D]
    r_m = 0.5 * d
    y = np.zeros(L.NB * (3 + z))
    for b in range(3 + z):
        y[b * L.NB + L.S_Q] = 1.0
    total = np.asarray(force, dtype=float) + np.array([0.0, -model.mass[L.B_IN] * par[L.P_G],
                                                       0.0])
    from .housing import static_offsets

    u_outer = static_offsets(model, total)[0]
    oi, oo, oc = L.B_IN * L.NB, L.B_OUT * L.NB, L.B_CAGE * L.NB
    y[oi + L.S_R:oi + L.S_R + 3] = u_outer
    y[oo + L.S_R:oo + L.S_R + 3] = u_outer
    y[oi + L.S_W + 2] = omega
    r_i = geo.rho_m - r_m * math.cos(gamma)          # inner contact radius at mid-length
    r_o = geo.rho_m + r_m * math.cos(gamma)
    omega_cage = omega * r_i / (r_i + r_o)
    omega_roll = -(omega - omega_cage) * r_i / r_m
    y[oc + L.S_Q] = math.cos(0.5 * load_azimuth)
    y[oc + L.S_Q + 3] = math.sin(0.5 * load_azimuth)
    y[oc + L.S_W + 2] = omega_cage
    if par[L.P_GUIDE] == L.B_OUT:
        y[oc + L.S_R:oc + L.S_R + 3] = u_outer
    for j in range(z):
        ob = (L.B_BALL0 + j) * L.NB
        a_r, a_z = -math.sin(gam[j]), math.cos(gam[j])
        c_rho, c_z = geo.row_centre[rows[j]]
        centre_rz = np.array([c_rho + geo.s_cm * a_r, c_z + geo.s_cm * a_z])
        e_rho = np.array([math.cos(psi[j]), math.sin(psi[j]), 0.0])
        p = centre_rz[0] * e_rho + np.array([0.0, 0.0, centre_rz[1]]) + u_outer
        q = roller_quaternion(psi[j], gam[j])
        y[ob + L.S_R:ob + L.S_R + 3] = p
        y[ob + L.S_Q:ob + L.S_Q + 4] = q
        y[ob + L.S_V] = -omega_cage * p[1]
        y[ob + L.S_V + 1] = omega_cage * p[0]
        w_glob = omega_cage * np.array([0.0, 0.0, 1.0]) + omega_roll * (
            a_r * e_rho + np.array([0.0, 0.0, a_z]))
        y[ob + L.S_W:ob + L.S_W + 3] = _rot(q).T @ w_glob
    if not static:
        return y

    spar = par.copy()
    spar[L.P_FRIC] = 0.0
    spar[L.P_CEFAC] = 0.0
    spar[L.P_PFAC] = 0.0
    spar[L.P_MAXPEN] = np.inf
    spar[L.P_HOUSING] = 0.0                 # the bearing's bodies only
    nbody = 3 + z
    vimp = np.zeros((L.N_VI, L.n_contacts(z)))
    vimp[L.VI_V] = par[L.P_VIMP]
    work = scratch(nbody, vimp, np.zeros(L.n_diag(z)))
    diag = work.diag
    arrays = model.arrays(spar)
    ld_v = np.concatenate([np.asarray(force, dtype=float), np.zeros(3)]).reshape(1, 6)
    commands = Commands(np.zeros(1), np.zeros((1, 1)), np.zeros(1), ld_v)
    base = y.copy()
    for b in range(nbody):
        base[b * L.NB + L.S_V:b * L.NB + L.S_V + 6] = 0.0
    dy = np.zeros_like(base)
    tilt = model.par[L.P_RBASE] > 0 and abs(gamma) > 0.0
    per = 3 if tilt else 2
    scale = 1e-6
    f_scale = max(float(np.linalg.norm(force)), 1.0)
    # Unloaded rollers have no stiffness in the static problem: a spring of 1 % of the load
    # scale per micrometre ties them to the inner ring (pass 1); later passes lower it to zero
    # on the rollers that carry load on both raceways, so their equilibrium is exact.
    k_reg = np.full(z, 1e-2 * f_scale / scale)
    e_rhos = [np.array([math.cos(p_), math.sin(p_), 0.0]) for p_ in psi]

    # A held axial translation (P_ZHOLD) is no unknown: its force is the holding reaction.
    ring_dofs = [0, 1] if par[L.P_ZHOLD] > 0.5 else [0, 1, 2]

    def state(x):
        s = base.copy()
        s[oi:oi + 3] += np.asarray(x[:3]) * scale
        for j in range(z):
            ob = (L.B_BALL0 + j) * L.NB
            k0 = 3 + per * j
            s[ob:ob + 3] += (x[k0] * e_rhos[j] + x[k0 + 1] * np.array([0.0, 0.0, 1.0])) * scale
            if tilt:
                q = roller_quaternion(psi[j], gam[j] + x[k0 + 2] * 1e-3)
                s[ob + L.S_Q:ob + L.S_Q + 4] = q
        return s

    def residual(x):
        s = state(x)
        evaluate(0.0, s, dy, arrays, commands, work)
        r = [model.mass[L.B_IN] * dy[oi + L.S_V + k] for k in ring_dofs]
        if len(ring_dofs) == 2:
            r.append(x[2])                     # keeps the held translation at zero
        for j in range(z):
            b = L.B_BALL0 + j
            k0 = 3 + per * j
            f = work.frc[b]
            # The holding spring is anchored to the inner ring (an unloaded roller follows
            # it; anchored to its start it would press on the ring's flanges).
            anchor_r = float(np.asarray(x[:3]) @ e_rhos[j])
            r.append(float(f @ e_rhos[j]) - k_reg[j] * (x[k0] - anchor_r) * scale)
            r.append(float(f[2]) - k_reg[j] * (x[k0 + 1] - x[2]) * scale)
            if tilt:
                t = np.array([-e_rhos[j][1], e_rhos[j][0], 0.0])
                r.append(float(work.mom[b] @ t) / (0.5 * d) - k_reg[j] * x[k0 + 2] * scale)
        return np.asarray(r) / f_scale

    x = np.zeros(3 + per * z)
    # Start from the approach of the most loaded roller, Q_max = 4.08 F_r / (Z cos alpha) for
    # line contact (Harris & Kotzalas, Essential Concepts, eq. 7.26a): a 10/9 law has no
    # stiffness at zero deflection, so Newton cannot start from the unloaded state.
    f_rad = np.array([total[0], total[1], 0.0])
    if np.linalg.norm(f_rad) > 0.0:
        alpha = geo.gamma
        q_max = 4.08 * float(np.linalg.norm(f_rad)) / (z * math.cos(alpha))
        u0 = (q_max / model.k_series) ** 0.9 / max(math.cos(alpha), 0.5)
        x[:3] = f_rad / np.linalg.norm(f_rad) * u0 / scale
        if len(ring_dofs) == 3 and abs(float(total[2])) > 0.0:
            # Axial approach of a bearing with contact angle alpha: about u0 (F_a / F_r) /
            # tan(alpha) (the same contact approach along the contact line).
            t_a = max(math.tan(abs(alpha)), 0.05)
            x[2] = u0 * float(total[2]) / float(np.linalg.norm(f_rad)) / t_a / scale
        for j in range(z):                     # rollers half-way between the rings
            x[3 + per * j] = 0.5 * float(x[:3] @ e_rhos[j])
    solved = False
    k_full = k_reg[0]
    # Continuation: the holding spring of the rollers that carry load on both raceways is
    # lowered step by step to zero (a direct jump from the held solution can stall).
    for factor in (1.0, 1e-2, 1e-4, 0.0):
        if solved:
            residual(x)                        # diag of the last solution
            loaded = (diag[6 * z:7 * z] > 0.0) & (diag[7 * z:8 * z] > 0.0)
            k_reg[loaded] = factor * k_full
        sol = root(residual, x, xtol=1e-13)
        if np.max(np.abs(residual(sol.x))) > 1e-6:
            from scipy.optimize import root as scipy_root

            sol = scipy_root(residual, sol.x, method='lm',
                             options={'xtol': 1e-15, 'ftol': 1e-15})
        # 1e-6 of the load: far below the loads the dynamic run resolves.
        if not np.all(np.isfinite(sol.x)) or np.max(np.abs(residual(sol.x))) > 1e-6:
            break                              # keep the previous pass (or the nominal start)
        x, solved = sol.x, True
    if not solved:
        return y
    out = state(x)
    for b in range(nbody):                     # restore the kinematic velocities
        out[b * L.NB + L.S_V:b * L.NB + L.S_V + 6] = y[b * L.NB + L.S_V:b * L.NB + L.S_V + 6]
    # The body-frame angular velocity of a re-tilted roller: recompute from the global one.
    if tilt:
        for j in range(z):
            ob = (L.B_BALL0 + j) * L.NB
            w_glob = _rot(y[ob + L.S_Q:ob + L.S_Q + 4]) @ y[ob + L.S_W:ob + L.S_W + 3]
            out[ob + L.S_W:ob + L.S_W + 3] = _rot(out[ob + L.S_Q:ob + L.S_Q + 4]).T @ w_glob
    return out
