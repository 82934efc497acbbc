# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``dask`` engine: the core evaluation on a Dask cluster (dask.distributed).

``sweep --engine dask`` without ``--scheduler`` starts a ``LocalCluster`` sized to this
machine (one single-threaded worker process per core, or ``--workers N``); with
``--scheduler ADDRESS`` it connects to a running scheduler (``dask scheduler`` and
``dask worker`` started by hand, or any Dask deployment) whose workers can import
``fcw_ros``.

The cases go out in chunks of ``chunk_cases`` (one task per chunk, at most
``max_in_flight`` chunks submitted at a time, so the client's memory stays bounded), each
chunk as the bytes of a case store (:func:`fcw_ros.io.store.encode_store`: the scheduler
passes bytes on without rebuilding Case objects). Each task evaluates its chunk in one
worker (:func:`evaluate_chunk`) and sends back the records as
:class:`~fcw_ros.core.columns.OutcomeColumns` with what the writer takes of them made
there too (the sink's ``prepare``: the text of outcomes.csv, or the Arrow table of the
Parquet dataset), so the client only writes them. Results come straight from the workers
(``direct_to_workers`` on a LocalCluster) and are streamed back with ``as_completed``:
each chunk's records go to the sink as soon as the chunks before it are there (the file
stays in case order), and the progress bar counts finished chunks. A worker that dies
takes its tasks with it; the scheduler recomputes them on another worker (Dask's own
recovery of lost tasks, plus ``retries`` for a task that raised), so every outcome
arrives exactly once.
``stop()`` (SIGINT) cancels what has not finished and keeps every finished chunk.

Every record is computed by the same function as in the ``core`` engine, so the outcomes
are equal to ``--engine core`` exactly.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import os
import time
from typing import Any
import uuid

from fcw_ros.core.case import Case
from fcw_ros.core.columns import OutcomeColumns
from fcw_ros.core.errors import FormatError, ParameterError
from fcw_ros.core.evaluate import Prepare, tuned_gc
from fcw_ros.core.params import ParamGrid
from fcw_ros.engines.base import EngineResult, Job, ProgressFn, RecordSink, StopFn
from fcw_ros.io.store import encode_store

__all__ = ['DaskEngine', 'MAX_CHUNK_CASES', 'MIN_CHUNK_CASES', 'chunk_size', 'evaluate_chunk']

MAX_CHUNK_CASES = 256
"""Largest automatic chunk: with the paper grid about 0.2 s of work on one core and 9 MB
of cases, so that the cost per task (submitting, scheduling, one message each way: a few
ms in all) is small beside the work, while a lost worker costs little (docs/scale.md)."""
MIN_CHUNK_CASES = 16
"""Smallest automatic chunk (below it the cost per task starts to count)."""


def chunk_size(n_cases: int, n_workers: int) -> int:
    """The automatic chunk: about 8 tasks per worker (so the end of a run is not
    ragged and work can move off a slow or lost worker), within
    :data:`MIN_CHUNK_CASES`-:data:`MAX_CHUNK_CASES` cases."""
    per_task = -(-max(1, n_cases) // (8 * max(1, n_workers)))
    return max(MIN_CHUNK_CASES, min(MAX_CHUNK_CASES, per_task))


def evaluate_chunk(cases: bytes | bytearray | Sequence[Case], grid: ParamGrid,
                   prepare: Prepare | None = None) -> OutcomeColumns:
    """One task: the grid over a chunk of cases.

    :param cases: the cases, or the bytes of a case store holding them
        (:func:`fcw_ros.io.store.encode_store`: plain bytes pass through the scheduler
        without being unpickled and pickled again as Case objects would be)
    :param prepare: what the writer takes of the rows, made here in the worker and kept in
        the columns returned (the sink's ``prepare``: the text of outcomes.csv, the Arrow
        table of the Parquet dataset; :meth:`~fcw_ros.core.columns.OutcomeColumns.prepared`),
        so that the client only writes
    :returns: the records as :class:`~fcw_ros.core.columns.OutcomeColumns`
    """
    from fcw_ros.core.evaluate import evaluate_cases_columns  # noqa: PLC0415

    if isinstance(cases, (bytes, bytearray)):
        from fcw_ros.io.store import decode_store  # noqa: PLC0415

        cases = decode_store(cases, 'a chunk of cases')
    records = evaluate_cases_columns(cases, grid)
    if prepare is not None:
        prepare(records)
    return records


@dataclass
class DaskEngine:
    """:param scheduler: address of a running scheduler (``tcp://host:8786``); None
        starts a LocalCluster
    :param workers: LocalCluster worker processes (None: one per core)
    :param chunk_cases: cases per task (None: :func:`chunk_size`)
    :param max_in_flight: chunks submitted and not yet received (None: 4 per worker)
    :param retries: extra tries of a task that raised (a lost worker is handled by the
        scheduler without counting against them)
    :param connect_timeout_s: how long to try to reach ``scheduler``
    """

    scheduler: str | None = None
    workers: int | None = None
    chunk_cases: int | None = None
    max_in_flight: int | None = None
    retries: int = 2
    connect_timeout_s: float = 20.0
    name: str = 'dask'

    def _client(self) -> tuple[Any, Any]:
        try:
            from distributed import Client, LocalCluster  # noqa: PLC0415
        except ImportError as exc:  # pragma: no cover - dask is a dependency
            raise ParameterError('engine', f'--engine dask needs dask.distributed ({exc})'
                                 ) from None
        if self.scheduler:
            try:
                return Client(self.scheduler, timeout=f'{self.connect_timeout_s}s'), None
            except (OSError, TimeoutError) as exc:
                raise ParameterError('scheduler', f'cannot connect to the Dask scheduler '
                                     f'{self.scheduler!r} ({exc})') from None
        n = self.workers or os.cpu_count() or 1
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
        # results come straight from the workers, not relayed by the scheduler (which
        # shares this process and its GIL with the writer)
        return Client(cluster, direct_to_workers=True), cluster

    def run(self, job: Job, sink: RecordSink | None, *, progress: ProgressFn | None = None,
            stop: StopFn | None = None) -> EngineResult:
        from distributed import as_completed  # noqa: PLC0415

        if self.chunk_cases is not None and self.chunk_cases < 1:
            raise ParameterError('chunk_cases', f'must be >= 1, got {self.chunk_cases}')
        start = time.perf_counter()
        cases = job.cases
        client, cluster = self._client()
        keep = job.keep_records
        prepare = getattr(sink, 'prepare', None)
        parts: list[OutcomeColumns] = []
        finished: set[str] = set()
        interrupted = False
        try:
            n_workers = max(1, len(client.scheduler_info().get('workers', {})))
            size = self.chunk_cases or chunk_size(len(cases), n_workers)
            bounds = [(lo, min(lo + size, len(cases))) for lo in range(0, len(cases), size)]
            window = self.max_in_flight or 4 * n_workers
            token = uuid.uuid4().hex[:12]
            futures: dict[Any, int] = {}
            pending = as_completed()
            next_chunk = 0
            arrived: dict[int, Any] = {}
            chunk_ids: dict[int, list[str]] = {}   # case ids of the chunks in flight
            in_order = 0          # chunks before this one have gone to the sink
            done_cases = 0

            def submit() -> None:
                nonlocal next_chunk
                while next_chunk < len(bounds) and len(futures) < window:
                    lo, hi = bounds[next_chunk]
                    chunk = cases[lo:hi]   # built once (a RepeatedCases slice makes its cases)
                    chunk_ids[next_chunk] = [case.case_id for case in chunk]
                    try:
                        payload: bytearray | list[Case] = encode_store(chunk)
                    except FormatError:     # a field JSON cannot hold (a NaN in meta, say):
                        payload = list(chunk)   # the Case objects, pickled
                    future = client.submit(evaluate_chunk, payload, job.grid, prepare,
                                           key=f'fcw-chunk-{token}-{next_chunk}',
                                           retries=self.retries, pure=False)
                    futures[future] = next_chunk
                    pending.add(future)
                    next_chunk += 1

            def deliver(index: int) -> None:
                ids = chunk_ids.pop(index)
                chunk = arrived.pop(index)
                if sink is not None and len(chunk):
                    sink.write(chunk)     # its text or table made by the worker (prepare)
                if keep:
                    parts.append(chunk)
                finished.update(ids)

            with tuned_gc():
                submit()
                for future in pending:
                    index = futures.pop(future)
                    arrived[index] = future.result()
                    future.release()
                    done_cases += bounds[index][1] - bounds[index][0]
                    while in_order in arrived:
                        deliver(in_order)
                        in_order += 1
                    if progress is not None:
                        progress(done_cases)
                    if stop is not None and stop() and (futures or next_chunk < len(bounds)):
                        interrupted = True
                        break
                    submit()
                for future in list(futures):
                    future.cancel()
                for index in sorted(arrived):    # finished after a gap (interrupted run)
                    deliver(index)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
        records = OutcomeColumns.concat(parts) if parts else []
        return EngineResult(records, finished, interrupted=interrupted,
                            seconds=time.perf_counter() - start)
