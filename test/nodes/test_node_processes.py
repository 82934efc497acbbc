# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The nodes as separate processes on this session's domain; SIGINT in the middle of a sweep."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path
import signal
import subprocess
import time

import pytest

pytest.importorskip('rclpy')
from mcap.reader import make_reader
from rosbags.highlevel import AnyReader

from fcw_ros.core.evaluate import run_sweep
from fcw_ros.core.results import read_outcomes_csv, read_summary_csv, summarize, write_outcomes_csv
from fcw_ros.io.cases import write_cases
from nodes_helpers import PYTHON, small_cases, SMALL_GRID, subprocess_env

NODE_TIMEOUT_S = 60.0
GRID_YAML = """
sensor:
  ros__parameters:
    fovs_deg: [30.0, 70.0]
fcw:
  ros__parameters:
    triggers_s: [1.7, 2.6]
driver_model:
  ros__parameters:
    reactions_s: [0.6, 1.2]
"""


def _node(module: str, *params: str, params_file: Path) -> subprocess.Popen[str]:
    args = [PYTHON, '-m', f'fcw_ros.nodes.{module}', '--ros-args', '--params-file',
            str(params_file)]
    for param in params:
        args += ['-p', param]
    return subprocess.Popen(args, env=subprocess_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)


def test_nodes_as_separate_processes(tmp_path: Path) -> None:
    cases = small_cases(6)
    write_cases(tmp_path / 'cases.jsonl', cases)
    params = tmp_path / 'grid.yaml'
    params.write_text(GRID_YAML)
    workers = [_node('sensor', params_file=params), _node('fcw', params_file=params),
               _node('driver_model', params_file=params)]
    evaluator = _node('evaluator', f'outcomes_csv:={tmp_path / "outcomes.csv"}',
                      f'summary_csv:={tmp_path / "summary.csv"}', f'bag_path:={tmp_path / "bag"}',
                      'shutdown_when_done:=true', 'linger_s:=20.0', params_file=params)
    # linger_s: on a loaded machine the last detections can take more than the default 2 s;
    # the evaluator stops as soon as they are all in, so this costs nothing otherwise
    # settle_s: the player waits for its 4 subscribers on /fcw/scenario, then this long for
    # the other processes to match their own endpoints (the evaluator's recording of the
    # detections, warnings and brake commands); under a heavy load 1 s was once too short
    # (24 of 30 messages in the bag, every outcome right)
    player = _node('case_player', f'cases_file:={tmp_path / "cases.jsonl"}',
                   'shutdown_when_done:=true', 'settle_s:=3.0', params_file=params)
    procs = [*workers, evaluator, player]
    try:
        assert player.wait(timeout=NODE_TIMEOUT_S) == 0, player.stdout.read()
        assert evaluator.wait(timeout=NODE_TIMEOUT_S) == 0, evaluator.stdout.read()
        for proc in workers:
            proc.send_signal(signal.SIGINT)
        for proc in workers:
            assert proc.wait(timeout=NODE_TIMEOUT_S) == 0
    finally:
        for proc in procs:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    expected = run_sweep(cases, SMALL_GRID)
    write_outcomes_csv(tmp_path / 'core.csv', expected)
    assert (tmp_path / 'outcomes.csv').read_bytes() == (tmp_path / 'core.csv').read_bytes()
    assert read_summary_csv(tmp_path / 'summary.csv') == summarize(expected)
    with AnyReader([tmp_path / 'bag']) as reader:
        assert sum(c.msgcount for c in reader.connections) == 5 * len(cases)


@pytest.fixture(scope='module')
def many_cases(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """600 cases (20 generated ones repeated under new ids): a sweep that lasts a while."""
    base = small_cases(20, seed=5)
    cases = [dataclasses.replace(base[i % 20], case_id=f'R{i:04d}') for i in range(600)]
    path = tmp_path_factory.mktemp('many') / 'many.jsonl'
    write_cases(path, cases)
    return path


@pytest.mark.parametrize('workers', ['1', '2'])
def test_sigint_mid_sweep_then_resume(many_cases: Path, tmp_path: Path, workers: str) -> None:
    """The graph in this process (``--workers 1``) and in two worker processes."""
    out = tmp_path / 'out'
    args = ['--cases', str(many_cases), '--out', str(out), '--fov', '30', '70', '--trigger',
            '1.7', '2.6', '--reaction', '0.6', '1.2', '--quiet', '--workers', workers]
    proc = subprocess.Popen([PYTHON, '-m', 'fcw_ros.app.sweep', *args, '--max-in-flight', '1',
                             '--executor', 'single'], env=subprocess_env(),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        deadline = time.monotonic() + NODE_TIMEOUT_S
        csv = out / 'outcomes.csv'
        while time.monotonic() < deadline and proc.poll() is None:
            if csv.exists() and csv.stat().st_size > 20_000:
                break
            time.sleep(0.01)
        assert proc.poll() is None, 'the sweep ended before it could be interrupted'
        proc.send_signal(signal.SIGINT)
        output, _ = proc.communicate(timeout=NODE_TIMEOUT_S)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, output
    assert 'interrupted' in output
    run = json.loads((out / 'run.json').read_text())
    assert run['interrupted']
    partial = read_outcomes_csv(out / 'outcomes.csv')
    done = {r.case_id for r in partial}
    assert 0 < len(done) < 600
    assert len(partial) == len(done) * len(SMALL_GRID), 'only whole cases are written'
    assert read_summary_csv(out / 'summary.csv') == summarize(partial)
    # the bag is finalised: both readers open it, and it holds every finished case
    with AnyReader([out / 'bag']) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts['/fcw/outcomes'] == len(done)
    files = sorted((out / 'bag').glob('*.mcap'))   # bag.mcap, or bag_0.mcap, bag_1.mcap
    assert len(files) == int(workers)
    in_files = 0
    for file in files:
        with open(file, 'rb') as handle:
            summary = make_reader(handle).get_summary()
            assert summary is not None and summary.statistics is not None
            in_files += summary.statistics.message_count
    assert in_files == sum(counts.values())
    # resume: the finished cases are kept, only the others run
    resumed = subprocess.run([PYTHON, '-m', 'fcw_ros.app.sweep', *args, '--resume'],
                             env=subprocess_env(), capture_output=True, text=True,
                             timeout=2 * NODE_TIMEOUT_S, check=False)
    assert resumed.returncode == 0, resumed.stderr
    counts = json.loads((out / 'run.json').read_text())['counts']
    assert (counts['resumed'], counts['run']) == (len(done), 600 - len(done))
    core = tmp_path / 'core'
    subprocess.run([PYTHON, '-m', 'fcw_ros.app.sweep', *args, '--out', str(core), '--engine',
                    'core'], env=subprocess_env(), check=True, capture_output=True,
                   timeout=2 * NODE_TIMEOUT_S)
    assert (out / 'outcomes.csv').read_bytes() == (core / 'outcomes.csv').read_bytes()
    assert (out / 'summary.csv').read_bytes() == (core / 'summary.csv').read_bytes()
    assert (out / 'bag_2' / 'metadata.yaml').exists()
