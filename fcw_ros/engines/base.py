# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The one protocol every sweep engine follows: cases and a grid in, outcome records out.

An engine runs :class:`Job` (the cases, the grid, and the model configuration) and hands
the outcome records of every finished case to a :class:`RecordSink` as soon as they are
known -- in whatever order they finish; the command line puts them in case order at the
end. It calls ``progress(cases_done)`` as cases finish and polls ``stop()``; when ``stop``
becomes true it returns early with ``interrupted`` set, having given the sink every record
it finished (never half a case). What it did comes back as an :class:`EngineResult`.

Engines: ``core`` (:mod:`fcw_ros.engines.core`, in this process with worker processes),
``graph`` (:mod:`fcw_ros.engines.graph`, the ROS 2 nodes composed in one process),
``dask`` (:mod:`fcw_ros.engines.dask`, a Dask cluster).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Protocol

from fcw_ros.core.case import Case
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.params import ParamGrid

__all__ = ['Engine', 'EngineResult', 'Job', 'ProgressFn', 'RecordSink', 'StopFn']

ProgressFn = Callable[[int], None]
"""Called with the number of cases finished so far in this run."""
StopFn = Callable[[], bool]
"""Polled by the engine; True asks it to stop after the work in hand."""


class RecordSink(Protocol):
    """Where an engine puts the records of finished cases (an outcomes writer)."""

    def write(self, records: Sequence[OutcomeRecord], /) -> int:
        """Store the records (all combinations of one or more whole cases)."""
        ...


@dataclass(frozen=True)
class Job:
    """What to run.

    :param cases: the cases, in the order the results should finally be written
    :param grid: the parameter grid
    :param keep_records: also return every record in :attr:`EngineResult.records`
        (False for large runs: the records are then only in the sink)
    """

    cases: Sequence[Case]
    grid: ParamGrid
    keep_records: bool = True


@dataclass
class EngineResult:
    """What an engine did.

    :param records: every record given to the sink, in the order given (empty unless
        :attr:`Job.keep_records`)
    :param finished_ids: cases with all their outcomes (valid or answered invalid)
    :param invalid: case id -> reason, for cases the engine answered as invalid
    :param interrupted: ``stop`` ended the run early
    :param stalled: the engine gave up waiting (graph: nothing came for the stall timeout;
        stream: a stage did not answer a step in time)
    :param seconds: wall time of the run
    :param messages: messages recorded in a bag (graph), else 0
    :param bag: the bag written, if any
    :param notes: things the run saw that the user should know (stream: answers twice or of
        another case, stalled cases, real time); printed and kept in errors.txt
    :param steps: simulated steps (stream), else 0
    :param stalled_cases: stream: the cases given to the sink with ``not_evaluated`` rows
        (reason ``stalled``), in run order; they are not in ``finished_ids``
    :param stalled_rows: stream: the number of those rows
    """

    records: Sequence[OutcomeRecord]
    finished_ids: set[str]
    invalid: dict[str, str] = field(default_factory=dict)
    interrupted: bool = False
    stalled: bool = False
    seconds: float = 0.0
    messages: int = 0
    bag: str | None = None
    notes: list[str] = field(default_factory=list)
    steps: int = 0
    stalled_cases: list[str] = field(default_factory=list)
    stalled_rows: int = 0


class Engine(Protocol):
    """A way to run a sweep (see the module docstring)."""

    name: str

    def run(self, job: Job, sink: RecordSink | None, *, progress: ProgressFn | None = None,
            stop: StopFn | None = None) -> EngineResult:
        """Run ``job``; the records of each finished case go to ``sink`` at once."""
        ...
