# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The stream engine with the SPEC-models-2 M9 keys (``fcw.ttc ctrv|ctra``, ``fcw.horizon_s``)
and the M10 brake threat AEB (``aeb.trigger btn:X``, with each TTC model and the case's mu)
equals the core byte for byte, alone and in a grid."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

pytest.importorskip('rclpy')

from fcw_ros.app import sweep

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / 'bags' / 'sample_sweep.mcap'
ONE = ['--fov', '50', '--trigger', '2.0', '--reaction', '0.9']


def _sets(sets: list[str]) -> list[str]:
    return [part for item in sets for part in ('--set', item)]


def _equal(tmp_path: Path, inputs: list[str], args: list[str]) -> bytes:
    tables = {}
    for engine in ('core', 'stream'):
        out = tmp_path / engine
        extra = ['--no-bag'] if engine == 'stream' else []
        assert sweep.main([*inputs, '--out', str(out), '--quiet', '--engine', engine, *extra,
                           *args]) == 0
        tables[engine] = [(out / name).read_bytes() for name in ('outcomes.csv', 'summary.csv')]
    assert tables['stream'] == tables['core']
    return tables['core'][0]


@pytest.mark.parametrize('sets', [
    ['fcw.ttc=ctrv'], ['fcw.ttc=ctra', 'system=fcw+aeb'],
    ['fcw.ttc=estimated', 'fcw.horizon_s=1.5'],
    # M10: ideal (the arc length to the original contact), estimated (v TTC), ctra (the
    # predicted path; a short horizon keeps the unlimited prediction of each step cheap)
    ['system=aeb', 'aeb.trigger=btn:0.5'],
    ['system=fcw+aeb', 'aeb.trigger=btn:0.5', 'fcw.ttc=estimated'],
    ['system=aeb', 'aeb.trigger=btn:0.3', 'fcw.ttc=ctra', 'fcw.horizon_s=2.0'],
], ids=['ctrv', 'ctra_fcw_aeb', 'estimated_horizon', 'btn_ideal', 'btn_estimated_fcw_aeb',
        'btn_ctra'])
def test_stream_equals_core(sets: list[str], tmp_path: Path) -> None:
    outcomes = _equal(tmp_path, ['--bag', str(SAMPLE)], [*ONE, *_sets(sets)])
    if 'aeb.trigger=btn:0.5' in sets:   # the brake threat AEB brakes in some cases
        assert ',aeb' in outcomes.decode()


def _with_mu(tmp_path: Path) -> Path:
    """The sample's cases with a friction coefficient (``a_max = min(decel, mu g)``)."""
    from fcw_ros.io.bag import read_scenarios

    path = tmp_path / 'mu.jsonl'
    rows = []
    for i, case in enumerate(read_scenarios(SAMPLE).cases):
        data = case.to_dict()
        data['mu'] = (0.3, 0.5, 0.9)[i % 3]
        rows.append(json.dumps(data) + '\n')
    path.write_text(''.join(rows))
    return path


@pytest.mark.slow
def test_brake_threat_grid_with_friction_equals_core(tmp_path: Path) -> None:
    """A grid of thresholds x TTC models x FOV, on cases with mu (the AEB alone: with the
    FCW, a predicted TTC and the AEB braking first, the stream's FCW sees the braking car and
    its warning time may differ from the core's, docs/stream.md 10)."""
    outcomes = _equal(tmp_path, ['--cases', str(_with_mu(tmp_path))],
                      ['--fov', '40', '70', '--trigger', '2.0', '--reaction', '0.9',
                       '--set', 'system=aeb', '--grid', 'aeb.trigger=ttc,btn:0.5,btn:1.0',
                       '--grid', 'fcw.ttc=ideal,estimated'])
    assert len(outcomes.splitlines()) == 1 + 12 * 2 * 3 * 2


@pytest.mark.slow
@pytest.mark.parametrize(('ttc', 'every'), [('ctrv', 3), ('estimated', 2)],
                         ids=['ctrv', 'estimated'])
def test_paper_population_sample_with_predicted_ttc(ttc: str, every: int, tmp_path: Path
                                                    ) -> None:
    """Cases of a 200-case paper population: the stream's first steps (no earlier sample; the
    core's first sample takes the forward difference) give the core's decisions, which the
    first steps of every case check. ``estimated`` takes every second case (100), ``ctrv``
    every third (67; its prediction costs the stream about 0.5 ms per step against 0.2 ms),
    the scenario mix kept in both."""
    from fcw_ros.data.generate import iter_cases
    from fcw_ros.io.cases import write_cases

    cases = list(iter_cases('paper', 200, 2020))[::every]
    path = tmp_path / 'paper.jsonl'
    write_cases(path, cases)
    outcomes = _equal(tmp_path, ['--cases', str(path)],
                      ['--fov', '50', '--trigger', '2.3', '--reaction', '0.9', '--set',
                       f'fcw.ttc={ttc}'])
    assert len(outcomes.splitlines()) == 1 + len(cases)
