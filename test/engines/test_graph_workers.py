# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The graph over worker processes (engines/graph_workers.py): one node graph per worker
over a consecutive share of the cases; the same tables as the core byte for byte, one bag
of one file per worker read in case order, and nothing finished lost when a worker is
stopped, fails or dies."""

from __future__ import annotations

import collections
import itertools
import json
import multiprocessing
import os
from pathlib import Path
import signal
import subprocess
import time
from typing import Any

import pytest

rclpy = pytest.importorskip('rclpy')

from fcw_ros.app import sweep  # noqa: E402
from fcw_ros.core.case import Case  # noqa: E402
from fcw_ros.core.columns import join_records  # noqa: E402
from fcw_ros.core.errors import FormatError, OutputError, ParameterError  # noqa: E402
from fcw_ros.core.evaluate import evaluate_cases_columns  # noqa: E402
from fcw_ros.core.results import read_outcomes_csv  # noqa: E402
from fcw_ros.engines import graph_workers  # noqa: E402
from fcw_ros.engines.graph_workers import (  # noqa: E402
    case_work,
    graph_workers as workers_of,
    MIN_SHARD_CASES,
    run_graph_workers,
    shard_bounds,
)
from fcw_ros.io.bag import FCW_TOPICS, read_bag, read_outcomes, read_scenarios  # noqa: E402
from fcw_ros.io.cases import write_cases  # noqa: E402
from fcw_ros.process.exits import EXIT_INTERRUPTED, EXIT_OK  # noqa: E402
from nodes_helpers import (  # noqa: E402
    occluded_case,
    PYTHON,
    small_cases,
    SMALL_GRID,
    subprocess_env,
)

GRID_ARGS = ['--fov', '30', '70', '--trigger', '1.7', '2.6', '--reaction', '0.6', '1.2']
N_CASES = 30


@pytest.fixture(scope='module')
def cases() -> list[Case]:
    return [*small_cases(N_CASES - 1, seed=23), occluded_case()]


@pytest.fixture(scope='module')
def case_file(cases: list[Case], tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp('cases') / 'cases.jsonl'
    write_cases(path, cases)
    return path


def _swept(case_file: Path, out: Path, *options: str) -> Path:
    """``sweep`` of the case file over GRID_ARGS into ``out`` (it must succeed)."""
    assert sweep.main(['--cases', str(case_file), '--out', str(out), '--quiet', *GRID_ARGS,
                       *options]) == EXIT_OK
    return out


@pytest.fixture(scope='module')
def core_run(case_file: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _swept(case_file, tmp_path_factory.mktemp('core'), '--engine', 'core')


@pytest.fixture(scope='module')
def workers_run(case_file: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _swept(case_file, tmp_path_factory.mktemp('workers'), '--workers', '3')


# ---------------------------------------------------------------------- shares and counts

def test_shares_are_consecutive_whole_and_of_about_equal_work(cases: list[Case]) -> None:
    for n in (1, 2, 3, 7, len(cases)):
        bounds = shard_bounds(cases, n)
        assert len(bounds) == n and bounds[0][0] == 0 and bounds[-1][1] == len(cases)
        assert all(lo < hi for lo, hi in bounds)
        assert all(a[1] == b[0] for a, b in itertools.pairwise(bounds))
        work = [sum(case_work(c) for c in cases[lo:hi]) for lo, hi in bounds]
        # each share within one case of its even part of the work
        assert max(work) <= sum(work) / n + max(case_work(c) for c in cases) + 1e-9, (n, work)
    with pytest.raises(ValueError):
        shard_bounds(cases, len(cases) + 1)


def test_an_occluder_adds_work_and_the_shares_follow_it(cases: list[Case]) -> None:
    plain = [c for c in cases if not c.occluders][:6]
    heavy = occluded_case()
    assert case_work(heavy) > case_work(plain[0]) * (heavy.n_samples / plain[0].n_samples)
    # one case with many occluders first: it gets a share to itself
    many = Case(heavy.case_id, heavy.scenario, heavy.weight, heavy.car, heavy.cyclist,
                heavy.occluders * 40, heavy.original_brake_time, heavy.meta)
    assert shard_bounds([many, *plain], 2)[0] == (0, 1)


def test_how_many_workers() -> None:
    cores = min(os.cpu_count() or 1, graph_workers.MAX_GRAPH_WORKERS)
    assert workers_of(None, MIN_SHARD_CASES - 1) == 1          # too few cases: one process
    assert workers_of(None, 100 * MIN_SHARD_CASES) == cores
    assert workers_of(None, 2 * MIN_SHARD_CASES) == min(cores, 2)
    assert workers_of(3, 10) == 3 and workers_of(5, 2) == 2 and workers_of(1, 10**6) == 1


# ---------------------------------------------------------------------- equal to the core

def test_workers_give_the_tables_of_the_core_byte_for_byte(workers_run: Path,
                                                           core_run: Path) -> None:
    for name in ('outcomes.csv', 'summary.csv', 'table1.txt'):
        assert (workers_run / name).read_bytes() == (core_run / name).read_bytes(), name
    run = json.loads((workers_run / 'run.json').read_text())
    assert run['engine'] == 'graph' and run['counts']['finished'] == N_CASES
    assert run['counts']['missing'] == 0 and run['counts']['records'] == N_CASES * 8


def test_workers_equal_the_core_with_model_axes_and_parquet(case_file: Path,
                                                           tmp_path: Path) -> None:
    from fcw_ros.io.results import read_outcomes_parquet

    extra = ['--grid', 'sensor.confirm_frames=1,3', '--set', 'system=fcw+aeb',
             '--format', 'parquet']
    for engine in ('core', 'graph'):
        _swept(case_file, tmp_path / engine, '--engine', engine, '--workers', '2', *extra)
    for name in ('summary.csv', 'table1.txt'):
        assert (tmp_path / 'graph' / name).read_bytes() == (tmp_path / 'core' / name).read_bytes()
    rows = read_outcomes_parquet(tmp_path / 'graph' / 'outcomes.parquet')
    assert len(rows) == N_CASES * 8 * 2
    assert list(rows) == list(read_outcomes_parquet(tmp_path / 'core' / 'outcomes.parquet'))


def test_the_bag_is_one_file_per_worker_read_in_case_order(workers_run: Path,
                                                           cases: list[Case]) -> None:
    bag = workers_run / 'bag'
    assert sorted(p.name for p in bag.iterdir()) == [
        'bag_0.mcap', 'bag_1.mcap', 'bag_2.mcap', 'metadata.yaml']
    contents = read_bag(bag)
    assert contents.problems == [] and contents.complete
    counts = collections.Counter(m.topic for m in contents.messages)
    assert counts == {topic: N_CASES for topic in FCW_TOPICS}
    # the scenarios carry the run's index and count, as from one graph of the whole run
    scenarios = [m.message for m in contents.messages if m.topic == '/fcw/scenario']
    assert [m.index for m in scenarios] == list(range(N_CASES))
    assert {m.count for m in scenarios} == {N_CASES}
    loaded = read_scenarios(bag)
    assert loaded.errors == []
    assert [c.case_id for c in loaded.cases] == [c.case_id for c in cases]
    recorded = read_outcomes(bag)
    assert recorded == read_outcomes_csv(workers_run / 'outcomes.csv')


def test_the_bag_reads_with_rosbags_and_mcap(workers_run: Path) -> None:
    from mcap.reader import make_reader
    from rosbags.rosbag2 import Reader

    bag = workers_run / 'bag'
    with Reader(bag) as reader:
        assert reader.message_count == 5 * N_CASES
        by_topic = collections.Counter(conn.topic for conn, _, _ in reader.messages())
    assert by_topic == {topic: N_CASES for topic in FCW_TOPICS}
    in_files = 0
    for path in sorted(bag.glob('*.mcap')):
        with open(path, 'rb') as handle:
            in_files += sum(1 for _ in make_reader(handle).iter_messages())
    assert in_files == 5 * N_CASES


def test_a_fresh_run_removes_the_parts_a_killed_run_left(case_file: Path, core_run: Path,
                                                          workers_run: Path,
                                                          tmp_path: Path) -> None:
    left = tmp_path / 'bag' / 'part_0'
    left.mkdir(parents=True)
    (left / 'part_0.mcap').write_bytes((workers_run / 'bag' / 'bag_0.mcap').read_bytes())
    _swept(case_file, tmp_path, '--workers', '2')
    assert not left.exists() and read_bag(tmp_path / 'bag').problems == []
    assert (tmp_path / 'outcomes.csv').read_bytes() == (core_run / 'outcomes.csv').read_bytes()


def test_an_existing_bag_directory_is_refused(cases: list[Case], tmp_path: Path) -> None:
    (tmp_path / 'bag').mkdir()
    with pytest.raises(FormatError, match='exists already'):
        run_graph_workers(cases, SMALL_GRID, workers=2, bag_path=tmp_path / 'bag')


def test_the_workers_do_not_change_this_process_environment(workers_run: Path) -> None:
    # the workers turn DDS discovery off for their own graphs only
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


# ---------------------------------------------------------------------- stop, fail, die

class _Rows:
    """A sink that keeps what it is given."""

    def __init__(self) -> None:
        self.parts: list[Any] = []

    def write(self, records: Any) -> int:
        self.parts.append(records)
        return len(records)

    def case_ids(self) -> list[str]:
        return [r.case_id for part in self.parts for r in part]


def _core_rows(cases: list[Case], ids: set[str]) -> list[Any]:
    return list(evaluate_cases_columns([c for c in cases if c.case_id in ids], SMALL_GRID))


def test_a_stopped_run_keeps_every_finished_case_in_case_order(cases: list[Case],
                                                               tmp_path: Path) -> None:
    sink, seen = _Rows(), []
    result = run_graph_workers(cases, SMALL_GRID, workers=2, sink=sink,
                               bag_path=tmp_path / 'bag', max_in_flight=1,
                               progress=seen.append, stop=lambda: bool(seen) and seen[-1] > 0)
    assert result.interrupted and not result.stalled
    written = sink.case_ids()
    assert set(written) == result.finished_ids   # every case is valid: each has rows
    order = [c.case_id for c in cases]
    ranks = [order.index(i) for i in dict.fromkeys(written)]
    assert ranks == sorted(ranks)
    assert list(join_records(*sink.parts)) == _core_rows(cases, set(written))
    # the bag of what was played is joined and whole
    contents = read_bag(tmp_path / 'bag')
    assert contents.problems == [] and len(list((tmp_path / 'bag').glob('*.mcap'))) == 2


def test_an_error_in_a_worker_reaches_the_caller_whole(cases: list[Case],
                                                       tmp_path: Path) -> None:
    params = tmp_path / 'bad.yaml'
    params.write_text('sensor:\n  ros__parameters:\n    sensor.visibility: nowhere\n')
    sink = _Rows()
    with pytest.raises(ParameterError, match='unknown value; allowed: centre') as raised:
        run_graph_workers(cases, SMALL_GRID, workers=2, sink=sink, params_file=str(params),
                          bag_path=tmp_path / 'bag')
    assert raised.value.name == 'sensor.visibility'   # the error itself, fields and all
    assert sink.parts == []
    assert not [p for p in (tmp_path / 'bag').iterdir() if p.is_dir()]   # nothing left over


def test_a_write_that_fails_ends_the_workers_and_leaves_the_bag_whole(
        cases: list[Case], tmp_path: Path) -> None:
    class FullDisk(_Rows):
        def write(self, records: Any) -> int:
            raise OutputError(str(tmp_path / 'outcomes.csv'), 'No space left on device')

    with pytest.raises(OutputError, match='No space left'):
        run_graph_workers(cases, SMALL_GRID, workers=2, sink=FullDisk(),
                          bag_path=tmp_path / 'bag')
    assert not [c for c in multiprocessing.active_children() if c.name.startswith('fcw graph')]
    assert (tmp_path / 'bag' / 'metadata.yaml').exists()
    assert not [p for p in (tmp_path / 'bag').iterdir() if p.is_dir()]
    assert read_bag(tmp_path / 'bag').problems == []


def test_a_worker_that_dies_loses_only_its_unfinished_cases(cases: list[Case],
                                                            tmp_path: Path) -> None:
    killed: list[int] = []

    def kill_the_second(_: int) -> None:   # at the first news of any worker
        for child in multiprocessing.active_children():
            if child.name == 'fcw graph 1' and not killed:
                os.kill(child.pid, signal.SIGKILL)   # nothing sent, nothing closed
                killed.append(child.pid)

    sink = _Rows()
    result = run_graph_workers(cases, SMALL_GRID, workers=2, sink=sink, max_in_flight=1,
                               bag_path=tmp_path / 'bag', progress=kill_the_second)
    assert killed
    lo, hi = shard_bounds(cases, 2)[0]
    first = {c.case_id for c in cases[lo:hi]}
    assert result.stalled and result.finished_ids == first == set(sink.case_ids())
    assert len(result.notes) == 1 and 'graph worker 1' in result.notes[0]
    assert f'exit status {-signal.SIGKILL}' in result.notes[0]
    assert '--resume' in result.notes[0]
    assert list(join_records(*sink.parts)) == _core_rows(cases, first)
    assert read_bag(tmp_path / 'bag').problems == []   # what the killed one wrote, if any


def test_workers_are_forked_only_from_a_process_where_no_ros_ran(tmp_path: Path) -> None:
    # once a node ran in this process (the tests before may or may not have run one here):
    # its DDS threads stay, so a forkserver
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context)
    rclpy.create_node('probe', context=context).destroy_node()
    rclpy.shutdown(context=context)
    assert graph_workers.start_method() == 'forkserver'
    script = (
        'import rclpy\n'
        'from fcw_ros.engines.graph_workers import start_method\n'
        'from fcw_ros.engines.graph_workers import _preload\n'
        '_preload()\n'
        'print(start_method())\n'
        'from rclpy.context import Context\n'
        'context = Context()\n'
        'rclpy.init(context=context)\n'
        'print(start_method())\n'
        'node = rclpy.create_node("probe", context=context)\n'
        'node.destroy_node()\n'
        'rclpy.shutdown(context=context)\n'
        'print(start_method())\n')
    proc = subprocess.run([PYTHON, '-c', script], env=subprocess_env(), capture_output=True,
                          text=True, timeout=60, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ['fork', 'forkserver', 'forkserver']


def test_objects_are_frozen_while_the_workers_fork_only() -> None:
    """_frozen keeps this process's objects out of the collector's reach while the workers
    are forked (their first collection would copy every inherited page), and gives them back
    afterwards, also when starting a worker failed."""
    import gc

    assert gc.get_freeze_count() == 0
    with graph_workers._frozen(True):
        assert gc.get_freeze_count() > 1000
    assert gc.get_freeze_count() == 0
    with pytest.raises(RuntimeError), graph_workers._frozen(True):
        raise RuntimeError('no worker')
    assert gc.get_freeze_count() == 0
    with graph_workers._frozen(False):
        assert gc.get_freeze_count() == 0


def test_forked_workers_leave_the_parent_unfrozen(case_file: Path, tmp_path: Path) -> None:
    """From a fresh process (forked workers), the rows equal the core's and nothing stays
    frozen in the parent."""
    script = (
        'import gc, sys\n'
        'from fcw_ros.engines.graph_workers import run_graph_workers, start_method\n'
        'from fcw_ros.io.read import read_cases\n'
        'from fcw_ros.core.params import PAPER_GRID\n'
        'cases = list(read_cases(sys.argv[1]).cases)\n'
        'print(start_method())\n'
        'result = run_graph_workers(cases, PAPER_GRID, workers=2)\n'
        'print(gc.get_freeze_count(), len(result.records))\n')
    proc = subprocess.run([PYTHON, '-c', script, str(case_file)], env=subprocess_env(),
                          capture_output=True, text=True, timeout=120, check=False)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.split() == ['fork', '0', str(N_CASES * 36)]   # the paper grid


@pytest.mark.slow
def test_sigint_to_the_sweep_ends_its_workers_and_resume_completes(
        case_file: Path, core_run: Path, tmp_path: Path) -> None:
    out = tmp_path / 'out'
    command = [PYTHON, '-m', 'fcw_ros.app.sweep', '--cases', str(case_file), '--out',
               str(out), '--quiet', '--workers', '2', '--max-in-flight', '1', *GRID_ARGS]
    proc = subprocess.Popen(command, env=subprocess_env(), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not (out / 'bag' / 'part_1').exists() and time.monotonic() < deadline:
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)   # the sweep only: it stops its workers
    _, err = proc.communicate(timeout=90)
    assert proc.returncode in (EXIT_INTERRUPTED, EXIT_OK), err
    assert not [p for p in (out / 'bag').iterdir() if p.is_dir()]   # parts joined
    assert read_bag(out / 'bag').problems == []
    resumed = subprocess.run([*command, '--resume'], env=subprocess_env(),
                             capture_output=True, text=True, timeout=120, check=False)
    assert resumed.returncode == EXIT_OK, resumed.stderr
    for name in ('outcomes.csv', 'summary.csv'):
        assert (out / name).read_bytes() == (core_run / name).read_bytes(), name
