# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``core`` engine: the grid straight on the core, in this process and worker processes.

:func:`evaluate_into`: chunks of cases in case order, each chunk's records given to the
sink as it finishes (``sweep --engine core`` and ``python -m fcw_ros.core``).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
import time

from fcw_ros.core.case import Case
from fcw_ros.core.columns import OutcomeColumns
from fcw_ros.core.evaluate import iter_sweep_columns, OutcomeRecord, Prepare, tuned_gc
from fcw_ros.core.params import ParamGrid
from fcw_ros.engines.base import EngineResult, Job, ProgressFn, RecordSink, StopFn

__all__ = ['CHUNK_CASES', 'CoreEngine', 'evaluate_into']

CHUNK_CASES = 256
"""Cases per worker in one chunk of :func:`evaluate_into`."""


def evaluate_into(writer: RecordSink | None, cases: Sequence[Case], grid: ParamGrid, *,
                  workers: int = 1, progress: Callable[[int], None] | None = None,
                  stop: Callable[[], bool] | None = None,
                  keep: bool = True, finished: set[str] | None = None,
                  prepare: Prepare | None = None) -> tuple[Sequence[OutcomeRecord], bool]:
    """Evaluate the cases task by task; each task's rows go to ``writer`` (flushed).

    Tasks of consecutive cases (:func:`~fcw_ros.core.evaluate.iter_sweep_columns`: at most
    :data:`CHUNK_CASES`, fewer for a small run so that every worker has work), in case
    order, under :func:`~fcw_ros.core.evaluate.tuned_gc`; with several workers one pool
    evaluates the next tasks while this process writes. An interrupted run keeps every
    task written. The rows reach the writer as
    :class:`~fcw_ros.core.columns.OutcomeColumns` (a sequence of records).

    :param writer: where the rows of each task are written (None writes nothing)
    :param cases: the cases
    :param grid: the grid
    :param workers: processes
    :param progress: called with the number of cases done so far (in this call)
    :param stop: polled before each task's rows are written; True ends the run early
    :param keep: return the records (False: only the writer gets them, for large runs)
    :param finished: if given, the ids of the finished cases are added to it
    :param prepare: what the worker processes make of each task's rows for the writer
        (:func:`~fcw_ros.core.evaluate.iter_sweep_columns`; e.g. the text of outcomes.csv)
    :returns: the records (case then grid order) and whether ``stop`` ended the run
    """
    parts: list[OutcomeColumns] = []
    grid.validate()
    interrupted = False
    with tuned_gc():
        tasks = iter_sweep_columns(cases, grid, workers=workers, task_cases=CHUNK_CASES,
                                   prepare=prepare)
        try:
            for lo, hi, chunk in tasks:
                if stop is not None and stop():
                    interrupted = True
                    break
                if writer is not None:
                    writer.write(chunk)
                if keep:
                    parts.append(chunk)
                if finished is not None:
                    finished.update(case.case_id for case in cases[lo:hi])
                if progress is not None:
                    progress(hi)
        finally:
            tasks.close()
    return (OutcomeColumns.concat(parts) if keep and parts else []), interrupted


@dataclass
class CoreEngine:
    """:param workers: processes of :func:`~fcw_ros.core.evaluate.run_sweep`"""

    workers: int = 1
    name: str = 'core'

    def run(self, job: Job, sink: RecordSink | None, *, progress: ProgressFn | None = None,
            stop: StopFn | None = None) -> EngineResult:
        start = time.perf_counter()
        finished: set[str] = set()
        records, interrupted = evaluate_into(sink, job.cases, job.grid, workers=self.workers,
                                             stop=stop, progress=progress,
                                             keep=job.keep_records, finished=finished,
                                             prepare=getattr(sink, 'prepare', None))
        return EngineResult(records if job.keep_records else [], finished,
                            interrupted=interrupted, seconds=time.perf_counter() - start)
