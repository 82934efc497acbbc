# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``stream`` engine: every case in closed loop on simulated time (shared/SPEC-stream.md).

A thin adapter: the lockstep run is :func:`fcw_ros.nodes.stream.loop.run_cases`. The records
of each case go to the sink as soon as the case is done, in case order. A case a stage
stalled on has its ``not_evaluated`` rows with reason ``stalled`` (beside the rows of the
combinations evaluated before the stall): it is reported in :attr:`EngineResult.notes`
and :attr:`EngineResult.stalled_cases`, is not among the finished cases (so the run ends
with status 1), and ``--resume`` drops its rows and runs it again.
"""

from __future__ import annotations

from dataclasses import dataclass
import time

from fcw_ros.core.case import Case
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.engines.base import EngineResult, Job, ProgressFn, RecordSink, StopFn
from fcw_ros.nodes.stream.options import StreamOptions

__all__ = ['StreamEngine']


@dataclass
class StreamEngine(StreamOptions):
    """The stream engine, with the options of :class:`~fcw_ros.nodes.stream.options.
    StreamOptions` (see there)."""

    name: str = 'stream'

    def run(self, job: Job, sink: RecordSink | None, *, progress: ProgressFn | None = None,
            stop: StopFn | None = None) -> EngineResult:
        from fcw_ros.nodes.stream.loop import run_cases  # noqa: PLC0415

        start = time.perf_counter()
        grid = job.grid
        kept: list[OutcomeRecord] = []

        def deliver(case: Case, records: list[OutcomeRecord]) -> None:
            if sink is not None and records:
                sink.write(records)
            if job.keep_records:
                kept.extend(records)

        run = run_cases(job.cases, grid, options=self, deliver=deliver, progress=progress,
                        stop=stop)
        notes = list(run.notes)
        if self.realtime is not None:
            notes.insert(0, f'--realtime {self.realtime:g}: steps on a wall-clock timer without '
                         'waiting; the outcomes may depend on the machine load')
        return EngineResult(kept, run.finished, interrupted=run.interrupted,
                            stalled=bool(run.stalled), stalled_cases=list(run.stalled),
                            stalled_rows=run.stalled_rows,
                            seconds=time.perf_counter() - start,
                            messages=run.messages, bag=self.bag_path or None, notes=notes,
                            steps=run.steps)
