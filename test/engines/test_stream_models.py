# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Stream == core, byte for byte, for the models of SPEC-stream 5 and a paper population.

Each configuration runs ``sweep`` twice, ``--engine core`` and ``--engine stream`` (our own
stream nodes, in one process), and compares outcomes.csv and summary.csv.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from fcw_ros.app import sweep
from fcw_ros.data.generate import iter_cases
from fcw_ros.io.cases import write_cases

ROOT = Path(__file__).resolve().parents[2]
SAMPLE = ROOT / 'bags' / 'sample_sweep.mcap'
ONE = ('--fov', '50', '--trigger', '2.0', '--reaction', '0.9')


def _tables(out: Path, *args: str) -> tuple[bytes, bytes]:
    code = sweep.main(['--out', str(out), '--quiet', '--no-bag', *args])
    assert code == 0
    return (out / 'outcomes.csv').read_bytes(), (out / 'summary.csv').read_bytes()


def _compare(tmp: Path, *args: str) -> bytes:
    core = _tables(tmp / 'core', '--engine', 'core', *args)
    stream = _tables(tmp / 'stream', '--engine', 'stream', *args)
    assert stream[0] == core[0]
    assert stream[1] == core[1]
    return core[0]


CONFIGS = {
    'latency': ['sensor.latency_s=0.1'],
    'confirm_frames': ['sensor.confirm_frames=3'],
    'visibility': ['sensor.visibility=fraction:0.5'],
    'estimated_ttc': ['fcw.ttc=estimated'],
    'aeb': ['system=aeb'],
    'fcw_aeb': ['system=fcw+aeb'],
    'ramp': ['brake.model=ramp'],
    'mu': ['brake.decel_mps2=9.0'],
    'together': ['sensor.latency_s=0.1', 'sensor.confirm_frames=3',
                 'sensor.visibility=any_point', 'fcw.ttc=estimated', 'system=fcw+aeb',
                 'brake.model=ramp'],
    'aeb_late': ['system=aeb', 'sensor.latency_s=0.3', 'aeb.latency_s=0.5'],
}


@pytest.mark.parametrize('name', sorted(CONFIGS))
def test_model_configuration_equals_core(tmp_path: Path, name: str) -> None:
    args = [item for text in CONFIGS[name] for item in ('--set', text)]
    outcomes = _compare(tmp_path, '--bag', str(SAMPLE), *ONE, *args)
    assert len(outcomes.splitlines()) == 13     # every case has its row


def _with_mu(tmp: Path) -> Path:
    """The sample's cases with a friction coefficient (M5: a = min(decel, mu g))."""
    from fcw_ros.io.bag import read_scenarios

    cases = read_scenarios(SAMPLE).cases
    path = tmp / 'mu.jsonl'
    rows = []
    for i, case in enumerate(cases):
        data = case.to_dict()
        data['mu'] = (0.3, 0.5, 0.9)[i % 3]
        rows.append(data)
    import json

    path.write_text(''.join(json.dumps(row) + '\n' for row in rows))
    return path


def test_friction_equals_core(tmp_path: Path) -> None:
    cases = _with_mu(tmp_path)
    outcomes = _compare(tmp_path, '--cases', str(cases), *ONE)
    assert len(outcomes.splitlines()) == 13


def test_monte_carlo_reaction_equals_core(tmp_path: Path) -> None:
    outcomes = _compare(tmp_path, '--bag', str(SAMPLE), '--fov', '50', '--trigger', '2.0',
                        '--set', 'driver.reaction=lognormal:0.9,0.3',
                        '--set', 'driver.integration=mc:20,7')
    probabilities = {line.split(',')[13] for line in outcomes.decode().splitlines()[1:]}
    assert probabilities - {'1.0', '1'}     # rows merged from several draws


@pytest.mark.slow
def test_paper_population_sample_at_two_combinations(tmp_path: Path) -> None:
    """200 cases of the paper population at two combinations (issue 19's sample): every
    outcome class occurs and the stream writes the core's rows."""
    path = tmp_path / 'paper200.jsonl'
    write_cases(path, list(iter_cases('paper', 200, 2020)))
    outcomes = _compare(tmp_path, '--cases', str(path), '--fov', '50', '--trigger', '2.3',
                        '--reaction', '0.6', '1.2')
    lines = outcomes.decode().splitlines()[1:]
    assert len(lines) == 400
    assert {line.split(',')[6] for line in lines} == {'avoided', 'mitigated', 'no_effect'}
