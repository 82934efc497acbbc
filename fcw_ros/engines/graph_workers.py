# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``graph`` engine over worker processes: one whole node graph per worker.

Each worker process runs the five nodes of :func:`~fcw_ros.engines.graph.run_graph` (its
own context, executor and bag) over one consecutive share of the cases, as the core
engine's workers each evaluate a share; this process writes their rows in case order and
joins their bags into one (:func:`fcw_ros.io.bag.join_bag_parts`: one MCAP file per
worker, read in case order).

The workers are forked from this process after the cases are loaded and rclpy and the nodes
are imported (nothing of ROS is initialised before the fork), so neither is done twice; in a
process where ROS already ran they start from a forkserver instead (:func:`start_method`).
Each worker's graph has DDS discovery off (``ROS_AUTOMATIC_DISCOVERY_RANGE=OFF``): its
nodes share one participant and see only each other, so graphs of the same topics in
several processes on one machine never exchange a message.

Stopping: SIGINT or SIGTERM (to this process, to a worker, or to the whole process group)
ends every worker as the one-process graph ends, its finished cases written and its bag
closed. A worker that dies (killed) loses only its unfinished cases: its rows written so
far stay, the run counts as stalled and ``--resume`` runs the rest.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
import contextlib
from dataclasses import dataclass, field
import gc
import importlib
import itertools
import multiprocessing
from multiprocessing.connection import Connection, wait
import os
from pathlib import Path
import sys
import threading
import time
from typing import Any

import numpy as np

from fcw_ros.core.case import Case
from fcw_ros.core.columns import join_records
from fcw_ros.core.errors import FcwError, OutputError
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.outputs import output_error
from fcw_ros.core.params import ParamGrid
from fcw_ros.engines.base import EngineResult, ProgressFn, RecordSink, StopFn
from fcw_ros.engines.graph import run_graph

__all__ = ['MAX_GRAPH_WORKERS', 'MIN_SHARD_CASES', 'OCCLUDER_WORK', 'case_work',
           'graph_workers', 'run_graph_workers', 'shard_bounds']

#: Fewest cases a worker graph is started for: a worker costs about 0.3 s of start-up
#: (its nodes, DDS participant and bag), about a hundred cases' work in the graph.
MIN_SHARD_CASES = 256
#: Most worker graphs by default (one per core up to this). Assumed, not measured beyond the
#: 2-core machine: each worker is a DDS participant, its executor and its own bag file.
MAX_GRAPH_WORKERS = 8
#: Seconds a worker is given to end after it was asked to stop, before it is terminated.
STOP_GRACE_S = 30.0
#: Least seconds between two progress reports of a worker.
PROGRESS_EVERY_S = 0.1


def graph_workers(requested: int | None, n_cases: int) -> int:
    """Worker graphs of a run: ``requested`` (at most one per case), or by default one per
    core (at most :data:`MAX_GRAPH_WORKERS`) but no more than one per
    :data:`MIN_SHARD_CASES` cases; at least 1.

    1 means the five nodes in this process (:func:`~fcw_ros.engines.graph.run_graph`).
    """
    if requested is not None:
        return max(1, min(requested, n_cases))
    cores = min(os.cpu_count() or 1, MAX_GRAPH_WORKERS)
    return max(1, min(cores, n_cases // MIN_SHARD_CASES))


#: The graph's work for a case with each occluder more, against one without: the sensor's
#: sight lines over every sample test each occluder. Measured on the default population in
#: two equal-count shares (one with 1159 occluders, the other 150, 0.6 s apart over about
#: 3.5 s): about 2.8 ms a case and 0.6 ms an occluder.
OCCLUDER_WORK = 0.2


def case_work(case: Case) -> float:
    """The estimated work of a case in the graph, in samples: every node handles each of
    them, the sensor each sample against each occluder (:data:`OCCLUDER_WORK`)."""
    return max(case.n_samples, 1) * (1.0 + OCCLUDER_WORK * len(case.occluders))


def shard_bounds(cases: Sequence[Case], n: int) -> list[tuple[int, int]]:
    """``n`` consecutive shares ``[lo, hi)`` of the cases, none empty, of about equal work:
    cut where the estimated work so far (:func:`case_work`) passes ``k / n`` of all of it.

    :raises ValueError: ``n`` < 1 or more shares than cases
    """
    if not 1 <= n <= max(len(cases), 1):
        raise ValueError(f'{n} shares of {len(cases)} cases')
    weight = np.cumsum([case_work(case) for case in cases], dtype=np.float64)
    cuts = [0]
    for k in range(1, n):
        cut = int(np.searchsorted(weight, weight[-1] * k / n, side='left')) + 1
        cuts.append(min(max(cut, cuts[-1] + 1), len(cases) - (n - k)))
    cuts.append(len(cases))
    return list(itertools.pairwise(cuts))


@dataclass
class _Options:
    """What every worker runs its graph with (inherited through the fork)."""

    grid: ParamGrid
    source: str
    params_file: str | None
    max_in_flight: int
    stall_timeout_s: float
    executor: str
    prepare: Any
    count: int
    """the cases of the whole run"""


@dataclass
class _Shard:
    """One worker as this process follows it."""

    index: int
    lo: int
    hi: int
    process: Any
    conn: Connection
    part: Path | None
    finished: int = 0
    parts: list[Sequence[OutcomeRecord]] = field(default_factory=list)
    """rows received, not yet written"""
    written: list[Sequence[OutcomeRecord]] = field(default_factory=list)
    """rows written (kept when the records are kept)"""
    written_ids: set[str] = field(default_factory=set)
    done: dict[str, Any] | None = None
    error: BaseException | None = None
    exitcode: int | None = None
    open: bool = True


class _PipeSink:
    """A worker's sink: the rows of its finished cases, prepared for the writer (the text of
    outcomes.csv), sent to the process that writes them."""

    def __init__(self, conn: Connection, prepare: Any):
        self.conn = conn
        self.prepare = prepare

    def write(self, records: Sequence[OutcomeRecord], /) -> int:
        if self.prepare is not None:
            self.prepare(records)
        self.conn.send(('rows', records))
        return len(records)


class _PipeProgress:
    """A worker's progress: its finished cases, sent at most every
    :data:`PROGRESS_EVERY_S`; ``restart`` once its graph is ready."""

    def __init__(self, conn: Connection):
        self.conn = conn
        self._sent = 0.0

    def __call__(self, n: int) -> None:
        now = time.monotonic()
        if now - self._sent >= PROGRESS_EVERY_S:
            self._sent = now
            self.conn.send(('progress', n))

    def restart(self) -> None:
        self.conn.send(('ready', 0))


class _Orphaned:
    """Whether the process that started this worker has ended (it was killed): asked at
    most every :data:`PROGRESS_EVERY_S`; True ends the worker's graph as a stop does."""

    def __init__(self) -> None:
        self._parent = multiprocessing.parent_process()
        self._asked = 0.0
        self._gone = False

    def __call__(self) -> bool:
        now = time.monotonic()
        if not self._gone and self._parent is not None and now - self._asked >= PROGRESS_EVERY_S:
            self._asked = now
            self._gone = not self._parent.is_alive()
        return self._gone


def _worker(cases: Sequence[Case], first: int, options: _Options, part: Path | None,
            conn: Connection, stop_event: Any) -> None:
    """A worker process: the graph over its cases; every row and the end sent on ``conn``."""
    from fcw_ros.process.signals import StopFlag  # noqa: PLC0415

    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'OFF'   # its graph alone (module doc)
    flag = StopFlag()   # SIGINT / SIGTERM end this graph cleanly, as in one process
    orphaned = _Orphaned()
    try:
        result = run_graph(
            cases, options.grid, source=options.source, sink=_PipeSink(conn, options.prepare),
            bag_path=part or '', params_file=options.params_file,
            max_in_flight=options.max_in_flight, stall_timeout_s=options.stall_timeout_s,
            executor=options.executor, progress=_PipeProgress(conn),
            stop=lambda: flag.is_set() or stop_event.is_set() or orphaned(),
            share=(first, options.count))
        # (its bag's message count is the joined bag's, read by the parent)
        conn.send(('done', {'finished': result.finished_ids, 'invalid': result.invalid,
                            'interrupted': result.interrupted, 'stalled': result.stalled,
                            'notes': result.notes}))
    except BaseException as exc:  # noqa: BLE001 (sent to the parent, which raises it)
        with contextlib.suppress(Exception):
            conn.send(('error', exc if isinstance(exc, FcwError) else
                       FcwError(f'{type(exc).__name__}: {exc}')))
    finally:
        conn.close()


#: What a forkserver (:func:`start_method`) imports once, before it forks any worker.
PRELOAD = ('rclpy.executors', 'rclpy.experimental', 'fcw_ros.engines.graph_workers',
           'fcw_ros.nodes.case_player', 'fcw_ros.nodes.driver_model', 'fcw_ros.nodes.evaluator',
           'fcw_ros.nodes.fcw', 'fcw_ros.nodes.sensor')


def start_method() -> str:
    """How the workers start: forked from this process when nothing of ROS has run in it
    yet (the ``sweep`` command: the cases and the imports are inherited, nothing is sent),
    else from a forkserver (a fresh process that only imports :data:`PRELOAD`), because a
    process forked from one where an rclpy context or DDS ran can hang on a lock a thread of
    theirs held at the fork (POSIX allows the child only async-signal-safe calls until it
    execs). The forkserver is started once per process and reused; the cases are then sent
    to each worker pickled.

    "Nothing of ROS has run": one Python thread, no Fast DDS thread (``dds.*``) and no
    rclpy context with logging configured; importing rclpy starts no such thing.
    """
    if threading.active_count() != 1:
        return 'forkserver'
    try:
        names = [Path(f'/proc/self/task/{task}/comm').read_text(encoding='utf-8')
                 for task in os.listdir('/proc/self/task')]
    except OSError:   # no procfs: the threads cannot be told
        return 'forkserver'
    if any(name.startswith('dds.') for name in names):
        return 'forkserver'
    rclpy_context = sys.modules.get('rclpy.context')
    if rclpy_context is not None and int(getattr(rclpy_context, 'g_logging_ref_count', 0)):
        return 'forkserver'
    return 'fork'


@contextlib.contextmanager
def _frozen(freeze: bool) -> Iterator[None]:
    """With ``freeze``, every object of this process out of the collector's reach while the
    workers are forked: their first collection (``tuned_gc`` in ``run_graph``) would
    otherwise write the header of every inherited object and so copy its page (39 ms per
    worker after loading the default population; 0.5 ms frozen). CPython's ``gc.freeze``
    documents this use; the objects are unfrozen here afterwards."""
    if freeze:
        gc.freeze()
    try:
        yield
    finally:
        if freeze:
            gc.unfreeze()


def _preload() -> None:
    """Import :data:`PRELOAD` here, before the fork (no ROS context is created: that
    happens in the workers)."""
    for name in PRELOAD:
        importlib.import_module(name)


def run_graph_workers(cases: Sequence[Case], grid: ParamGrid, *, workers: int,
                      source: str = '', sink: RecordSink | None = None,
                      bag_path: str | Path = '', params_file: str | None = None,
                      max_in_flight: int = 64, stall_timeout_s: float = 60.0,
                      executor: str = 'events', progress: ProgressFn | None = None,
                      stop: StopFn = lambda: False, keep: bool = True) -> EngineResult:
    """The cases over ``workers`` node graphs, one per worker process (module doc).

    The rows reach ``sink`` in case order: a worker's as it finishes them once every
    worker before it has ended, the others kept until then. The options are those of
    :func:`~fcw_ros.engines.graph.run_graph`; the bag (``bag_path``) is one rosbag2
    directory with one MCAP file per worker.

    :param workers: worker graphs (at least 2; at most one per case)
    :param keep: return the records (False: only the sink gets them, for large runs)
    :raises FcwError: what a worker raised (a bad node parameter, a full disk), after the
        rows of every finished case were written
    """
    from fcw_ros.io.bag import check_new_bag, join_bag_parts  # noqa: PLC0415

    start = time.perf_counter()
    method = start_method()
    context: Any = multiprocessing.get_context(method)
    if method == 'fork':
        _preload()
    else:
        context.set_forkserver_preload(list(PRELOAD))
    bag = Path(bag_path) if bag_path else None
    if bag is not None:
        check_new_bag(bag)   # as the evaluator node refuses it
        try:
            bag.mkdir(parents=True)
        except OSError as exc:
            raise output_error(bag, exc) from None
    options = _Options(grid, source, params_file, max_in_flight, stall_timeout_s, executor,
                       getattr(sink, 'prepare', None), len(cases))
    stop_event = context.Event()
    shards: list[_Shard] = []
    failed = True
    messages = 0
    try:
        with _frozen(method == 'fork'):
            for k, (lo, hi) in enumerate(shard_bounds(cases, workers)):
                receive, send = context.Pipe(duplex=False)
                part = bag / f'part_{k}' if bag is not None else None
                process = context.Process(
                    target=_worker, name=f'fcw graph {k}', daemon=True,
                    args=(cases[lo:hi], lo, options, part, send, stop_event))
                try:
                    process.start()
                except OSError as exc:   # no process left, a forkserver that died ...
                    raise FcwError(f'cannot start graph worker {k} ({method}): '
                                   f'{type(exc).__name__}: {exc}') from exc
                finally:
                    send.close()
                shards.append(_Shard(k, lo, hi, process, receive, part))
        interrupted = _follow(shards, sink, progress, stop, stop_event, stall_timeout_s, keep)
        failed = False
    finally:
        stop_event.set()
        _end(shards)
        if bag is not None:   # also when a write failed here: the bag is whole
            try:
                messages = join_bag_parts(bag, [s.part for s in shards if s.part is not None])
            except OutputError:
                if not failed:
                    raise
    for shard in shards:
        if shard.error is not None:
            raise shard.error
    return _result(cases, shards, interrupted, time.perf_counter() - start, messages,
                   str(bag) if bag is not None else None)


def _follow(shards: list[_Shard], sink: RecordSink | None, progress: ProgressFn | None,
            stop: StopFn, stop_event: Any, stall_timeout_s: float, keep: bool) -> bool:
    """Take what the workers send until every one has ended; the rows to ``sink`` in case
    order. :returns: whether ``stop`` ended the run."""
    interrupted, ready, last_news = False, False, time.monotonic()
    writing = 0   # the first shard whose rows are not all written
    while any(s.open for s in shards):
        if not interrupted and stop():
            interrupted = True
            stop_event.set()
        by_conn = {s.conn: s for s in shards if s.open}
        for conn in wait(list(by_conn), timeout=0.1):
            shard = by_conn[conn]   # type: ignore[index]
            try:
                kind, value = shard.conn.recv()
            except (EOFError, OSError):
                shard.open = False
                continue
            last_news = time.monotonic()
            if kind == 'rows':
                shard.parts.append(value)
            elif kind == 'progress':
                shard.finished = value
            elif kind == 'ready' and not ready:
                ready = True
                restart = getattr(progress, 'restart', None)
                if callable(restart):
                    restart()
            elif kind == 'done':
                shard.done = value
                shard.finished = len(value['finished'])
            elif kind == 'error':
                shard.error = value
                stop_event.set()   # the others end as on SIGINT; their rows are kept
        if time.monotonic() - last_news > stall_timeout_s + STOP_GRACE_S:
            stop_event.set()   # every worker silent (hung): it would have given up by now
            break
        writing = _write_ready(shards, writing, sink, keep)
        if progress is not None:
            progress(sum(s.finished for s in shards))
    _write_ready(shards, writing, sink, keep, final=True)
    return interrupted


def _write_ready(shards: list[_Shard], writing: int, sink: RecordSink | None, keep: bool, *,
                 final: bool = False) -> int:
    """Write the rows that can go in case order: those of the first worker that has not
    ended, once every one before it has (with ``final``, every row left: what the workers
    after one that failed had finished). :returns: the first worker not wholly written."""
    for k, shard in enumerate(shards):
        if k > writing and not final:
            break
        parts, shard.parts = shard.parts, []
        for rows in parts:   # as they came: each with the text its worker prepared
            if sink is not None:
                sink.write(rows)
            shard.written_ids.update(_case_ids(rows))
            if keep:
                shard.written.append(rows)
        if k == writing and not shard.open:
            writing += 1
    return writing


def _case_ids(rows: Sequence[OutcomeRecord]) -> list[str]:
    case_ids = getattr(rows, 'case_ids', None)
    return case_ids() if callable(case_ids) else [r.case_id for r in rows]


def _end(shards: list[_Shard]) -> None:
    """Wait for every worker (asked to stop already); terminate one that does not end."""
    deadline = time.monotonic() + STOP_GRACE_S
    for shard in shards:
        shard.process.join(max(0.0, deadline - time.monotonic()))
        if shard.process.is_alive():
            shard.process.terminate()
            shard.process.join(5.0)
        shard.exitcode = shard.process.exitcode
        shard.conn.close()


def _result(cases: Sequence[Case], shards: list[_Shard], interrupted: bool, seconds: float,
            messages: int, bag: str | None) -> EngineResult:
    finished: set[str] = set()
    invalid: dict[str, str] = {}
    notes: list[str] = []
    stalled = False
    for shard in shards:
        if shard.done is None:   # killed, or terminated when it did not end
            stalled = True
            notes.append(
                f'graph worker {shard.index} (cases {shard.lo + 1}-{shard.hi}, '
                f'{cases[shard.lo].case_id!r} to {cases[shard.hi - 1].case_id!r}) ended '
                f'with exit status {shard.exitcode} before its last case: the cases it '
                'had not finished are not evaluated (--resume runs them)')
            finished |= shard.written_ids
            continue
        finished |= shard.done['finished']
        invalid.update(shard.done['invalid'])
        stalled = stalled or shard.done['stalled']
        interrupted = interrupted or shard.done['interrupted']
        notes.extend(shard.done['notes'])
    records = join_records(*(part for shard in shards for part in shard.written))
    return EngineResult(records, finished, invalid, interrupted, stalled, seconds, messages,
                        bag, notes)
