# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The five stream nodes as separate processes on one ROS domain: ``stream_node sensor``,
``fcw``, ``driver_model`` and ``evaluator``, and the sweep as the player (and the writer of
the tables) with ``--external sensor,fcw,driver_model,evaluator``; their tables equal the
core's. The fcw process runs the brake threat AEB (``aeb.trigger btn:X``), whose mu and arc
length to the contact it takes from ``/fcw/stream/scenario``; ``topic_hz`` on
``/fcw/stream/ego`` shows the step rate meanwhile."""

from __future__ import annotations

import os
from pathlib import Path
import re
import signal
import subprocess
import sys
from typing import Any

import pytest
from stream_helpers import short_cases

from fcw_ros.app import sweep
from fcw_ros.core.models.keys import PAPER
from fcw_ros.io.cases import write_cases

ROOT = Path(__file__).resolve().parents[2]
POINT = {'fov_deg': '50.0', 'trigger_ttc_s': '2.0', 'reaction_s': '0.9'}
KEYS = {'system': 'fcw+aeb', 'aeb.trigger': 'btn:0.5'}


def _node(stage: str, point: dict[str, str], env: dict[str, str]) -> subprocess.Popen[str]:
    params = [w for name, value in {**point, **KEYS}.items() for w in ('-p', f'{name}:={value}')]
    return subprocess.Popen([sys.executable, '-m', 'fcw_ros.nodes.stream.node', stage,
                             '--ros-args', *params], env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def _stop(procs: list[subprocess.Popen[str]]) -> list[str]:
    # SIGTERM, which the nodes take as SIGINT: under a runner a shell started in the
    # background (``make test &`` in a script) the children inherit SIGINT ignored
    for proc in procs:
        if proc.poll() is None:
            proc.send_signal(signal.SIGTERM)
    return [proc.communicate(timeout=30)[0] for proc in procs]


@pytest.mark.slow
def test_five_processes_equal_the_core(tmp_path: Path) -> None:
    source = tmp_path / 'cases.jsonl'
    write_cases(source, short_cases(3, 2.2))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    procs = [_node(stage, POINT, env) for stage in ('sensor', 'fcw', 'driver_model', 'evaluator')]
    hz = subprocess.Popen([sys.executable, '-m', 'fcw_ros.report.topic_hz', '/fcw/stream/ego',
                           '--duration', '60'], env=env, stdout=subprocess.PIPE,
                          stderr=subprocess.STDOUT, text=True)
    grid = ['--fov', '50', '--trigger', '2.0', '--reaction', '0.9',
            *(w for key, value in KEYS.items() for w in ('--set', f'{key}={value}'))]
    common = ['--cases', str(source), '--quiet', '--no-bag']
    try:
        assert sweep.main([*common, '--out', str(tmp_path / 'stream'), '--engine', 'stream',
                           '--external', 'sensor,fcw,driver_model,evaluator', *grid]) == 0
    finally:
        logs = _stop(procs)
        hz_log = _stop([hz])[0]
    assert all(proc.returncode == 0 for proc in procs), logs
    assert sweep.main([*common, '--out', str(tmp_path / 'core'), '--engine', 'core',
                       *grid]) == 0
    for name in ('outcomes.csv', 'summary.csv'):
        assert (tmp_path / 'stream' / name).read_bytes() == \
            (tmp_path / 'core' / name).read_bytes()
    assert ',aeb\n' in (tmp_path / 'stream' / 'outcomes.csv').read_text()  # the BTN braked
    rates = [float(r) for r in re.findall(r'average rate: ([0-9.]+)', hz_log)]
    assert rates and max(rates) > 1.0, hz_log


class _Port:
    def __init__(self) -> None:
        self.callbacks: dict[str, Any] = {}

    def subscribe(self, topic: str, msg_type: Any, callback: Any, qos: Any) -> None:
        self.callbacks[topic] = callback


class _Player:
    heard_ns = 10**12
    vehicle = None


def _remote(reaction_in_row: float, *, without_reason: bool = False
            ) -> tuple[Any, list[str]]:
    """A sweep-side evaluator fed the row of an evaluator process that ran at
    ``reaction_in_row`` for a run at reaction 0.9 s (``without_reason``: the row's reason
    column left empty, a malformed answer)."""
    from fcw_msgs.msg import Outcomes
    from fcw_ros.core.models.pipeline import CaseWork
    from fcw_ros.nodes.stream import topics as tp
    from fcw_ros.nodes.stream.evaluator import RemoteEvaluator
    from fcw_ros.nodes.stream.stages import StageSettings

    notes: list[str] = []
    port = _Port()
    remote = RemoteEvaluator(port, _Player(), notes.append)
    case = short_cases(1)[0]
    settings = StageSettings(PAPER, 50.0, 2.0, 0.9)
    remote.begin(CaseWork(case), PAPER, 2_000_000_000, reaction_s=0.9, settings=settings)
    for k in range(3):
        msg = Outcomes(case_id=case.case_id)
        tp.set_stamp(msg.header.stamp, 2_000_000_000 + k * tp.STEP_NS)
        if k == 2:
            msg.fov_deg, msg.trigger_ttc_s, msg.reaction_s = [50.0], [2.0], [reaction_in_row]
            msg.outcome, msg.reason, msg.brake_source = ['mitigated'], [''], ['driver']
            if without_reason:
                msg.reason = []
            msg.has_warning_time, msg.warning_time = [True], [-2.0]
            msg.has_brake_time, msg.brake_time = [True], [-1.1]
            msg.original_impact_speed, msg.impact_speed = [8.0], [3.0]
            msg.speed_reduction = [5.0]
        port.callbacks[tp.OUTCOME](msg)
        if k < 2:
            assert remote.done_step == k and not remote.finished
    return remote, notes


def test_remote_evaluator_takes_the_row_that_ends_the_run() -> None:
    remote, notes = _remote(0.9)
    assert notes == []
    assert remote.finished and remote.done_step == 2
    result = remote.result
    assert (result.outcome, result.warning_time_s, result.brake_time_s, result.source,
            result.impact_speed_mps, result.speed_reduction_mps, result.steps) == \
        ('mitigated', -2.0, -1.1, 'driver', 3.0, 5.0, 3)


def test_remote_evaluator_refuses_a_row_of_another_grid_point() -> None:
    remote, notes = _remote(1.2)
    assert not remote.finished and remote.done_step == 1
    assert len(notes) == 1 and 'reaction 1.2' in notes[0] and 'reaction 0.9' in notes[0], notes


def test_remote_evaluator_reports_a_row_that_does_not_read() -> None:
    remote, notes = _remote(0.9, without_reason=True)
    assert not remote.finished and remote.done_step == 1
    assert len(notes) == 1 and 'does not read' in notes[0] and 'outcomes.reason' in notes[0], \
        notes


def test_evaluator_process_refuses_a_bad_key() -> None:
    done = subprocess.run([sys.executable, '-m', 'fcw_ros.nodes.stream.node', 'evaluator',
                           '--ros-args', '-p', 'system:=nonsense'], capture_output=True,
                          text=True, timeout=60, check=False,
                          env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert done.returncode == 2, done.stderr
    assert 'system' in done.stderr and 'nonsense' in done.stderr, done.stderr
