"""
Simulator: a stepping object in the shape of scipy's ``OdeSolver`` (state, status, counters).

``advance(n)`` runs one compiled call that integrates n output samples and returns a
:class:`~reb_ros.samples.SampleBlock`. Commands (speed and load) are applied at block edges by
replacing the piecewise-linear profiles the kernel reads.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from typing import Sequence

import numpy as np

from ..defaults import FIDELITIES, LOAD, RPM, SAMPLE_RATE_HZ, SPEED_RPM
from ..errors import IntegrationError, ModelError
from ..kernels import layout as L
from ..kernels.imex import advance_imex
from ..kernels.reduced import (
    N_RED,
    N_RP,
    R_IN,
    R_OUT,
    REDUCED_KINDS,
    REDUCED_N_RACE,
    RP_DIC,
    RP_DRC,
    RP_DZC,
    RP_FREE,
    RP_GAMMA,
    RP_KS,
    RP_MI,
    RP_MO,
    RP_N,
    RP_PSI0,
    advance_reduced,
)
from ..kernels.stepper import (
    STATUS_DETACHED,
    STATUS_NONFINITE,
    STATUS_OK,
    advance_rk4,
    evaluate,
)
from ..model.build import Model, build, coupling_frequencies
from ..model.initial import initial_state
from ..samples import SampleBlock
from ..spec.schema import BearingSpec
from .antialias import DecimatingFilter

def reduced_unsupported(spec: BearingSpec) -> str:
    """
    Return why the reduced model cannot describe this bearing ('' when it can).

    The one place that decides: the simulator refuses fidelity=reduced with this reason and
    ``reb_ros.sim.fidelity.available_fidelities`` leaves reduced out.
    """
    kind = spec.rolling_element.kind
    if kind not in REDUCED_KINDS:
        return (f'rolling_element.kind={kind!r}: the reduced model has one radial spring per '
                f'element (balls, cylindrical and needle rollers); a {kind} roller also leans '
                f'on its rib or tilts in its raceways')
    if spec.rows > 1:
        return (f'rows={spec.rows}: the reduced model has one set of groove centres for all '
                f'elements (one row in the bearing plane)')
    if spec.configuration == 'four_point':
        return (f'configuration={spec.configuration!r}: the reduced model describes each ball '
                f'by one series spring between two groove centres (eq. 2), but a gothic arch '
                f'switches between contact pairs with the load ({2 * REDUCED_N_RACE} race '
                f'contacts per ball)')
    return ''


def _finite(name: str, value: float) -> float:
    value = float(value)
    if not math.isfinite(value):
        raise ModelError(f'{name}={value!r} is not a finite number.')
    return value


@dataclass(frozen=True)
class Profile:
    """
    Piecewise-linear time profile: times (s, increasing) and values (rows).

    Held constant before the first and after the last time.
    """

    times: tuple
    values: tuple

    def arrays(self, width: int) -> tuple[np.ndarray, np.ndarray]:
        """Return (times (m,), values (m, width)) as float64 arrays."""
        t = np.asarray(self.times, dtype=float).reshape(-1)
        v = np.asarray(self.values, dtype=float).reshape(len(t), width)
        return t, v


def constant(value, width: int = 1) -> Profile:
    """Return a profile that holds one value forever."""
    return Profile(times=(0.0,), values=(tuple(np.broadcast_to(value, (width,)).tolist()),))


def check_profile(name: str, prof: Profile, width: int) -> None:
    """Raise ModelError naming ``name`` for a malformed profile."""
    t = np.asarray(prof.times, dtype=float)
    v = np.asarray(prof.values, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ModelError(f'{name}: the profile needs at least one time, got {prof.times!r}.')
    if v.size != t.size * width:
        raise ModelError(f'{name}: expected {t.size} rows of {width} values, got shape '
                         f'{v.shape}.')
    if not (np.all(np.isfinite(t)) and np.all(np.isfinite(v))):
        raise ModelError(f'{name}: the profile contains NaN or inf.')
    if np.any(np.diff(t) <= 0.0):
        raise ModelError(f'{name}: profile times {t.tolist()} must increase strictly.')


@dataclass
class Counters:
    """Work counters (like OdeSolver's nfev)."""

    steps: int = 0
    rhs_evaluations: int = 0
    samples: int = 0


@dataclass(frozen=True)
class RunConfig:
    """
    Operating conditions and output settings of a run.

    speed: inner-ring speed profile (rad/s); load: force (N, 3) and moment (N m, 3) on the
    inner ring, bearing frame. sample_rate (Hz) of the outputs. sensor: inner | outer.
    anti_alias: the published acceleration is low-pass filtered from every integrator step
    (flat to 0.4 sample_rate, 80 dB down from the Nyquist frequency on, a delay of
    :data:`reb_ros.sim.antialias.DELAY_SAMPLES` samples: :mod:`reb_ros.sim.antialias`);
    False samples it at the output instants as an ideal sampler (contact modes above the
    Nyquist frequency fold into the band).
    """

    speed: Profile = field(default_factory=lambda: constant(SPEED_RPM * RPM))
    load: Profile = field(default_factory=lambda: constant([0, -LOAD, 0, 0, 0, 0], 6))
    sample_rate: float = float(SAMPLE_RATE_HZ)
    defects: tuple = ()
    sensor: str = 'inner'
    frictionless: bool = False
    drive: str = 'speed'
    static_start: bool = True
    fidelity: str = 'full'            # full (multi-body) | reduced (quasi-static balls)
    anti_alias: bool = True


# RK4 is stable for an undamped oscillator while omega h < 2 sqrt(2) = 2.83; the margin covers
# the contacts' share of the stiffness.
RK4_OMEGA_H = 2.5
# Leapfrog (the imex stepper's explicit part) is stable while omega h < 2; the same margin.
LEAPFROG_OMEGA_H = 1.8


def resolve_method(spec: BearingSpec, fidelity: str, model: Model | None = None) -> str:
    """
    Return the integrator a run uses.

    'reduced' for the reduced fidelity; for the full model solver.method, where 'auto' is
    imex for ball bearings and rk4 for rollers (the roller kernel applies its eq. 6 traction
    explicitly, so it keeps RK4's small step) and for a flexible row coupling too stiff for
    the imex step (RK4's own, smaller step is checked later).
    """
    if fidelity == 'reduced':
        return 'reduced'
    method = spec.solver.method
    rollers = spec.rolling_element.kind != 'ball'
    if method == 'auto':
        if rollers:
            return 'rk4'
        if model is not None and any(
                omega * spec.solver.imex_time_step > LEAPFROG_OMEGA_H
                for omega in coupling_frequencies(model).values()):
            return 'rk4'
        return 'imex'
    if method == 'imex' and rollers:
        raise ModelError(f"solver.method='imex' is for ball bearings: the "
                         f"{spec.rolling_element.kind} roller contacts apply their traction "
                         f"explicitly; use solver.method rk4 or auto.")
    return method


def _check_coupling_step(model: Model, h: float, method: str = 'rk4') -> None:
    """Refuse a flexible row coupling too stiff for the step (it would blow up at once)."""
    limit = LEAPFROG_OMEGA_H if method == 'imex' else RK4_OMEGA_H
    for key, omega in coupling_frequencies(model).items():
        if omega * h > limit:
            raise ModelError(
                f"{key}: its stiffest mode, {omega:.4g} rad/s on the rows' masses, needs an "
                f'{method.upper()} step below {limit / omega:.3g} s, but the step is {h:.4g} s '
                f'(omega h = {omega * h:.3g} > {limit}); lower solver.time_step '
                f'(rk4) or solver.imex_time_step (imex), or the stiffness (row_coupling: '
                f'rigid is the limit of an infinite one).')


# Leapfrog's explicit part: a ring on its contacts (explicit on the ring's side) keeps
# omega h below this, 0.7, a margin under 2 for the lagged damping and for loads above the
# static ones (measured: SKF 51105's 12 g shaft washer failed at omega h = 1.5, passed at 1.2;
# SKF 7205 at 3000 rpm failed at 0.9 of its static estimate, passed at 0.72); a ball, whose
# contacts are implicit in their damping, keeps omega h below 2.6 (1.8 without damping).
IMEX_RING_OMEGA_H = 0.7
IMEX_BALL_OMEGA_H = 2.6
IMEX_BALL_OMEGA_H_UNDAMPED = 1.8


def imex_step_limit(model: Model, y: np.ndarray, sp_t: np.ndarray, sp_v: np.ndarray,
                    ld_t: np.ndarray, ld_v: np.ndarray, vimp: np.ndarray) -> float:
    """
    Return the largest stable imex step (s) from the contact stiffnesses at the state y.

    Each closed Hertz contact has the stiffness dQ/d delta = 1.5 Q / delta; a ball's mode is
    sqrt(sum of its contacts' / m), a free ring's sqrt(sum of all its contacts' / m) (an
    upper bound: it counts every direction).
    """
    m = model
    z, n_race = m.z, m.n_race
    nc = (n_race + 1) * z
    nbody = m.mass.size
    diag = np.zeros(L.n_diag(z, n_race))
    evaluate(0.0, y.copy(), np.zeros_like(y), m.par, m.mass, m.inertia, m.kh, m.ch, m.dmg,
             sp_t, sp_v, ld_t, ld_v, vimp, diag, np.zeros((nbody, 3, 3)),
             np.zeros((nbody, 3)), np.zeros((nbody, 3)), np.zeros((nbody, 3)))
    delta = diag[:n_race * z].reshape(n_race, z)
    load = diag[2 * nc:2 * nc + n_race * z].reshape(n_race, z)
    stiff = np.where(delta > 0.0, 1.5 * load / np.maximum(delta, 1e-30), 0.0)
    rt0, z_row = int(m.par[L.P_RACE_BASE]), int(m.par[L.P_ZROW])
    ring_k = np.zeros(nbody)
    for c in range(n_race):
        for j in range(z):
            row = (j // z_row) * n_race + c
            ring_k[int(m.par[rt0 + row * L.N_RT + L.RT_RING])] += stiff[c, j]
    if m.par[L.P_OFIX] > 0.5:
        ring_k[L.B_OUT] = 0.0                    # held by the rigid housing
    omega_ball = math.sqrt(float((stiff.sum(axis=0) / m.mass[L.B_BALL0:L.B_BALL0 + z]).max()))
    omega_ring = math.sqrt(float((ring_k / m.mass).max()))
    ball_limit = (IMEX_BALL_OMEGA_H if m.par[L.P_CEFAC] > 0.0
                  else IMEX_BALL_OMEGA_H_UNDAMPED)
    limits = [math.inf]
    if omega_ball > 0.0:
        limits.append(ball_limit / omega_ball)
    if omega_ring > 0.0:
        limits.append(IMEX_RING_OMEGA_H / omega_ring)
    return min(limits)


class Simulator:
    """
    The multi-body bearing model advancing in blocks of output samples.

    Parameters
    ----------
    spec : BearingSpec
    config : RunConfig
    """

    def __init__(self, spec: BearingSpec, config: RunConfig = RunConfig(),
                 model: Model | None = None, y0: np.ndarray | None = None) -> None:
        self.spec = spec
        self.config = config
        rate = _finite('sample_rate', config.sample_rate)
        if rate <= 0.0:
            raise ModelError(f'sample_rate={rate!r} Hz must be positive.')
        check_profile('speed', config.speed, 1)
        check_profile('load', config.load, 6)
        self.model = model if model is not None else build(
            spec, tuple(config.defects), sensor=config.sensor,
            frictionless=config.frictionless, drive=config.drive)
        self.sample_dt = 1.0 / rate
        if config.fidelity not in FIDELITIES:
            raise ModelError(f'fidelity={config.fidelity!r} must be one of '
                             f'{", ".join(FIDELITIES)}.')
        self.fidelity = config.fidelity
        self.method = resolve_method(spec, self.fidelity, self.model)
        self._sp_t, self._sp_v = config.speed.arrays(1)
        self._ld_t, self._ld_v = config.load.arrays(6)
        z = self.model.z
        nbody = self.model.mass.size         # 3 + z, plus 3 per extra flexible row
        self.t = 0.0
        self.sample_index = 0
        if y0 is None:
            y0 = initial_state(self.model, self._ld_v[0, :3], float(self._sp_v[0, 0]),
                               static=config.static_start, moment=self._ld_v[0, 3:])
        self.y = np.array(y0, dtype=float)
        if self.fidelity == 'reduced':
            self.y, self._rpar = self._reduced_start(self.y)
            self._loads = np.zeros(z)
        n_race = self.model.n_race
        self.vimp = np.zeros((2, L.n_contacts(z, n_race)))
        self.vimp[0, :] = spec.damping.impact_velocity_floor
        self.diag = np.zeros(L.n_diag(z, n_race))
        self._rot = np.zeros((nbody, 3, 3))
        self._frc = np.zeros((nbody, 3))
        self._mom = np.zeros((nbody, 3))
        self._wg = np.zeros((nbody, 3))
        h_max = {'rk4': spec.solver.time_step, 'imex': spec.solver.imex_time_step,
                 'reduced': spec.solver.reduced_time_step}[self.method]
        #: The imex step's limit from the contact modes at the start (s), None for RK4.
        self.step_limit = None
        if self.method == 'imex':
            self.step_limit = imex_step_limit(self.model, self.y, self._sp_t, self._sp_v,
                                              self._ld_t, self._ld_v, self.vimp)
            h_max = min(h_max, self.step_limit)
        self.n_sub = max(1, int(math.ceil(self.sample_dt / h_max - 1e-9)))
        self.h = self.sample_dt / self.n_sub
        if self.fidelity == 'full':
            _check_coupling_step(self.model, self.h, self.method)
        n = self.y.size
        self._k = [np.zeros(n) for _ in range(5)]
        if self.method == 'imex':
            self._par = self.model.par.copy()
            self._par[L.P_DEFER] = 1.0
            self._par[L.P_VSLIPI] = spec.lubricant.imex_slip_velocity_floor
            self._tc = np.zeros((z, n_race, L.N_TC))
            self._tprev = np.zeros((z, 19))   # last 3 kicks' force, moment; start
            self._w6 = [np.zeros(6) for _ in range(5)]
            self._hm = np.zeros((6, 6))
            self._fc = np.zeros((n_race, 4))
            self._lin = np.zeros((n_race, 8))
            self.newton = np.zeros(3)     # iterations, their maximum, unconverged solves
        self._info = np.zeros(4)
        #: The published acceleration's filter (None: sampled at the output instants).
        self.output_filter = DecimatingFilter(self.n_sub) if config.anti_alias else None
        self.counters = Counters()
        self.status = 'running'

    # ------------------------------------------------------------------ commands
    @property
    def acceleration_delay(self) -> float:
        """Delay (s) of the published acceleration: row k's is the filtered one at t_k - this."""
        f = self.output_filter
        return f.delay * self.sample_dt if f is not None else 0.0

    @property
    def acceleration_filter(self) -> str:
        """Describe the published acceleration's filter (bags: ``reb.acceleration_filter``)."""
        if self.output_filter is None:
            return 'none: sampled at the output instants (RunConfig.anti_alias = False)'
        return self.output_filter.describe(1.0 / self.sample_dt)

    @property
    def integrator(self) -> str:
        """The scheme that advances this run: 'imex' or 'rk4' (the reduced model uses RK4)."""
        return 'rk4' if self.method == 'reduced' else self.method

    @property
    def solver(self) -> str:
        """Describe the integrator and its step (bags: ``reb.solver``)."""
        return f'{self.integrator} h={self.h:.6e} s'

    def speed(self) -> float:
        """Imposed inner-ring speed at the present time (rad/s)."""
        return float(self._profile_now(self._sp_t, self._sp_v)[0])

    def load(self) -> np.ndarray:
        """Imposed force (N, 3) and moment (N m, 3) on the inner ring at the present time."""
        return self._profile_now(self._ld_t, self._ld_v)

    def set_speed(self, omega: float, ramp_time: float = 0.0,
                  max_accel: float | None = None) -> None:
        """
        Ramp the inner-ring speed from its present value to omega (rad/s).

        The ramp lasts ``ramp_time`` (s) or, with ``max_accel`` (rad/s^2), as long as that
        acceleration needs from the present speed (also when a previous ramp is still running).
        """
        omega = _finite('speed', omega)
        now = self._profile_now(self._sp_t, self._sp_v)
        if max_accel is not None:
            max_accel = _finite('max_accel', max_accel)
            if max_accel <= 0.0:
                raise ModelError(f'max_accel={max_accel!r} rad/s^2 must be positive.')
            ramp_time = abs(omega - now[0]) / max_accel
        ramp_time = max(_finite('ramp_time', ramp_time), 0.0)
        if ramp_time > 0.0:
            self._sp_t = np.array([self.t, self.t + ramp_time])
            self._sp_v = np.array([now, [omega]])
        else:
            self._sp_t = np.array([self.t])
            self._sp_v = np.array([[omega]])

    def set_load(self, force: Sequence[float], moment: Sequence[float] = (0.0, 0.0, 0.0),
                 ramp_time: float = 0.0) -> None:
        """Ramp the load on the inner ring to force (N) and moment (N m)."""
        row = np.array([*force, *moment], dtype=float)
        if row.shape != (6,) or not np.all(np.isfinite(row)):
            raise ModelError(f'load={row.tolist()} must be 6 finite numbers (N, N m).')
        now = self._profile_now(self._ld_t, self._ld_v)
        if ramp_time > 0.0:
            self._ld_t = np.array([self.t, self.t + ramp_time])
            self._ld_v = np.array([now, row])
        else:
            self._ld_t = np.array([self.t])
            self._ld_v = row.reshape(1, 6)

    def _profile_now(self, ts: np.ndarray, vs: np.ndarray) -> np.ndarray:
        return np.array([np.interp(self.t, ts, vs[:, c]) for c in range(vs.shape[1])])

    # ------------------------------------------------------------------ stepping
    def _reduced_start(self, y_full: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Reduced state and parameters from the full model's quasi-static start."""
        m = self.model
        reason = reduced_unsupported(self.spec)
        if reason:
            what, why = reason.split(': ', 1)
            raise ModelError(f'{what} with fidelity=reduced: {why}; use fidelity full.')
        rpar = np.zeros(N_RP)
        rpar[RP_KS] = m.k_series
        oc = L.B_CAGE * L.NB
        rpar[RP_PSI0] = 2.0 * math.atan2(y_full[oc + L.S_Q + 3], y_full[oc + L.S_Q])
        rpar[RP_GAMMA] = m.par[L.P_D] * math.cos(m.alpha0) / m.d_pitch
        rpar[RP_DIC] = m.d_pitch - m.par[L.P_D] * math.cos(m.alpha0)
        rpar[RP_MI] = m.mass[L.B_IN]
        rpar[RP_MO] = m.mass[L.B_OUT]
        par, d = m.par, m.par[L.P_D]
        if m.roller is None:
            rpar[RP_DRC] = par[L.P_RCI] - par[L.P_RCO]
            rpar[RP_DZC] = par[L.P_ZCI] - par[L.P_ZCO]
            rpar[RP_FREE] = (par[L.P_RGI] - 0.5 * d) + (par[L.P_RGO] - 0.5 * d)
            rpar[RP_N] = 1.5
        else:
            # Cylindrical and needle rollers: centres G beyond each raceway along the radius,
            # so that the approach of the centres is the raceways' radial approach (to
            # (u / G)^2, below 1e-12 m at G = 1 m); Palmgren's series constant, n = 10/9.
            big = 1.0
            d_i = self.spec.inner_ring.raceway_diameter
            d_o = self.spec.outer_ring.raceway_diameter
            rpar[RP_DRC] = (0.5 * d_i + big) - (0.5 * d_o - big)
            rpar[RP_DZC] = 0.0
            rpar[RP_FREE] = 2.0 * big - d
            rpar[RP_N] = 10.0 / 9.0
        y = np.zeros(N_RED)
        oi, oo = L.B_IN * L.NB, L.B_OUT * L.NB
        y[R_IN:R_IN + 3] = y_full[oi:oi + 3]
        y[R_OUT:R_OUT + 3] = y_full[oo:oo + 3]
        return y, rpar

    def derivative(self) -> np.ndarray:
        """Right-hand side at the present state (also refreshes ``diag``)."""
        dy = np.zeros_like(self.y)
        m = self.model
        evaluate(self.t, self.y.copy(), dy, m.par, m.mass, m.inertia, m.kh, m.ch, m.dmg,
                 self._sp_t, self._sp_v, self._ld_t, self._ld_v, self.vimp, self.diag,
                 self._rot, self._frc, self._mom, self._wg)
        return dy

    def advance(self, n_samples: int) -> SampleBlock:
        """
        Integrate n_samples sample intervals and return their outputs.

        Raises
        ------
        IntegrationError
            If the state becomes non-finite or a deflection exceeds solver.max_penetration;
            the message says when and where. ``partial_block`` on the exception holds the
            samples computed before the failure.
        """
        if self.status != 'running':
            raise IntegrationError(f'The simulator is {self.status}; it cannot advance.',
                                   self.t)
        m = self.model
        z = m.z
        out = np.zeros((n_samples, L.n_out(z, m.n_race)))
        sub = np.zeros((n_samples, self.n_sub, 3))
        k1, k2, k3, k4, ytmp = self._k
        t0 = self.t
        if self.fidelity == 'reduced':
            status = advance_reduced(self.y, t0, self.h, self.n_sub, n_samples,
                                     self.sample_dt, m.par, self._rpar, m.kh, m.ch, m.dmg,
                                     self._sp_t, self._sp_v, self._ld_t, self._ld_v, k1, k2,
                                     k3, k4, ytmp, self._loads, out, sub, self._info)
        elif self.method == 'imex':
            b6, x6, g6, dx, xt = self._w6
            status = advance_imex(self.y, t0, self.h, self.n_sub, n_samples, self.sample_dt,
                                  self._par, m.mass, m.inertia, m.kh, m.ch, m.dmg, self._sp_t,
                                  self._sp_v, self._ld_t, self._ld_v, self.vimp, self.diag,
                                  self._rot, self._frc, self._mom, self._wg, k1, k2, self._tc,
                                  self._tprev, b6, x6, g6, self._hm, self._fc, self._lin, dx,
                                  xt, out, sub, self._info,
                                  self.newton)
        else:
            status = advance_rk4(self.y, t0, self.h, self.n_sub, n_samples, self.sample_dt,
                                 m.par, m.mass, m.inertia, m.kh, m.ch, m.dmg, self._sp_t,
                                 self._sp_v, self._ld_t, self._ld_v, self.vimp, self.diag,
                                 self._rot, self._frc, self._mom, self._wg, k1, k2, k3, k4,
                                 ytmp, out, sub, self._info)
        done = int(self._info[3]) if status != STATUS_OK else n_samples
        self.counters.steps += done * self.n_sub
        self.counters.rhs_evaluations += done * self.n_sub * (1 if self.method == 'imex' else 4)
        self.counters.samples += done
        if self.output_filter is not None:
            if self.output_filter.n_sub != self.n_sub:      # the step was changed: restart
                self.output_filter = DecimatingFilter(self.n_sub)
            out[:done, L.O_ACC:L.O_ACC + 3] = self.output_filter.process(sub[:done])
        block = self._block(t0, out[:done])
        self.sample_index += done
        self.t = self.sample_index * self.sample_dt
        if status != STATUS_OK:
            self.status = 'failed'
            where = self._where(status, int(self._info[2]))
            err = IntegrationError(
                f'Integration failed at t={self._info[1]:.6f} s: {where} '
                f'(step {self.h:.3e} s). The samples before it are kept.',
                float(self._info[1]), where)
            err.partial_block = block
            raise err
        return block

    def _where(self, status: int, index: int) -> str:
        z = self.model.z
        if status == STATUS_DETACHED:
            return ('the rings came apart (centres more than a ball diameter apart): the bearing '
                    'cannot carry this load in this configuration')
        if status == STATUS_NONFINITE and self.fidelity == 'reduced':
            names = ('inner ring',) * 6 + ('outer ring',) * 6 + ('kinematic angles',) * 3
            return f'the reduced state of the {names[index]} became non-finite'
        if status == STATUS_NONFINITE:
            body, off = divmod(index, L.NB)
            names = {L.B_OUT: 'outer ring', L.B_IN: 'inner ring', L.B_CAGE: 'cage'}
            if body >= L.B_BALL0 + z:            # flexible rows' own rings and cages
                row, kind = divmod(body - L.B_BALL0 - z, 3)
                name = f'{names[kind]} of row {row + 1}'
            else:
                name = names.get(body, f'ball {body - L.B_BALL0}')
            return f'the state of the {name} (component {off}) became non-finite'
        kind, j = divmod(index, z)
        names = {'inner': 'inner race', 'outer': 'outer race', 'inner_a': 'inner race arc A',
                 'inner_b': 'inner race arc B', 'outer_a': 'outer race arc A',
                 'outer_b': 'outer race arc B'}
        contact = ([names[r] for r in L.race_names(self.model.n_race)] + ['cage pocket'])[kind]
        if self.model.n_row > 1:
            j = f'{j} (row {j // (z // self.model.n_row)})'
        return (f'ball {j} penetrates the {contact} by more than solver.max_penetration='
                f'{self.spec.solver.max_penetration:g} m')

    def _block(self, t0: float, out: np.ndarray) -> SampleBlock:
        z, n_race = self.model.z, self.model.n_race
        races = out[:, L.O_QIN:L.O_QIN + n_race * z].reshape(-1, n_race, z)
        half = n_race // 2
        return SampleBlock(
            t0=t0, sample_rate=1.0 / self.sample_dt,
            acceleration=out[:, L.O_ACC:L.O_ACC + 3].copy(),
            angular_velocity=out[:, L.O_ANG:L.O_ANG + 3].copy(),
            shaft_speed=out[:, L.O_SHAFT].copy(),
            cage_speed=out[:, L.O_CAGE].copy(),
            ring_position=out[:, L.O_POS:L.O_POS + 3].copy(),
            ring_tilt=out[:, L.O_TILT:L.O_TILT + 4].copy(),
            load_inner=races[:, 0].copy() if n_race == 2 else races[:, :half].sum(axis=1),
            load_outer=races[:, 1].copy() if n_race == 2 else races[:, half:].sum(axis=1),
            drive_torque=out[:, L.O_TAU].copy(),
            fidelity=self.fidelity,
            race_loads=races.copy() if n_race != 2 else None)

