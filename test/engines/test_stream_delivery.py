# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Lockstep whatever the order of delivery (shared/SPEC-stream.md 3, 4): over DDS one
message comes to the evaluator's and the player's subscriptions in either order, one at a
time; the player publishes the next step only when it has the step's brake request too, so
the pose of step k + 1 already shows a request of step k."""

from __future__ import annotations

from collections import deque
from collections.abc import Callable
from typing import Any

import pytest
from stream_helpers import short_cases

from fcw_ros.core.evaluate import run_sweep
from fcw_ros.core.params import ParamGrid
from fcw_ros.engines import Job
from fcw_ros.engines.stream import StreamEngine
from fcw_ros.nodes.stream import loop, topics as tp
from fcw_ros.nodes.stream.transport import DirectBus

ONE = ParamGrid(fovs_deg=(50.0,), triggers_s=(2.0,), reactions_s=(0.9,))


def _recording(base: type[DirectBus], poses: list[tuple[int, float, float, float]]
               ) -> type[DirectBus]:
    class Recorded(base):  # type: ignore[misc, valid-type]
        def __init__(self) -> None:
            super().__init__()
            self.taps.append(self._ego)

        def _ego(self, topic: str, msg: Any) -> None:
            if topic == tp.EGO:
                pose = msg.pose.pose.position
                poses.append((tp.ns_of(msg.header.stamp), pose.x, pose.y,
                              msg.twist.twist.linear.x))
    return Recorded


class OneAtATime(DirectBus):
    """Each message to its subscribers one at a time, the last subscribed first (the
    evaluator before the player), the step's condition checked after every delivery."""

    def __init__(self) -> None:
        super().__init__()
        self._deliveries: deque[tuple[Callable[[Any], None], Any]] = deque()

    def spin_until(self, done: Callable[[], bool], timeout_s: float) -> bool:
        while True:
            while self._queue:
                topic, msg = self._queue.popleft()
                if topic in self._latching:
                    self._latched[topic] = msg
                for tap in self.taps:
                    tap(topic, msg)
                self._deliveries.extend(
                    (callback, msg) for callback in reversed(self._subscribers.get(topic, [])))
            if done():
                return True
            if not self._deliveries:
                return False
            callback, msg = self._deliveries.popleft()
            callback(msg)


def _run(bus: type[DirectBus], cases: list[Any], monkeypatch: pytest.MonkeyPatch
         ) -> tuple[list[Any], list[tuple[int, float, float, float]]]:
    poses: list[tuple[int, float, float, float]] = []
    with monkeypatch.context() as patch:
        patch.setattr(loop, 'DirectBus', _recording(bus, poses))
        result = StreamEngine(transport='direct').run(Job(cases, ONE), None)
    return result.records, poses


def test_the_next_step_waits_for_the_players_brake_request(
        monkeypatch: pytest.MonkeyPatch) -> None:
    cases = short_cases(3, 2.2)
    records, poses = _run(DirectBus, cases, monkeypatch)
    one_at_a_time, its_poses = _run(OneAtATime, cases, monkeypatch)
    assert records == run_sweep(cases, ONE)
    assert any(r.brake_time_s is not None for r in records)   # the car brakes
    assert its_poses == poses          # every published pose, the braking ones too
    assert one_at_a_time == records
