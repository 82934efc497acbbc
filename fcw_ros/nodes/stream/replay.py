# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A recorded stream run replayed into the evaluator (shared/SPEC-stream.md 6).

The bag of ``sweep --engine stream`` holds every run (one case at one combination) on its
own interval of simulated time, opened by the run's occluders, in the order of the grid
(:func:`fcw_ros.nodes.stream.loop.case_records`). :func:`replay_records` hands each run's
messages, as recorded (decoded by rosbags, no rclpy message needed), to a fresh
:class:`~fcw_ros.nodes.stream.evaluator.StreamEvaluator` on a direct bus and rebuilds the
outcome records of the cases the bag holds, which equal the run's outcomes.csv rows.
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
import os
from typing import Any

from fcw_ros.core.case import Case
from fcw_ros.core.errors import FormatError
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.models.keys import ModelConfig
from fcw_ros.core.models.pipeline import CaseWork
from fcw_ros.core.params import ParamGrid
from fcw_ros.io.bag import iter_bag_messages
from fcw_ros.nodes.stream import topics as tp
from fcw_ros.nodes.stream.evaluator import RunResult, StreamEvaluator
from fcw_ros.nodes.stream.loop import case_records
from fcw_ros.nodes.stream.transport import DirectBus

__all__ = ['recorded_runs', 'replay_records']

_INPUTS = (tp.EGO, tp.OBJECTS, tp.DETECTIONS, tp.FCW_STATE, tp.BRAKE_REQUEST)


def recorded_runs(path: str | os.PathLike[str]) -> Iterator[tuple[str, int, list[Any]]]:
    """``(case_id, first stamp, messages)`` of every run in the bag, in order; messages as
    ``(topic, message)`` of the evaluator's input topics."""
    current: tuple[str, int] | None = None
    messages: list[Any] = []
    for item in iter_bag_messages(path, [tp.OCCLUDERS, *_INPUTS]):
        if item.topic == tp.OCCLUDERS:
            if current is not None:
                yield current[0], current[1], messages
            current = (item.message.case_id, tp.ns_of(item.message.header.stamp))
            messages = []
        elif current is not None:
            messages.append((item.topic, item.message))
    if current is not None:
        yield current[0], current[1], messages


def replay_records(path: str | os.PathLike[str], cases: Sequence[Case], grid: ParamGrid
                   ) -> list[OutcomeRecord]:
    """The outcome records of the cases whose runs the bag holds, from its messages.

    :raises FormatError: a run of the bag is not the one the grid expects there
    """
    by_id = {case.case_id: case for case in cases}
    runs = recorded_runs(path)
    records: list[OutcomeRecord] = []
    pending = next(runs, None)
    while pending is not None:
        case = by_id.get(pending[0])
        if case is None:
            raise FormatError(str(path), f'run of case {pending[0]!r}, not among the cases')
        state = {'run': pending}

        def run_group(work: CaseWork, config: ModelConfig, fov: float, trigger: float,
                      reactions: Sequence[float], case: Case = case,
                      state: dict[str, Any] = state) -> list[RunResult | None]:
            results: list[RunResult | None] = []
            for reaction in reactions:
                run = state['run']
                if run is None or run[0] != case.case_id:
                    raise FormatError(str(path), f'case {case.case_id!r}: fewer runs than the '
                                      'grid has')
                bus = DirectBus()
                evaluator = StreamEvaluator(bus, tp.STAGES, lambda text: None)
                evaluator.begin(work, config, run[1], reaction_s=float(reaction))
                publishers = {topic: bus.publisher(topic, None, None) for topic in _INPUTS}
                for topic, msg in run[2]:
                    publishers[topic](msg)
                    bus.spin_until(lambda: True, 0.0)
                if evaluator.result is None:
                    raise FormatError(str(path), f'case {case.case_id!r}: a run without its '
                                      'end')
                results.append(evaluator.result)
                state['run'] = next(runs, None)
            return results

        found, stalled = case_records(case, grid, run_group)
        assert not stalled   # every run has its end (checked above)
        records.extend(found)
        pending = state['run']
    return records
