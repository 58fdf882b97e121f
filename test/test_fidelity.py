"""
``fidelity: auto``: which level it takes, from measured speeds, and the reason it gives.

The speeds come from a fake measurement (``measure=``), so the decisions are exact and the
tests fast; one test measures the real models of a bearing.
"""

import math

import pytest

from reb_ros.errors import ModelError
from reb_ros.sim.fidelity import (BORDERLINE, HEADROOM, NODE_THREADS, LevelRate,
                                  choose_fidelity, measure_level, required_rtf, usable_cores)
from reb_ros.sim.simulator import RunConfig
from reb_ros.spec import load_spec

METHODS = {'full': 'imex', 'reduced': 'reduced'}


class FakeMeasure:
    """Measure = simulated 1 s at the given CPU speed and core share; records the calls."""

    def __init__(self, speeds: dict, share: float = 1.0, errors: dict = None) -> None:
        self.speeds = speeds
        self.share = share
        self.errors = errors or {}
        self.calls = []

    def __call__(self, spec, config, fidelity, *, block, decided=None):
        self.calls.append((fidelity, block))
        cpu = 1.0 / self.speeds[fidelity]
        return LevelRate(fidelity, METHODS[fidelity], sim_s=1.0, wall_s=cpu / self.share,
                         cpu_s=cpu, error=self.errors.get(fidelity, ''))


@pytest.fixture(scope='module')
def er16k():
    return load_spec('er16k')


def test_full_is_chosen_when_it_reaches_the_requirement_and_reduced_is_not_measured(er16k):
    fake = FakeMeasure({'full': 2.0, 'reduced': 5.0})
    choice = choose_fidelity(er16k, RunConfig(), overhead_cpu=0.1, cores=2, block=128,
                             measure=fake)
    assert choice.fidelity == 'full' and not choice.behind
    assert fake.calls == [('full', 128)]
    assert choice.required == {'full': pytest.approx(HEADROOM)}
    reason = choice.reason()
    assert reason.startswith('full chosen: it keeps real time (')
    assert 'full (imex) 2.00x per CPU s (wall 2.00x, 100 % of a core), needs 1.50x' in reason
    assert '0.100 CPU s per simulated s for publishing and recording, 2 cores' in reason


def test_reduced_is_chosen_with_the_reason_full_was_rejected(er16k):
    fake = FakeMeasure({'full': 0.9, 'reduced': 5.0})
    choice = choose_fidelity(er16k, RunConfig(), cores=2, measure=fake)
    assert choice.fidelity == 'reduced' and not choice.behind
    assert [c[0] for c in fake.calls] == ['full', 'reduced']
    assert choice.rtfs == {'full': pytest.approx(0.9), 'reduced': pytest.approx(5.0)}
    reason = choice.reason()
    assert reason.startswith('reduced chosen: it keeps real time; full rejected: it reaches '
                             '0.90x real time per CPU s, below the 1.50x needed (')
    assert 'reduced (reduced) 5.00x per CPU s' in reason


def test_a_level_fast_enough_on_a_free_core_is_rejected_under_contention(er16k):
    # 2x per CPU s, but the thread got half a core: 1 simulated s takes 1 wall s.
    fake = FakeMeasure({'full': 2.0, 'reduced': 10.0}, share=0.5)
    choice = choose_fidelity(er16k, RunConfig(), cores=2, measure=fake)
    assert choice.fidelity == 'reduced'
    assert choice.required['full'] == pytest.approx(HEADROOM / 0.5)
    assert ('full rejected: it reaches 2.00x real time per CPU s, enough on a free core '
            '(1.50x), but needs 3.00x with the 50 % of a core it got (CPU contention)'
            ) in choice.reason()


def test_on_one_core_the_publishing_cpu_raises_the_requirement(er16k):
    fake = FakeMeasure({'full': 2.0, 'reduced': 6.0})
    one = choose_fidelity(er16k, RunConfig(), overhead_cpu=0.3, cores=1, measure=fake)
    # 1 / 2 + 0.3 = 0.8 CPU s per simulated s: within one core, not with the headroom.
    assert one.fidelity == 'reduced'
    assert one.required['full'] == pytest.approx(HEADROOM / (1.0 - HEADROOM * 0.3))
    two = choose_fidelity(er16k, RunConfig(), overhead_cpu=0.3, cores=2, measure=fake)
    assert two.fidelity == 'full' and two.required['full'] == pytest.approx(HEADROOM)


def test_a_level_near_its_requirement_is_measured_twice_and_pooled(er16k):
    class TwoReadings(FakeMeasure):
        def __call__(self, spec, config, fidelity, *, block, decided=None):
            m = super().__call__(spec, config, fidelity, block=block)
            if fidelity == 'full' and len(self.calls) == 2:      # the second reading: slower
                return LevelRate('full', 'imex', sim_s=1.0, wall_s=1.0 / 1.1, cpu_s=1.0 / 1.1)
            return m

    near = HEADROOM * (1.0 + 0.5 * BORDERLINE)                 # just above the headroom
    fake = TwoReadings({'full': near, 'reduced': 5.0})
    choice = choose_fidelity(er16k, RunConfig(), cores=2, measure=fake)
    # Pooled: 2 simulated s in 1 / near + 1 / 1.1 CPU s, below the headroom: rejected.
    assert [c[0] for c in fake.calls] == ['full', 'full', 'reduced']
    assert choice.rate('full').sim_s == 2.0
    assert choice.rtfs['full'] == pytest.approx(2.0 / (1.0 / near + 1.0 / 1.1))
    assert choice.fidelity == 'reduced'
    # Far from the requirement: one reading.
    fake = FakeMeasure({'full': 3.0, 'reduced': 5.0})
    choose_fidelity(er16k, RunConfig(), cores=2, measure=fake)
    assert fake.calls == [('full', 256)]


def test_required_rtf_is_infinite_when_publishing_alone_needs_the_cpu():
    assert required_rtf(1.0, 4, 0.0) == pytest.approx(HEADROOM)
    assert required_rtf(0.8, NODE_THREADS, 0.0) == pytest.approx(HEADROOM / 0.8)
    assert math.isinf(required_rtf(1.0, 2, 0.9))          # 0.9 x 1.5 > one core
    assert math.isinf(required_rtf(1.0, 1, 0.8))


def test_usable_cores_follow_the_affinity_and_a_cgroup_quota(tmp_path):
    import os

    affinity = len(os.sched_getaffinity(0))
    quota = tmp_path / 'cpu.max'
    quota.write_text('50000 100000\n')
    assert usable_cores(str(quota)) == pytest.approx(min(affinity, 0.5))
    quota.write_text('max 100000\n')
    assert usable_cores(str(quota)) == affinity
    assert usable_cores(str(tmp_path / 'none')) == affinity
    # Half a core for the whole node: both threads in it.
    assert required_rtf(1.0, 0.5, 0.0) == pytest.approx(HEADROOM / 0.5)


def test_a_full_only_bearing_keeps_full_and_says_it_is_behind():
    spec = load_spec('qj205')                              # four-point: no reduced model
    fake = FakeMeasure({'full': 0.4})
    choice = choose_fidelity(spec, RunConfig(), cores=2, measure=fake)
    assert choice.fidelity == 'full' and choice.behind and choice.available == ('full',)
    reason = choice.reason()
    assert reason.startswith('full kept, behind real time: it is the only model of this '
                             'bearing (')
    assert 'four_point' in reason
    assert 'it reaches 0.40x real time per CPU s, below the 1.50x needed' in reason


def test_when_no_level_keeps_up_the_fastest_is_taken_and_behind(er16k):
    fake = FakeMeasure({'full': 0.3, 'reduced': 0.9})
    choice = choose_fidelity(er16k, RunConfig(), cores=2, measure=fake)
    assert choice.fidelity == 'reduced' and choice.behind
    assert choice.reason().startswith('reduced chosen, behind real time: no model keeps real '
                                      'time on this machine, reduced is the fastest; full '
                                      'rejected: it reaches 0.30x')


def test_a_level_whose_integration_fails_is_rejected_with_its_error(er16k):
    fake = FakeMeasure({'full': 3.0, 'reduced': 5.0},
                       errors={'full': 'ball 3 penetrates the outer race at t=0.01 s'})
    choice = choose_fidelity(er16k, RunConfig(), cores=2, measure=fake)
    assert choice.fidelity == 'reduced'
    assert ('full rejected: its integration failed (ball 3 penetrates the outer race at '
            't=0.01 s)') in choice.reason()


def test_bad_arguments_name_the_value(er16k):
    with pytest.raises(ModelError, match=r'headroom=0\.0 must be a positive number'):
        choose_fidelity(er16k, RunConfig(), headroom=0.0, measure=FakeMeasure({}))
    with pytest.raises(ModelError, match=r'overhead_cpu=-0\.1 CPU s'):
        choose_fidelity(er16k, RunConfig(), overhead_cpu=-0.1, measure=FakeMeasure({}))


def test_measure_level_times_the_model_within_the_limits(er16k):
    """The measurement is bounded and excludes the kernel load (the reduced model, fast)."""
    from reb_ros.sim import fidelity as F

    m = measure_level(er16k, RunConfig(), 'reduced', block=128)
    assert m.method == 'reduced' and not m.error
    assert m.wall_s >= F.MIN_WALL_S and m.wall_s < F.MAX_WALL_S + 0.5
    # Whole calls of at most the block: simulated time in whole samples of 1 / 10240 s.
    assert m.sim_s * 10240 == pytest.approx(round(m.sim_s * 10240))
    assert m.cpu_rtf >= m.rtf > 0.0 and 0.0 < m.share <= 1.0     # CPU time within the wall


@pytest.mark.parametrize('record', [False, True])
def test_the_publishing_cpu_is_measured_on_the_node_encoder(record, tmp_path, monkeypatch):
    """The node's start-up figure for publishing and recording (a four-point bearing's loads)."""
    from reb_ros.io.encoder import BlockEncoder
    from reb_ros.node.probe import PROBE_S, publishing_cpu

    monkeypatch.setattr('tempfile.tempdir', str(tmp_path))   # the temporary bag goes here
    encoder = BlockEncoder(frame_id='bearing', z=9, kinematics_rate_hz=100.0, n_race=4, rows=1)
    cpu = publishing_cpu(encoder, sample_rate=10240.0, z=9, n_race=4, record=record,
                         flush_interval_s=0.5)
    assert 0.0 < cpu < 5.0
    assert encoder.next_k == round(PROBE_S * 10240)          # every sample was encoded
    assert list(tmp_path.iterdir()) == []                    # the temporary bag is removed


def test_a_level_far_from_its_requirement_is_measured_for_less(er16k):
    """Two timed calls decide a level far from the line; one near it is measured in full."""
    from reb_ros.sim import fidelity as F

    clear = measure_level(er16k, RunConfig(), 'reduced', block=128, decided=lambda m: True)
    full = measure_level(er16k, RunConfig(), 'reduced', block=128, decided=lambda m: False)
    assert 0.5 * F.MIN_WALL_S <= clear.wall_s < F.MIN_WALL_S <= full.wall_s
    assert clear.sim_s < full.sim_s and not clear.error


def test_the_choice_stops_a_measurement_only_where_it_cannot_change(er16k):
    seen = {}

    def measure(spec, config, fidelity, *, block, decided=None):
        rates = {r: decided(LevelRate(fidelity, 'x', sim_s=1.0, wall_s=1.0 / r, cpu_s=1.0 / r))
                 for r in (0.9, 1.15, 1.25, 1.5, 1.75, 1.85)}
        seen.setdefault(fidelity, rates)
        return LevelRate(fidelity, 'x', sim_s=1.0, wall_s=0.5, cpu_s=0.5)

    choose_fidelity(er16k, RunConfig(), cores=2, measure=measure)
    # The requirement is HEADROOM = 1.5 on a free core with nothing beside the simulator.
    # Decided beyond CLEAR_MARGIN (20 %) of it only.
    assert seen['full'] == {0.9: True, 1.15: True, 1.25: False, 1.5: False, 1.75: False,
                            1.85: True}
