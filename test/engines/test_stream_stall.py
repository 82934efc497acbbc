# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A stage that stops answering (shared/SPEC-stream.md 3, issue 19): ``stalled`` rows.

The external FCW runs in a process of its own (stall_node.py) and hangs, or kills itself,
in the middle of a run of the second case. The sweep (a process too, so that a hang of it
fails the test instead of hanging it) must end by itself within a bounded time with status
1; the rows of what was evaluated equal the core's byte for byte; the stalled combinations
have their ``not_evaluated`` row with reason ``stalled`` and empty cells; summary.csv counts
only evaluated rows; ``--resume`` with a healthy node gives the core's outcomes.csv and
summary.csv. Without ROS: which rows a stall gives, for a fixed reaction and a
distribution (:func:`fcw_ros.nodes.stream.loop.case_records`).
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import csv
import io
import json
import math
import os
from pathlib import Path
import subprocess
import sys
import time
from typing import Any

import pytest
from stream_helpers import short_cases

from fcw_ros.core.evaluate import run_sweep
from fcw_ros.core.models.axes import build_keys
from fcw_ros.core.params import ParamGrid
from fcw_ros.io.cases import write_cases
from fcw_ros.nodes.stream import loop
from fcw_ros.nodes.stream.options import StreamOptions

ROOT = Path(__file__).resolve().parents[2]
NODE = Path(__file__).with_name('stall_node.py')
REACTIONS = ('0.6', '0.9')
GRID_ARGS = ('--fov', '50', '--trigger', '2.0', '--reaction', *REACTIONS)
STEP_TIMEOUT_S = 1.5
#: The sweep must end by itself within this (4 cases, each stall one step timeout, plus the
#: start of two processes on a loaded 2-core machine); a hang fails the test here.
SWEEP_BOUND_S = 120.0
EMPTY_WHEN_STALLED = ('warning_time_s', 'brake_time_s', 'impact_speed_mps',
                      'speed_reduction_mps', 'brake_source')


def child_env() -> dict[str, str]:
    """This session's ROS domain (conftest), local discovery, our tree first."""
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join([str(ROOT), str(NODE.parent), *[
        p for p in env.get('PYTHONPATH', '').split(os.pathsep) if p]])
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['PYTHONUNBUFFERED'] = '1'
    return env


@contextlib.contextmanager
def node(mode: str, *args: str) -> Iterator[subprocess.Popen[str]]:
    """stall_node.py in its own process; ended (SIGTERM, then SIGKILL) on leaving."""
    proc = subprocess.Popen([sys.executable, str(NODE), mode, *args], env=child_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=10.0)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        proc.communicate()


def sweep(cases_file: Path, out: Path, *extra: str, engine: str = 'stream'
          ) -> tuple[subprocess.CompletedProcess[str], float]:
    """``sweep`` as a process (status, output) and its wall time."""
    stream = ('--external', 'fcw', '--step-timeout', str(STEP_TIMEOUT_S), '--match-timeout',
              '60', '--no-bag') if engine == 'stream' else ()
    start = time.monotonic()
    done = subprocess.run([sys.executable, '-m', 'fcw_ros.app.sweep', '--engine', engine,
                           '--cases', str(cases_file), '--out', str(out), '--quiet',
                           *GRID_ARGS, *stream, *extra],
                          env=child_env(), capture_output=True, text=True,
                          timeout=SWEEP_BOUND_S, check=False)
    return done, time.monotonic() - start


def lines_by_case(path: Path) -> tuple[str, dict[str, list[str]]]:
    """The header line and every case's lines (text as in the file), in file order."""
    header, *rows = path.read_text().splitlines(keepends=True)
    out: dict[str, list[str]] = {}
    for line in rows:
        out.setdefault(line.split(',', 1)[0], []).append(line)
    return header, out


def cells(header: str, line: str) -> dict[str, str]:
    return dict(zip(next(csv.reader([header])), next(csv.reader(io.StringIO(line))),
                    strict=True))


@pytest.fixture(scope='module')
def cases() -> list[Any]:
    return short_cases(4)


@pytest.fixture(scope='module')
def core_run(cases: list[Any], tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The cases file and the core engine's run of it (the uninterrupted run)."""
    where = tmp_path_factory.mktemp('core')
    cases_file = where / 'cases.jsonl'
    write_cases(cases_file, cases)
    done, _ = sweep(cases_file, where / 'out', engine='core')
    assert done.returncode == 0, done.stderr
    return cases_file, where / 'out'


def check_stalled_run(out: Path, core: Path, cases: list[Any], *,
                      later: str) -> dict[str, list[str]]:
    """A run whose FCW stopped at run 2 (reaction 0.9) of case 2: what must hold of it.

    :param later: ``'stalled'``: every later case has its stalled rows (the node hung and
        stays on the topics); ``'either'``: a later case has them or no row at all (the
        node died: the sweep stops running cases once it sees the node gone)
    :returns: the lines of each case
    """
    header, got = lines_by_case(out / 'outcomes.csv')
    core_header, want = lines_by_case(core / 'outcomes.csv')
    assert header == core_header
    first, second, *rest = [c.case_id for c in cases]
    assert got[first] == want[first]                       # finished before: the core's
    assert got[second][0] == want[second][0]               # reaction 0.6 ran to its end
    stalled = [cells(header, got[second][1])]
    for case_id in rest:
        if later == 'either' and case_id not in got:
            continue
        stalled += [cells(header, line) for line in got[case_id]]
        assert len(got[case_id]) == len(REACTIONS)
    assert list(got) == [c.case_id for c in cases][:len(got)]   # case order
    by_id = {c.case_id: c for c in cases}
    for row in stalled:
        assert (row['outcome'], row['reason']) == ('not_evaluated', 'stalled'), row
        assert [row[c] for c in EMPTY_WHEN_STALLED] == [''] * len(EMPTY_WHEN_STALLED), row
        assert (row['fov_deg'], row['trigger_ttc_s'], row['probability']) == \
            ('50.0', '2.0', '1.0')
        assert float(row['original_impact_speed_mps']) == \
            float(by_id[row['case_id']].car.track.speed[-1])
    assert [row['reaction_s'] for row in stalled[:1]] == ['0.9']
    run = json.loads((out / 'run.json').read_text())
    stalled_ids = list(dict.fromkeys(row['case_id'] for row in stalled))
    assert run['stalled'] is True
    assert (run['counts']['stalled'], run['counts']['stalled_rows']) == \
        (len(stalled_ids), len(stalled))
    assert run['missing_cases'] == [c.case_id for c in cases[1:]]
    assert 'stalled' in (out / 'errors.txt').read_text()
    assert f'{len(stalled)} row(s) of {len(stalled_ids)} case(s) were not evaluated' in \
        (out / 'table1.txt').read_text()
    # summary.csv: only the evaluated rows count (synthetic cases weigh 1: rates are shares)
    evaluated = [cells(header, line) for lines in got.values() for line in lines]
    evaluated = [row for row in evaluated if row['outcome'] != 'not_evaluated']
    with open(out / 'summary.csv', newline='') as handle:
        summary = [row for row in csv.DictReader(handle) if row['scenario'] == 'ALL']
    assert [row['reaction_s'] for row in summary] == list(REACTIONS)
    for row in summary:
        members = [r for r in evaluated if r['reaction_s'] == row['reaction_s']]
        assert int(row['n_cases']) == len(members)
        for outcome in ('avoided', 'mitigated', 'no_effect'):
            share = sum(r['outcome'] == outcome for r in members) / len(members)
            assert float(row[f'{outcome}_rate']) == share
    return got


def resume_and_compare(cases_file: Path, out: Path, core: Path,
                       before: dict[str, list[str]], first: str) -> None:
    """--resume with a healthy node: the core's files, the finished case's lines kept."""
    with node('answer'):
        done, _ = sweep(cases_file, out, '--resume')
    assert done.returncode == 0, done.stderr
    assert lines_by_case(out / 'outcomes.csv')[1][first] == before[first]
    for name in ('outcomes.csv', 'summary.csv'):
        assert (out / name).read_bytes() == (core / name).read_bytes(), name


@pytest.mark.slow
def test_a_hung_external_stage_gives_stalled_rows_and_resume_completes(
        cases: list[Any], core_run: tuple[Path, Path], tmp_path: Path) -> None:
    cases_file, core = core_run
    out = tmp_path / 'stream'
    with node('hang', '--case', cases[1].case_id, '--run', '2', '--step', '40') as proc:
        done, seconds = sweep(cases_file, out)
        assert proc.poll() is None, 'the hung node is still alive (it does not answer)'
    assert done.returncode == 1, done.stderr
    assert seconds < SWEEP_BOUND_S
    assert '3 case(s) stalled, written with 5 row(s) not_evaluated' in done.stderr
    before = check_stalled_run(out, core, cases, later='stalled')
    resume_and_compare(cases_file, out, core, before, cases[0].case_id)


@pytest.mark.slow
def test_a_killed_external_stage_ends_the_sweep_and_resume_completes(
        cases: list[Any], core_run: tuple[Path, Path], tmp_path: Path) -> None:
    cases_file, core = core_run
    out = tmp_path / 'stream'
    with node('die', '--case', cases[1].case_id, '--run', '2', '--step', '40') as proc:
        done, seconds = sweep(cases_file, out)
        assert proc.wait(timeout=5.0) == -9, 'the node killed itself mid-run'
    assert done.returncode == 1, done.stderr
    assert seconds < SWEEP_BOUND_S
    before = check_stalled_run(out, core, cases, later='either')
    resume_and_compare(cases_file, out, core, before, cases[0].case_id)


# --------------------------------------------------------------------------- without ROS

def _stall_on_call(monkeypatch: pytest.MonkeyPatch, call: int) -> None:
    """Make the ``call``-th (1-based) group of runs of the direct loop stall at its last
    reaction: the runs before it are real, that one and every later one are None."""
    real = loop._run_group
    calls = [0]

    def run_group(*args: Any) -> tuple[list[Any], int]:
        calls[0] += 1
        results, base = real(*args)
        if calls[0] == call:
            return [*results[:-1], None], base
        return results, base

    monkeypatch.setattr(loop, '_run_group', run_group)


@pytest.mark.parametrize('models', [(), ('driver.reaction=lognormal:0.9,0.3',
                                         'driver.integration=mc:4,7')],
                         ids=['fixed', 'distribution'])
def test_which_rows_a_stall_gives(monkeypatch: pytest.MonkeyPatch, models: tuple[str, ...],
                                  cases: list[Any]) -> None:
    """The second (FOV, trigger) of the second case stalls at its last reaction: the
    combinations before keep the core's rows; for a fixed reaction the reactions that
    ended keep theirs too; the stalled one and every later combination of the case get one
    row (per reaction; per combination for a distribution); the next case runs again."""
    grid = ParamGrid(fovs_deg=(50.0, 70.0), triggers_s=(2.0,), reactions_s=(0.6, 0.9)
                     ).with_keys(*build_keys(sets=models)).validate()
    three = cases[:3]
    core = run_sweep(three, grid)
    delivered: list[Any] = []
    per_case = 2   # groups of runs per case: one per FOV
    _stall_on_call(monkeypatch, per_case + 2)
    run = loop.run_cases(three, grid, options=StreamOptions(), deliver=lambda case, records:
                         delivered.extend(records))
    assert run.stalled == [three[1].case_id] and run.finished == {three[0].case_id,
                                                                  three[2].case_id}
    ids = [c.case_id for c in three]
    assert [r for r in delivered if r.case_id != ids[1]] == \
        [r for r in core if r.case_id != ids[1]]
    mine = [r for r in delivered if r.case_id == ids[1]]
    theirs = [r for r in core if r.case_id == ids[1]]
    fixed = not models
    first_fov = [r for r in theirs if r.fov_deg == 50.0]
    assert mine[:len(first_fov)] == first_fov
    stalled = mine[len(first_fov):]
    if fixed:   # FOV 70: reaction 0.6 ended, 0.9 stalled
        assert stalled[0] == next(r for r in theirs if r.fov_deg == 70.0)
        stalled = stalled[1:]
        assert [(r.fov_deg, r.reaction_s) for r in stalled] == [(70.0, 0.9)]
    else:
        assert [r.fov_deg for r in stalled] == [70.0] and math.isnan(stalled[0].reaction_s)
        assert stalled[0].reaction_model == 'lognormal:0.9,0.3'
    assert run.stalled_rows == len(stalled)
    for row in stalled:
        assert (row.outcome, row.reason, row.warning_time_s, row.brake_time_s,
                row.probability, row.brake_source) == ('not_evaluated', 'stalled', None, None,
                                                       1.0, '')
        assert math.isnan(row.impact_speed_mps) and math.isnan(row.speed_reduction_mps)
