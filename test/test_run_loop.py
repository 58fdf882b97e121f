"""
The one run loop (reb_ros.sim.loop): every computed sample reaches the sink, also on failure.

``reb simulate``, ``reb sweep`` and the node all advance through it; the sweep case below
fails mid-run (an RK4 step of 1e-4 s on the ER16K goes non-finite within a few samples) and
must leave the samples before the failure in its bag.
"""

import dataclasses

import numpy as np
import pytest

from reb_ros.errors import IntegrationError, ModelError
from reb_ros.io import read_bag
from reb_ros.sim.loop import advance_block, run_into
from reb_ros.sim.simulator import RunConfig, Simulator
from reb_ros.spec import dump_spec, load_spec
from reb_ros.sweep import check_case, run_case


def coarse_spec():
    spec = load_spec('er16k')
    return dataclasses.replace(spec, solver=dataclasses.replace(spec.solver, method='rk4',
                                                                      time_step=1e-4))


class ListSink:
    def __init__(self):
        self.blocks = []

    def write_block(self, block):
        self.blocks.append(block)


def test_run_into_writes_every_block_then_the_partial_one_and_raises():
    sim = Simulator(coarse_spec(), RunConfig())
    sink, progress = ListSink(), []
    with pytest.raises(IntegrationError) as info:
        run_into(sim, sink, 10_000, block=8, on_block=progress.append)
    written = sum(b.n for b in sink.blocks)
    assert written == sim.sample_index > 0
    # The failing block's samples are written, not dropped: the failure lies after them.
    assert sink.blocks[-1].t0 + sink.blocks[-1].n / sim.config.sample_rate <= info.value.time
    assert progress == [sum(b.n for b in sink.blocks[:k + 1])
                        for k in range(len(progress))]
    assert sim.status == 'failed'


def test_run_into_without_failure_and_a_bad_block():
    sim = Simulator(load_spec('er16k'), RunConfig())
    sink = ListSink()
    assert run_into(sim, sink, 20, block=8) == 20
    assert [b.n for b in sink.blocks] == [8, 8, 4]
    assert np.all(np.isfinite(np.concatenate([b.acceleration for b in sink.blocks])))
    with pytest.raises(ModelError, match='block=0'):
        run_into(sim, sink, 20, block=0)


def test_advance_block_returns_the_partial_block_and_the_error():
    sim = Simulator(coarse_spec(), RunConfig())
    blocks = []
    while True:
        block, error = advance_block(sim, 64)
        if block is not None:
            blocks.append(block)
        if error is not None:
            break
    assert isinstance(error, IntegrationError)
    assert sum(b.n for b in blocks) == sim.sample_index


def test_a_failed_sweep_case_keeps_its_samples_in_the_bag(tmp_path):
    path = tmp_path / 'coarse.yaml'
    path.write_text(dump_spec(coarse_spec()))
    case = check_case({'bearing': str(path), 'duration': 1.0,
                       'damage': {'site': 'outer', 'width': 0.1, 'depth': 1e-4,
                                  'kind': 'debris', 'row': 0}})
    case['case_id'] = 'coarse'
    row = run_case(case, str(tmp_path))
    assert row['status'] == 'failed' and 'IntegrationError' in row['error'], row
    assert row['defect_depth_m'] == -1e-4                     # debris: raised material
    data = read_bag(tmp_path / 'bags' / 'coarse')
    # It fails within the first block of 1024 samples: all it computed is the partial block.
    assert 0 < data.vibration.shape[0] < 1024
    assert np.all(np.isfinite(data.vibration))
