# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Lockstep of the stream engine with an external stage (shared/SPEC-stream.md 3).

The external FCW is the project's own fcw stage on a ROS context of its own (so it talks to
the sweep over DDS only), spun in a thread; it can be told to stop answering a case, to
answer every step twice, or to answer with another case's id. A stage that stops answering
stalls its case (rows ``not_evaluated`` with reason ``stalled``, reported, exit status 1
after the other cases, never a hang); answers twice or of another case are reported;
``--resume`` completes a stalled run. test_stream_stall.py does the same with the external
node in a process of its own, hung or killed.
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import csv
import json
import math
from pathlib import Path
import threading
from typing import Any

import pytest
from stream_helpers import short_cases

from fcw_ros.app import sweep
from fcw_ros.core.evaluate import run_sweep
from fcw_ros.core.models.keys import PAPER
from fcw_ros.core.params import ParamGrid
from fcw_ros.engines import Job
from fcw_ros.engines.stream import StreamEngine
from fcw_ros.io.cases import write_cases
from fcw_ros.nodes.stream.stages import FcwStage, StageSettings
from fcw_ros.nodes.stream.transport import RosBus

ONE = ParamGrid(fovs_deg=(50.0,), triggers_s=(2.0,), reactions_s=(0.9,))
ONE_ARGS = ('--fov', '50', '--trigger', '2.0', '--reaction', '0.9')


class ExternalFcw:
    """Our fcw stage as an external node: its own context, spun in a thread.

    :param silent_case: never answer this case
    :param twice: publish every answer twice
    :param foreign_case: answer this case with another case id
    """

    def __init__(self, *, silent_case: str = '', twice: bool = False, foreign_case: str = ''):
        self.bus = RosBus(prefix='external_')
        self.stage = FcwStage(self.bus.port('fcw'), lambda text: None,
                              StageSettings(PAPER, 50.0, 2.0, 0.9))
        publish = self.stage.publish

        def answer(msg: Any) -> None:
            if msg.case_id == silent_case:
                return
            if msg.case_id == foreign_case:
                msg.case_id = 'SOMEWHERE-ELSE'
            publish(msg)
            if twice:
                publish(msg)

        self.stage.publish = answer
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._running = True
        self._thread.start()

    def _spin(self) -> None:
        while self._running:
            self.bus.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self._running = False
        self._thread.join(5.0)
        self.bus.close()


@contextlib.contextmanager
def external_fcw(**kwargs: Any) -> Iterator[ExternalFcw]:
    node = ExternalFcw(**kwargs)
    try:
        yield node
    finally:
        node.close()


@pytest.fixture(scope='module')
def cases() -> list[Any]:
    return short_cases(3)


def _write(tmp: Path, cases: list[Any]) -> Path:
    path = tmp / 'cases.jsonl'
    write_cases(path, cases)
    return path


def test_external_fcw_in_the_loop_equals_ours(cases: list[Any]) -> None:
    with external_fcw():
        result = StreamEngine(external=('fcw',), step_timeout_s=5.0).run(Job(cases, ONE), None)
    assert result.records == run_sweep(cases, ONE)
    assert not result.notes and not result.stalled


def test_a_silent_stage_stalls_its_case_only(cases: list[Any]) -> None:
    silent = cases[1].case_id
    with external_fcw(silent_case=silent):
        result = StreamEngine(external=('fcw',), step_timeout_s=1.0).run(Job(cases, ONE), None)
    assert result.stalled and result.stalled_cases == [silent] and result.stalled_rows == 1
    assert result.finished_ids == {cases[0].case_id, cases[2].case_id}
    core = run_sweep(cases, ONE)
    assert [r for r in result.records if r.case_id != silent] == \
        [r for r in core if r.case_id != silent]
    (row,) = [r for r in result.records if r.case_id == silent]
    assert [r.case_id for r in result.records] == [c.case_id for c in cases]   # case order
    assert (row.outcome, row.reason, row.warning_time_s, row.brake_time_s, row.brake_source) \
        == ('not_evaluated', 'stalled', None, None, '')
    assert math.isnan(row.impact_speed_mps) and math.isnan(row.speed_reduction_mps)
    assert (row.fov_deg, row.trigger_ttc_s, row.reaction_s, row.probability) == \
        (50.0, 2.0, 0.9, 1.0)
    assert row.original_impact_speed_mps == float(cases[1].car.track.speed[-1])
    assert any('stalled' in note and silent in note and 'fcw' in note for note in result.notes)


def test_answers_twice_and_of_another_case_are_reported(cases: list[Any]) -> None:
    with external_fcw(twice=True):
        result = StreamEngine(external=('fcw',), step_timeout_s=5.0).run(Job(cases[:1], ONE),
                                                                          None)
    assert result.records == run_sweep(cases[:1], ONE)    # the second answers are dropped
    assert any('a second /fcw/stream/fcw_state' in note for note in result.notes)
    foreign = cases[0].case_id
    with external_fcw(foreign_case=foreign):
        result = StreamEngine(external=('fcw',), step_timeout_s=1.0).run(Job(cases[:2], ONE),
                                                                          None)
    assert result.finished_ids == {cases[1].case_id}
    assert any("carries case 'SOMEWHERE-ELSE'" in note for note in result.notes)


def test_stalled_sweep_exits_1_and_resume_completes_it(tmp_path: Path, cases: list[Any]
                                                      ) -> None:
    out = tmp_path / 'stream'
    source = str(_write(tmp_path, cases))
    args = ['--cases', source, '--out', str(out), '--quiet', '--no-bag', '--engine',
            'stream', '--external', 'fcw', '--step-timeout', '1', *ONE_ARGS]
    silent = cases[1].case_id
    with external_fcw(silent_case=silent):
        assert sweep.main(args) == 1
    with open(out / 'outcomes.csv', newline='') as handle:
        rows = list(csv.DictReader(handle))
    assert [r['case_id'] for r in rows] == [c.case_id for c in cases]
    stalled = rows[1]
    assert (stalled['outcome'], stalled['reason']) == ('not_evaluated', 'stalled')
    assert [stalled[c] for c in ('warning_time_s', 'brake_time_s', 'impact_speed_mps',
                                 'speed_reduction_mps', 'brake_source')] == [''] * 5
    assert 'stalled' in (out / 'errors.txt').read_text()
    run = json.loads((out / 'run.json').read_text())
    assert run['stalled'] is True and run['missing_cases'] == [silent]
    assert (run['counts']['stalled'], run['counts']['stalled_rows']) == (1, 1)
    # the summary counts the two evaluated cases only: the core's of those two
    others = tmp_path / 'others.jsonl'
    write_cases(others, [cases[0], cases[2]])
    assert sweep.main(['--cases', str(others), '--out', str(tmp_path / 'core2'), '--quiet',
                       '--engine', 'core', *ONE_ARGS]) == 0
    assert (out / 'summary.csv').read_bytes() == (tmp_path / 'core2' / 'summary.csv').read_bytes()
    with external_fcw():
        assert sweep.main([*args, '--resume']) == 0
    core = tmp_path / 'core'
    assert sweep.main(['--cases', source, '--out', str(core), '--quiet', '--engine',
                       'core', *ONE_ARGS]) == 0
    for name in ('outcomes.csv', 'summary.csv'):
        assert (out / name).read_bytes() == (core / name).read_bytes()


def test_a_stage_that_goes_away_ends_the_run(cases: list[Any]) -> None:
    node = ExternalFcw(silent_case=cases[0].case_id)
    closer = threading.Timer(1.5, node.close)
    closer.start()
    try:
        result = StreamEngine(external=('fcw',), step_timeout_s=3.0).run(Job(cases, ONE), None)
    finally:
        closer.join()
    assert result.stalled and not result.finished_ids
    assert result.stalled_cases == [cases[0].case_id]   # then the run ended: no more rows
    assert {r.case_id for r in result.records} == {cases[0].case_id}
    assert all(r.outcome == 'not_evaluated' for r in result.records)
    assert any('no longer' in note for note in result.notes)
