"""
Integrators of the simulator: one stepper object per method, in the shape of scipy's OdeSolver.

A stepper owns its work arrays, its step (``h``, ``n_sub`` steps per output sample), its
counters and its status; ``advance(y, t0, n_samples, commands)`` runs one compiled kernel call
over n_samples output samples and returns a :class:`StepResult`. The simulator picks the class
from :data:`STEPPERS` by its method and delegates to it:

* :class:`ImexStepper`: the full model, leapfrog with the ball-race contacts implicit per ball
  (:mod:`reb_ros.kernels.imex`); counts Newton iterations;
* :class:`Rk4Stepper`: the full model, classical RK4 (:mod:`reb_ros.kernels.stepper`);
* :class:`ReducedStepper`: the reduced model, RK4 on 15 states, 21 with a housing body
  (:mod:`reb_ros.kernels.reduced`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from ..errors import ModelError
from ..kernels import layout as L
from ..kernels import state
from ..kernels.imex import advance_imex
from ..kernels.reduced import REDUCED_KINDS, REDUCED_N_RACE, advance_reduced, rhs_reduced
from ..kernels.state import (
    Block,
    Commands,
    ModelArrays,
    Output,
    ReducedArrays,
    Rk4Stages,
    Scratch,
    imex_work,
    rk4_stages,
    scratch,
)
from ..kernels.stepper import (
    STATUS_DETACHED,
    STATUS_NONFINITE,
    STATUS_OK,
    advance_rk4,
    evaluate,
)
from ..model.build import Model, coupling_frequencies
from ..model.housing import housing_modes
from ..model.solve import root
from ..spec.schema import BearingSpec

# RK4 is stable for an undamped oscillator while omega h < 2 sqrt(2) = 2.83; the margin covers
# the contacts' share of the stiffness.
RK4_OMEGA_H = 2.5
# Leapfrog (the imex stepper's explicit part) is stable while omega h < 2; the same margin.
LEAPFROG_OMEGA_H = 1.8

# Leapfrog's explicit part: a ring on its contacts (explicit on the ring's side) keeps
# omega h below this, 0.7, a margin under 2 for the lagged damping and for loads above the
# static ones (measured: SKF 51105's 12 g shaft washer failed at omega h = 1.5, passed at 1.2;
# SKF 7205 at 3000 rpm failed at 0.9 of its static estimate, passed at 0.72); a ball, whose
# contacts are implicit in their damping, keeps omega h below 2.6 (1.8 without damping).
IMEX_RING_OMEGA_H = 0.7
IMEX_BALL_OMEGA_H = 2.6
IMEX_BALL_OMEGA_H_UNDAMPED = 1.8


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


def check_coupling_step(model: Model, h: float, method: str, limit: float) -> None:
    """Refuse a flexible row coupling too stiff for the step (it would blow up at once)."""
    for key, omega in coupling_frequencies(model).items():
        if omega * h > limit:
            raise ModelError(
                f"{key}: its stiffest mode, {omega:.4g} rad/s on the rows' masses, needs an "
                f'{method.upper()} step below {limit / omega:.3g} s, but the step is {h:.4g} s '
                f'(omega h = {omega * h:.3g} > {limit}); lower solver.time_step '
                f'(rk4) or solver.imex_time_step (imex), or the stiffness (row_coupling: '
                f'rigid is the limit of an infinite one).')


def ring_omega(model: Model, ring_k: np.ndarray) -> float:
    """
    Return the highest ring mode (rad/s) for the contact stiffness on each body (ring_k).

    sqrt(max_b ring_k_b / m_b); with a housing body the outer ring and the housing also get
    the housing system's highest mode squared (:func:`housing_modes`: their springs K_h,
    K_g), an upper bound of the coupled mode (the stiffnesses over the masses add).
    """
    ratio = ring_k / model.mass
    modes = housing_modes(model)
    if modes.size:
        ratio[L.B_OUT] += modes[-1] ** 2
        ratio[int(model.par[L.P_HOUSING])] += modes[-1] ** 2   # B_OUT again if fitted
    return math.sqrt(float(ratio.max()))


def check_housing_step(model: Model, h: float, method: str, limit: float) -> None:
    """Refuse a housing body too stiff for the step (it would blow up at once)."""
    modes = housing_modes(model)
    if modes.size and modes[-1] * h > limit:
        raise ModelError(
            f'housing.stiffness / housing.ground_stiffness: the housing\'s stiffest mode, '
            f'{modes[-1]:.4g} rad/s on the ring\'s and the housing\'s masses, needs an '
            f'{method.upper()} step below {limit / modes[-1]:.3g} s, but the step is {h:.4g} s; '
            f'lower the step or the stiffness.')


def imex_step_limit(model: Model, y: np.ndarray, commands: Commands,
                    vimp: np.ndarray) -> float:
    """
    Return the largest stable imex step (s) from the contact stiffnesses at the state y.

    Each closed Hertz contact has the stiffness dQ/d delta = 1.5 Q / delta; a ball's mode is
    sqrt(sum of its contacts' / m), a free ring's sqrt(sum of all its contacts' / m) (an
    upper bound: it counts every direction).
    """
    m = model
    z, n_race = m.z, m.n_race
    nc = L.n_contacts(z, n_race)
    nbody = m.mass.size
    work = scratch(nbody, vimp, np.zeros(L.n_diag(z, n_race)))
    evaluate(0.0, y.copy(), np.zeros_like(y), m.arrays(), commands, work)
    diag = work.diag
    delta = diag[L.DG_DELTA * nc:L.DG_DELTA * nc + n_race * z].reshape(n_race, z)
    load = diag[L.DG_LOAD * nc:L.DG_LOAD * nc + n_race * z].reshape(n_race, z)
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
    omega_ring = ring_omega(m, ring_k)
    ball_limit = (IMEX_BALL_OMEGA_H if m.par[L.P_CEFAC] > 0.0
                  else IMEX_BALL_OMEGA_H_UNDAMPED)
    limits = [math.inf]
    if omega_ball > 0.0:
        limits.append(ball_limit / omega_ball)
    if omega_ring > 0.0:
        limits.append(IMEX_RING_OMEGA_H / omega_ring)
    return min(limits)


@dataclass
class Counters:
    """Work counters (like OdeSolver's nfev)."""

    steps: int = 0
    rhs_evaluations: int = 0
    samples: int = 0


@dataclass
class ImexCounters(Counters):
    """The imex stepper's counters: the per-ball Newton solves too."""

    newton_iterations: int = 0
    newton_max: int = 0               # the largest single solve
    newton_unconverged: int = 0       # solves that reached MAX_NEWTON iterations


@dataclass(frozen=True)
class StepResult:
    """One kernel call: status (kernels.stepper STATUS_*), rows done, outputs, failure data."""

    status: int
    done: int
    out: np.ndarray                   # (n_samples, n_out) output rows (layout.O_*)
    sub: np.ndarray                   # (n_samples, n_sub, 3) sensor acceleration per step
    t_fail: float                     # time of the failure (s), 0 if none
    where: int                        # contact or state index of the failure, -1 if none


class Stepper:
    """
    Base of the steppers: the step, the work counters, the status and the kernel call.

    Parameters
    ----------
    spec : BearingSpec
    model : Model
    y : ndarray, the full model's start (13 numbers per body)
    sample_dt : float, output sample interval (s)
    commands : Commands, the speed and load profiles at the start
    vimp, diag : the simulator's contact arrays (layout.n_contacts, layout.n_diag), shared

    Attributes
    ----------
    h : float, the step (s); n_sub : int, steps per output sample; counters : Counters;
    status : 'running' or 'failed'.
    """

    method = ''                       # solver.method / fidelity name
    integrator = ''                   # the scheme
    rhs_per_step = 1                  # right-hand-side evaluations per step
    omega_h_limit = RK4_OMEGA_H       # stability limit of omega h (flexible row coupling)

    def __init__(self, spec: BearingSpec, model: Model, y: np.ndarray, sample_dt: float,
                 commands: Commands, vimp: np.ndarray, diag: np.ndarray) -> None:
        self.spec = spec
        self.model = model
        self.sample_dt = sample_dt
        self.vimp = vimp
        self.diag = diag
        self.step_limit: float | None = None
        self.counters = self._new_counters()
        self.status = 'running'
        self.set_step(self.max_step(y, commands))
        self._allocate(y)

    def set_defect_count(self, n: int) -> None:
        """Tell the kernel's parameters (a copy of the model's where it has one) n defects."""
        self.arrays.par[L.P_NDMG] = n

    def _allocate(self, y: np.ndarray) -> None:
        """Make the kernel's arrays for the start y (after the step is set)."""

    def _new_counters(self) -> Counters:
        return Counters()

    def max_step(self, y: np.ndarray, commands: Commands) -> float:
        """Return the largest step (s) this integrator may take on the model."""
        raise NotImplementedError

    #: The stepper's attributes whose arrays a kernel call changes (work arrays, stages, the
    #: Newton starts): :meth:`snapshot` copies them so that a block can be rerun (a failed
    #: block leaves non-finite Newton starts behind). The Newton counters count work done.
    _WORK = ('vimp', 'diag', 'work', 'imex', 'stages')

    def snapshot(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Copies of every array the kernel changes, to put back with :meth:`restore`."""
        out = []
        for name in self._WORK:
            value = getattr(self, name, None)
            if isinstance(value, np.ndarray):
                out.append((value, value.copy()))
            elif value is not None:                      # a NamedTuple of arrays
                out += [(a, a.copy()) for field, a in zip(value._fields, value)
                        if field != 'newton' and isinstance(a, np.ndarray)]
        return out

    @staticmethod
    def restore(snap: list[tuple[np.ndarray, np.ndarray]]) -> None:
        """Put back the arrays :meth:`snapshot` copied, in place."""
        for array, copy in snap:
            array[...] = copy

    def set_step(self, h_max: float) -> None:
        """Divide the sample interval into the fewest equal steps no longer than h_max."""
        self.n_sub = max(1, int(math.ceil(self.sample_dt / h_max - 1e-9)))
        self.h = self.sample_dt / self.n_sub

    def state(self, y_full: np.ndarray) -> np.ndarray:
        """Return the state this stepper integrates, from the full model's start."""
        return np.array(y_full, dtype=float)

    def angles(self, y: np.ndarray) -> tuple[float, float]:
        """
        The inner ring's and the cage's angles about z (rad, modulo 2 pi) at the state y.

        The twist about z of each body's orientation quaternion (its swing-twist
        decomposition), 2 atan2(q_z, q_w): the spin angle also when the body tilts.
        """
        oi, oc = L.B_IN * L.NB + L.S_Q, L.B_CAGE * L.NB + L.S_Q
        return (2.0 * math.atan2(y[oi + 3], y[oi]), 2.0 * math.atan2(y[oc + 3], y[oc]))

    def _call(self, y: np.ndarray, block: Block, commands: Commands, output: Output) -> int:
        """Run the kernel over the block; return its status."""
        raise NotImplementedError

    def _count(self, done: int) -> None:
        c = self.counters
        c.steps += done * self.n_sub
        c.rhs_evaluations += done * self.n_sub * self.rhs_per_step
        c.samples += done

    def advance(self, y: np.ndarray, t0: float, n_samples: int,
                commands: Commands) -> StepResult:
        """Integrate y in place over n_samples sample intervals from t0."""
        m = self.model
        out = state.output(n_samples, L.n_out(m.z, m.n_race), self.n_sub)
        block = Block(float(t0), self.h, self.n_sub, n_samples, self.sample_dt)
        status = int(self._call(y, block, commands, out))
        info = out.info
        done = int(info[L.INFO_ROWS]) if status != STATUS_OK else n_samples
        self._count(done)
        if status != STATUS_OK:
            self.status = 'failed'
        return StepResult(status=status, done=done, out=out.out, sub=out.sub,
                          t_fail=float(info[L.INFO_TIME]), where=int(info[L.INFO_WHERE]))

    def where(self, status: int, index: int) -> str:
        """Describe a failure of the full model (status, contact or state index)."""
        z = self.model.z
        if status == STATUS_DETACHED:
            return ('the rings came apart (centres more than a ball diameter apart): the bearing '
                    'cannot carry this load in this configuration')
        if status == STATUS_NONFINITE:
            body, off = divmod(index, L.NB)
            names = {L.B_OUT: 'outer ring', L.B_IN: 'inner ring', L.B_CAGE: 'cage'}
            if body == int(self.model.par[L.P_HOUSING]) > 0:
                name = 'housing'
            elif body >= L.B_BALL0 + z:            # flexible rows' own rings and cages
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


class _FullStepper(Stepper):
    """A stepper of the full multi-body model: the right-hand side's scratch arrays."""

    def _allocate(self, y: np.ndarray) -> None:
        model = self.model
        check_coupling_step(model, self.h, self.integrator, self.omega_h_limit)
        check_housing_step(model, self.h, self.integrator, self.omega_h_limit)
        self.arrays: ModelArrays = model.arrays(self._par())
        self.work: Scratch = scratch(model.mass.size, self.vimp, self.diag,
                                     self._traction_table())

    def _par(self) -> np.ndarray | None:
        """The parameter vector the kernels read (None: the model's own)."""
        return None

    def _traction_table(self) -> np.ndarray | None:
        """The deferred-traction table of the right-hand side (None: not used)."""
        return None


class Rk4Stepper(_FullStepper):
    """Classical RK4 at solver.time_step over the full model, traction explicit."""

    method = 'rk4'
    integrator = 'rk4'
    rhs_per_step = 4
    omega_h_limit = RK4_OMEGA_H

    def _allocate(self, y: np.ndarray) -> None:
        super()._allocate(y)
        self.stages: Rk4Stages = rk4_stages(y.size)

    def max_step(self, y: np.ndarray, commands: Commands) -> float:
        return self.spec.solver.time_step

    def _call(self, y, block, commands, output):
        return advance_rk4(y, block, self.arrays, commands, self.work, self.stages, output)


class NewtonStepper(_FullStepper):
    """
    Base of the imex steppers: leapfrog with each rolling element's race contacts implicit.

    The step is the smaller of the spec's maximum (:meth:`step_setting`) and the contact
    modes' limit at the start (``step_limit``, :meth:`contact_step_limit`); the counters
    include the per-element Newton solves (:class:`ImexCounters`, from ``self.imex.newton``).
    """

    method = 'imex'
    integrator = 'imex'
    rhs_per_step = 1
    omega_h_limit = LEAPFROG_OMEGA_H

    def step_setting(self) -> float:
        """The spec's largest step of this integrator (s)."""
        raise NotImplementedError

    def contact_step_limit(self, y: np.ndarray, commands: Commands) -> float:
        """The largest stable step (s) from the contact stiffnesses at the state y."""
        raise NotImplementedError

    def _new_counters(self) -> ImexCounters:
        return ImexCounters()

    def max_step(self, y: np.ndarray, commands: Commands) -> float:
        #: The step's limit from the contact modes at the start (s).
        self.step_limit = self.contact_step_limit(y, commands)
        return min(self.step_setting(), self.step_limit)

    def _count(self, done: int) -> None:
        super()._count(done)
        newton, c = self.imex.newton, self.counters
        c.newton_iterations = int(newton[L.NW_ITER])
        c.newton_max = int(newton[L.NW_MAX])
        c.newton_unconverged = int(newton[L.NW_UNCONV])


class ImexStepper(NewtonStepper):
    """Imex for ball bearings: each ball's race contacts implicit, at solver.imex_time_step."""

    def _par(self) -> np.ndarray:
        # The ball-race traction goes to the traction table for the implicit solve.
        par = self.model.par.copy()
        par[L.P_DEFER] = 1.0
        par[L.P_VSLIPI] = self.spec.lubricant.imex_slip_velocity_floor
        return par

    def _traction_table(self) -> np.ndarray:
        return np.zeros((self.model.z, self.model.n_race, L.N_TC))

    def _allocate(self, y: np.ndarray) -> None:
        super()._allocate(y)
        self.imex = imex_work(y.size, self.model.z, self.model.n_race)

    def step_setting(self) -> float:
        return self.spec.solver.imex_time_step

    def contact_step_limit(self, y: np.ndarray, commands: Commands) -> float:
        return imex_step_limit(self.model, y, commands, self.vimp)

    def _call(self, y, block, commands, output):
        return advance_imex(y, block, self.arrays, commands, self.work, self.imex, output)


class ReducedStepper(Stepper):
    """
    The reduced model (quasi-static balls on their kinematics), RK4 at solver.reduced_time_step.

    Its state (layout.R_*, 15 numbers) and parameters (layout.RP_*) are made from the full
    model's quasi-static start (:meth:`state`).
    """

    method = 'reduced'
    integrator = 'rk4'
    rhs_per_step = 4

    def __init__(self, spec: BearingSpec, model: Model, y: np.ndarray, sample_dt: float,
                 commands: Commands, vimp: np.ndarray, diag: np.ndarray) -> None:
        reason = reduced_unsupported(spec)
        if reason:
            what, why = reason.split(': ', 1)
            raise ModelError(f'{what} with fidelity=reduced: {why}; use fidelity full.')
        self._start_commands = commands
        super().__init__(spec, model, y, sample_dt, commands, vimp, diag)

    def _allocate(self, y: np.ndarray) -> None:
        model = self.model
        hb = int(model.par[L.P_HOUSING])
        self.arrays = ReducedArrays(model.par, self._parameters(y), model.kh, model.ch,
                                    model.dmg, float(model.mass[hb]) if hb else 0.0)
        self.stages = rk4_stages(self._size())
        self.loads = np.zeros(model.z)

    def max_step(self, y: np.ndarray, commands: Commands) -> float:
        return self.spec.solver.reduced_time_step

    def _size(self) -> int:
        """The reduced state's length: N_RED, and 6 more with a housing body."""
        return L.N_RED + (6 if self.model.par[L.P_HOUSING] > 0 else 0)

    def _parameters(self, y_full: np.ndarray) -> np.ndarray:
        """The reduced parameters (layout.RP_*) from the model and the full start."""
        m = self.model
        rpar = np.zeros(L.N_RP)
        rpar[L.RP_KS] = m.k_series
        oc = L.B_CAGE * L.NB
        rpar[L.RP_PSI0] = 2.0 * math.atan2(y_full[oc + L.S_Q + 3], y_full[oc + L.S_Q])
        rpar[L.RP_GAMMA] = m.par[L.P_D] * math.cos(m.alpha0) / m.d_pitch
        rpar[L.RP_DIC] = m.d_pitch - m.par[L.P_D] * math.cos(m.alpha0)
        rpar[L.RP_MI] = m.mass[L.B_IN]
        rpar[L.RP_MO] = m.mass[L.B_OUT]
        par, d = m.par, m.par[L.P_D]
        if m.roller is None:
            rpar[L.RP_DRC] = par[L.P_RCI] - par[L.P_RCO]
            rpar[L.RP_DZC] = par[L.P_ZCI] - par[L.P_ZCO]
            rpar[L.RP_FREE] = (par[L.P_RGI] - 0.5 * d) + (par[L.P_RGO] - 0.5 * d)
            rpar[L.RP_N] = 1.5
        else:
            # Cylindrical and needle rollers: centres G beyond each raceway along the radius,
            # so that the approach of the centres is the raceways' radial approach (to
            # (u / G)^2, below 1e-12 m at G = 1 m); Palmgren's series constant, n = 10/9.
            big = 1.0
            d_i = self.spec.inner_ring.raceway_diameter
            d_o = self.spec.outer_ring.raceway_diameter
            rpar[L.RP_DRC] = (0.5 * d_i + big) - (0.5 * d_o - big)
            rpar[L.RP_DZC] = 0.0
            rpar[L.RP_FREE] = 2.0 * big - d
            rpar[L.RP_N] = 10.0 / 9.0
        return rpar

    def state(self, y_full: np.ndarray) -> np.ndarray:
        """
        The reduced state at rest, angles 0, the rings where the reduced model balances.

        The full start's ring positions (the static solution of the full model's contacts)
        are the first guess; the rings then move to the reduced model's own static
        equilibrium at t = 0 (its series springs, its defects), so that a run starts without
        the ring ringing on its contacts (ER16K, 200 rpm, 1600 N: 134 m/s² in the first
        sample from the full start's positions alone).
        """
        y = np.zeros(self._size())
        oi, oo = L.B_IN * L.NB, L.B_OUT * L.NB
        y[L.R_IN:L.R_IN + 3] = y_full[oi:oi + 3]
        y[L.R_OUT:L.R_OUT + 3] = y_full[oo:oo + 3]
        hb = int(self.model.par[L.P_HOUSING])
        if hb:
            y[L.R_HOUS:L.R_HOUS + 3] = y_full[hb * L.NB:hb * L.NB + 3]
        return self._balanced(y)

    def _balanced(self, y: np.ndarray) -> np.ndarray:
        """y with the rings' translations at rest where their forces balance (or y)."""
        rpar = self.arrays.rpar
        slots = [L.R_IN + k for k in range(3)]
        masses = [rpar[L.RP_MI]] * 3
        if self.model.par[L.P_OFIX] < 0.5:
            slots += [L.R_OUT + k for k in range(3)]
            masses += [rpar[L.RP_MO]] * 3
        if self.model.par[L.P_HOUSING] > 0:
            slots += [L.R_HOUS + k for k in range(3)]
            masses += [self.arrays.mass_h] * 3
        slots = np.array(slots)
        masses = np.array(masses)
        dy = np.zeros(y.size)
        scale = max(abs(rpar[L.RP_FREE]), 1e-3) * 1e-3

        def residual(x: np.ndarray) -> np.ndarray:
            trial = y.copy()
            trial[slots] = x * scale
            rhs_reduced(0.0, trial, dy, self.arrays, self._start_commands, self.loads)
            return dy[slots + 3] * masses

        start = y[slots] / scale
        base = np.max(np.abs(residual(start)))
        sol = root(residual, start, xtol=1e-13)
        if not (np.all(np.isfinite(sol.x)) and np.max(np.abs(residual(sol.x))) < base):
            return y
        out = y.copy()
        out[slots] = sol.x * scale
        return out

    def angles(self, y: np.ndarray) -> tuple[float, float]:
        """The inner ring's and the cage's angles about z (rad): the kinematic angles."""
        return float(y[L.R_THI]), float(y[L.R_THC] + self.arrays.rpar[L.RP_PSI0])

    def _call(self, y, block, commands, output):
        return advance_reduced(y, block, self.arrays, commands, self.stages, self.loads,
                               output)

    def where(self, status: int, index: int) -> str:
        if status == STATUS_NONFINITE:
            names = (('inner ring',) * 6 + ('outer ring',) * 6 + ('kinematic angles',) * 3
                     + ('housing',) * 6)
            return f'the reduced state of the {names[index]} became non-finite'
        return super().where(status, index)


#: The stepper of each method (Simulator.method).
STEPPERS: dict[str, type[Stepper]] = {
    cls.method: cls for cls in (ImexStepper, Rk4Stepper, ReducedStepper)}
