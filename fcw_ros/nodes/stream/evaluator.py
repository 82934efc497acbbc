# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The stream evaluator (shared/SPEC-stream.md 4): the outcome of one run, step by step.

It joins, per step, the car, the road users and the answer of every stage
(:class:`~fcw_ros.nodes.stream.stages.StepJoin`; answers twice or of another case are
reported). From the first applied brake request on it tests the two boxes at every step
(:func:`fcw_ros.core.geometry.boxes_intersect`, SPEC.md 6): the first contact ends the run
(mitigated, or no effect when the speed is not lower than the original impact speed), a
car that stands ends it avoided. Before any applied braking the car is on its original
track, whose contact is the case's first contact at t = 0. Whether a request is applied is
the vehicle model's rule (:class:`~fcw_ros.nodes.stream.player.VehicleModel`, mirrored
here from the requests the stream carried).

A run in which nothing brakes before t = 0 goes on after it (the car on its path
extension) until the warning, AEB and brake times that a decision before the impact can
still bring have come (the latest: the warning plus the reaction, ``sensor.latency_s``, and
for an AEB ``sensor.latency_s + aeb.latency_s``), so that the reasons of SPEC 4 and
SPEC-models come from the times the streams carried: ``brake_after_impact`` (a request at or
after 0 from a warning or AEB decision before it), ``warning_after_impact``, ``not_detected``
and ``no_threat_predicted`` (the sensor's ``seen`` before 0).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from fcw_ros.core.case import Case, DT
from fcw_ros.core.errors import CaseError
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.fcw import TIME_DECIMALS
from fcw_ros.core.geometry import boxes_intersect, CONTACT_TOL_M
from fcw_ros.core.models.keys import ModelConfig
from fcw_ros.core.models.pipeline import (
    BRAKE_AFTER_IMPACT,
    CaseWork,
    NO_THREAT_PREDICTED,
    NOT_DETECTED,
    WARNING_AFTER_IMPACT,
)
from fcw_ros.core.models.stages import AEB_TRIGGER, SYSTEM, TTC
from fcw_ros.core.outcome import AVOIDED, MITIGATED, NO_EFFECT, NO_SPEED_REDUCTION
from fcw_ros.io.messages import encode_outcomes, outcomes_from_msg
from fcw_ros.nodes.stream import topics as tp
from fcw_ros.nodes.stream.player import step_time, VehicleModel
from fcw_ros.nodes.stream.stages import Report, StageSettings, StepJoin

__all__ = ['EvaluatorProcess', 'RemoteEvaluator', 'RunResult', 'StreamEvaluator']


def _answer_types() -> dict[str, Any]:
    from nav_msgs.msg import Odometry  # noqa: PLC0415

    from fcw_msgs.msg import BrakeRequest, FcwState, StreamDetections, StreamObjects  # noqa: PLC0415

    return {tp.EGO: Odometry, tp.OBJECTS: StreamObjects, tp.DETECTIONS: StreamDetections,
            tp.FCW_STATE: FcwState, tp.BRAKE_REQUEST: BrakeRequest}

_HALF = 0.5 * DT


@dataclass(frozen=True)
class RunResult:
    """What one closed-loop run gave (the columns of its outcomes row).

    :param outcome: avoided, mitigated, no_effect
    :param reason: '' or the no-effect reason
    :param warning_time_s: the FCW's first warning step before 0 (None: none)
    :param brake_time_s: the first brake request's step (None: none)
    :param source: who asked first: driver, aeb or ''
    :param impact_speed_mps: the car's speed at the contact (0 when avoided)
    :param speed_reduction_mps: the original impact speed minus it
    :param steps: steps the run took
    """

    outcome: str
    reason: str
    warning_time_s: float | None
    brake_time_s: float | None
    source: str
    impact_speed_mps: float
    speed_reduction_mps: float
    steps: int


class StreamEvaluator:
    """The outcome of each run (see the module docstring).

    :param port: its transport port
    :param stages: the stages whose answers it waits for (topics of
        :data:`~fcw_ros.nodes.stream.tp.ANSWER_TOPICS`)
    :param report: where answers twice or of another case are reported
    """

    def __init__(self, port: Any, stages: tuple[str, ...], report: Report,
                 answered: Callable[[int], None] | None = None):
        types = _answer_types()
        topics = (tp.EGO, tp.OBJECTS, *(tp.ANSWER_TOPICS[s] for s in stages))
        self._answered = answered
        self.join = StepJoin('evaluator', topics,
                             self._step if answered is None else self._step_answered, report)
        for topic in topics:
            port.subscribe(topic, types[topic], self.join.on(topic), tp.step_qos())
        self.stages = stages
        self.report = report
        self.done_step = -1
        self.result: RunResult | None = None

    def begin(self, work: CaseWork, config: ModelConfig, base_ns: int, *,
              reaction_s: float) -> None:
        """A new run of ``work.case`` from ``base_ns`` with the driver's ``reaction_s``."""
        self.case: Case = work.case
        self.config = config
        self.vehicle = VehicleModel(work, config)
        self.base_ns = base_ns
        self.done_step = -1
        self.result = None
        self.v_orig = float(self.case.car.track.speed[-1])
        system = SYSTEM.model(config.system)
        self.system = system
        # whether a detected case without a decision is not_detected (the ideal TTC's rule)
        # rather than no_threat_predicted: not so for a predicted TTC, nor for the AEB alone
        # on the brake threat number (SPEC-models-2 M10, which predicts a distance)
        self.ideal = TTC.model(config.fcw_ttc).ideal and not (
            system.aeb and not system.driver
            and AEB_TRIGGER.model(config.aeb_trigger).brake_threat is not None)
        self.latency_s = float(config.sensor_latency_s)
        self.aeb_latency_s = float(config.aeb_latency_s)
        self.reaction_s = float(reaction_s)
        self.warning_k: int | None = None
        self.brake_k: int | None = None
        self.source = ''
        self.seen_before = False
        self._last: dict[str, Any] = {}
        self.join.begin(self.case.case_id, base_ns)

    def has_answer(self, stamp: int, topic: str) -> bool:
        """Whether ``topic`` has answered the step ``stamp``."""
        return self.join.has(stamp, topic)

    def force(self, stamp: int) -> None:
        """Real time: evaluate step ``stamp`` now, a missing answer replaced by the last one
        received in this run (none: nothing seen, no warning, no braking)."""
        if self.result is not None or stamp <= self.join.last_ns:
            return
        parts = self.join.take(stamp)
        for topic, msg in parts.items():
            self._last[topic] = msg
        merged = {**self._last, **parts}
        if tp.EGO in merged and tp.OBJECTS in merged:
            self._step(stamp, merged)

    @property
    def last_parts(self) -> dict[str, Any]:
        """The latest message of each joined topic in this run."""
        return self._last

    @property
    def finished(self) -> bool:
        return self.result is not None

    def _time(self, k: int) -> float:
        return round(step_time(self.case, k), TIME_DECIMALS)

    def _step_answered(self, stamp: int, parts: dict[str, Any]) -> None:
        self._step(stamp, parts)
        assert self._answered is not None
        self._answered(stamp)

    def _step(self, stamp: int, parts: dict[str, Any]) -> None:
        if self.result is not None:
            return
        self._last.update(parts)
        k = (stamp - self.base_ns) // tp.STEP_NS
        t = self._time(k)
        detections = parts.get(tp.DETECTIONS)
        if detections is not None and t < -_HALF and any(d.seen for d in detections.detections):
            self.seen_before = True
        state = parts.get(tp.FCW_STATE)
        if state is not None and state.warning and self.warning_k is None:
            self.warning_k = k
        request = parts.get(tp.BRAKE_REQUEST)
        if request is not None and request.decel_mps2 > 0.0 and self.brake_k is None:
            self.brake_k = k
            self.source = request.source or 'driver'
            self.vehicle.request(k, float(request.decel_mps2), self.source)
        self.done_step = k
        if self.vehicle.braking:
            if self.vehicle.stopped(k):
                self._finish(AVOIDED, '', 0.0, k)
                return
            ego = parts[tp.EGO]
            pose = ego.pose.pose
            car_yaw = np.array([tp.yaw_of(pose.orientation)])
            obj = parts[tp.OBJECTS].objects[0]
            cyc_yaw = np.array([tp.yaw_of(obj.pose.orientation)])
            case = self.case
            hit = boxes_intersect(
                np.array([pose.position.x]), np.array([pose.position.y]), np.cos(car_yaw),
                np.sin(car_yaw), case.car.length, case.car.width,
                np.array([obj.pose.position.x]), np.array([obj.pose.position.y]),
                np.cos(cyc_yaw), np.sin(cyc_yaw), case.cyclist.length, case.cyclist.width,
                tol=CONTACT_TOL_M)
            if bool(hit[0]):
                speed = float(ego.twist.twist.linear.x)
                if speed < self.v_orig:
                    self._finish(MITIGATED, '', speed, k)
                else:
                    self._finish(NO_EFFECT, NO_SPEED_REDUCTION, self.v_orig, k)
            return
        if t < -_HALF:
            return
        if self._resolved(k, t):
            self._finish_original(k)

    def _resolved(self, k: int, t: float) -> bool:
        """Whether no decision before the impact can bring a time any more (t >= 0)."""
        latest = self.latency_s if self.system.driver else 0.0
        if self.system.aeb:
            latest = max(latest, self.latency_s + self.aeb_latency_s)
        if self.brake_k is not None and (self.warning_k is not None or not self.system.driver):
            return True
        if self.system.driver and self.warning_k is not None and self.brake_k is None:
            warned = self._time(self.warning_k)
            if warned < -_HALF:
                latest = max(latest, warned + self.reaction_s)
        return t >= latest - _HALF

    def _finish(self, outcome: str, reason: str, speed: float, k: int) -> None:
        brake = None if self.brake_k is None else self._time(self.brake_k)
        self.result = RunResult(outcome, reason, self._warning_time(), brake, self.source,
                                speed, self.v_orig - speed if outcome != NO_EFFECT else 0.0,
                                k + 1)

    def _warning_time(self) -> float | None:
        if self.warning_k is None:
            return None
        warned = self._time(self.warning_k)
        return warned if warned < -_HALF else None

    def _finish_original(self, k: int) -> None:
        """The original crash stands: the reason from the streams' times."""
        warning = self._warning_time()
        brake = None if self.brake_k is None else self._time(self.brake_k)
        source = self.source
        if brake is not None and brake >= -_HALF:     # at or after the impact
            from_decision = ((source == 'driver' and warning is not None) or
                             (source == 'aeb' and
                              round(brake - self.aeb_latency_s, TIME_DECIMALS) < -_HALF))
            if not from_decision:
                brake, source = None, ''
        if brake is not None:
            reason = self.vehicle.rule_reason if brake < -_HALF else BRAKE_AFTER_IMPACT
        elif (self.warning_k is not None and self.system.driver) or (
                self.system.aeb and not self.system.driver and self.brake_k is not None):
            reason = WARNING_AFTER_IMPACT
        elif not self.ideal and self.seen_before:
            reason = NO_THREAT_PREDICTED
        else:
            reason = NOT_DETECTED
        self.result = RunResult(NO_EFFECT, reason, warning, brake, source, self.v_orig, 0.0,
                                k + 1)


class EvaluatorProcess:
    """Our evaluator as a process of its own (``stream_node evaluator``): each run's case
    from :data:`~.tp.SCENARIO`, the run's settings from the process's parameters (one grid
    point with a fixed reaction, like the stage processes), and one ``fcw_msgs/Outcomes``
    on :data:`~.tp.OUTCOME` per evaluated step: no rows while the run goes on, the run's
    row at the step that ends it (``fov_deg``, ``trigger_ttc_s``, ``reaction_s`` = the
    settings it ran with, ``probability`` 1, ``reaction_model`` ``fixed``).

    :param port: its port on a :class:`~.transport.RosBus`
    :param settings: the grid point and model keys it evaluates with
    :param report: where answers twice or of another case are reported
    """

    def __init__(self, port: Any, settings: StageSettings, report: Report):
        from fcw_msgs.msg import Outcomes, Scenario  # noqa: PLC0415

        self.settings = settings
        self.report = report
        self.evaluator = StreamEvaluator(port, tp.STAGES, report, answered=self._answer)
        self.publish = port.publisher(tp.OUTCOME, Outcomes, tp.step_qos())
        port.subscribe_raw(tp.SCENARIO, Scenario, self._on_scenario, tp.latched_qos())
        self._row_sent = True
        self.runs = 0

    def _on_scenario(self, raw: bytes) -> None:
        got = tp.scenario_case(raw, self.report, 'evaluator')
        if got is None:
            return
        case, stamp_ns = got
        self.evaluator.begin(CaseWork(case), self.settings.config, stamp_ns,
                             reaction_s=self.settings.reaction_s)
        self._row_sent = False
        self.runs += 1

    def _answer(self, stamp: int) -> None:
        evaluator = self.evaluator
        case = evaluator.case
        result = evaluator.result
        rows: list[OutcomeRecord] = []
        if result is not None and not self._row_sent:
            self._row_sent = True
            settings = self.settings
            rows.append(OutcomeRecord(
                case_id=case.case_id, scenario=case.scenario, weight=float(case.weight),
                fov_deg=float(settings.fov_deg), trigger_ttc_s=float(settings.trigger_ttc_s),
                reaction_s=float(settings.reaction_s), outcome=result.outcome,
                reason=result.reason, warning_time_s=result.warning_time_s,
                brake_time_s=result.brake_time_s, original_impact_speed_mps=evaluator.v_orig,
                impact_speed_mps=float(result.impact_speed_mps),
                speed_reduction_mps=float(result.speed_reduction_mps), probability=1.0,
                brake_source=result.source))
        # serialised by the message layer's one Outcomes producer (rclpy publishes bytes raw)
        self.publish(encode_outcomes(case.case_id, case.scenario, case.weight, rows,
                                     stamp=divmod(stamp, 1_000_000_000), frame_id='map'))


class RemoteEvaluator:
    """The sweep's side of an evaluator in another process (``--external evaluator``): what
    the lockstep loop asks of :class:`StreamEvaluator`, from the evaluator's
    ``fcw_msgs/Outcomes`` answers on :data:`~.tp.OUTCOME` (joined by stamp like a stage's,
    answers twice or of another case reported and dropped).

    A step counts as taken once the evaluator has answered it and the player has the
    step's brake request (it applies the request before the next step); the row that ends
    a run is its :class:`RunResult`. A row for another grid point than the run's (the
    process started with other parameters) is reported and not taken: the run stalls.

    :param port: its port on the sweep's :class:`~.transport.RosBus`
    :param player: the sweep's player (its vehicle and the brake requests it has heard)
    :param report: where what does not fit is reported
    """

    def __init__(self, port: Any, player: Any, report: Report):
        from fcw_msgs.msg import Outcomes  # noqa: PLC0415

        types = _answer_types()
        self.player = player
        self.report = report
        self.join = StepJoin('sweep', (tp.OUTCOME,), self._step, report)
        port.subscribe(tp.OUTCOME, Outcomes, self.join.on(tp.OUTCOME), tp.step_qos())
        self._seen: dict[str, int] = {}
        self._last: dict[str, Any] = {}
        for topic in tp.ANSWER_TOPICS.values():
            port.subscribe(topic, types[topic], self._seen_on(topic), tp.step_qos())
        self.base_ns = 0
        self._taken = -1
        self.result: RunResult | None = None
        self.reaction_s = 0.0
        self.settings: StageSettings | None = None

    def _seen_on(self, topic: str) -> Callable[[Any], None]:
        def seen(msg: Any) -> None:
            stamp = tp.ns_of(msg.header.stamp)
            if stamp >= self._seen.get(topic, -1):
                self._seen[topic] = stamp
                self._last[topic] = msg
        return seen

    def begin(self, work: CaseWork, config: ModelConfig, base_ns: int, *, reaction_s: float,
              settings: StageSettings | None = None) -> None:
        """A new run (the evaluator process begins it from the run's ``scenario``)."""
        self.case = work.case
        self.base_ns = base_ns
        self.reaction_s = float(reaction_s)
        self.settings = settings
        self._taken = -1
        self.result = None
        self._last = {}
        self.join.begin(work.case.case_id, base_ns)

    @property
    def done_step(self) -> int:
        """The last step the evaluator has answered and whose brake request the player has."""
        heard = (self.player.heard_ns - self.base_ns) // tp.STEP_NS
        return min(self._taken, heard)

    @property
    def finished(self) -> bool:
        return self.result is not None

    @property
    def vehicle(self) -> Any:
        return self.player.vehicle

    @property
    def last_parts(self) -> dict[str, Any]:
        return self._last

    def has_answer(self, stamp: int, topic: str) -> bool:
        """Whether ``topic`` (a stage's answer topic or :data:`~.tp.OUTCOME`) has come for
        the step ``stamp``."""
        if topic == tp.OUTCOME:
            return self.join.has(stamp, topic)
        return self._seen.get(topic, -1) >= stamp

    def force(self, stamp: int) -> None:
        raise NotImplementedError('--realtime with --external evaluator')

    def _step(self, stamp: int, parts: dict[str, Any]) -> None:
        k = (stamp - self.base_ns) // tp.STEP_NS
        try:
            rows = outcomes_from_msg(parts[tp.OUTCOME])
        except CaseError as exc:
            self.report(f'evaluator: its answer to step {k} of case {self.case.case_id!r} does '
                        f'not read: {exc}: not taken')
            return
        if rows:
            row = rows[0]
            settings = self.settings
            point = (row.fov_deg, row.trigger_ttc_s, row.reaction_s)
            if settings is not None and not all(math.isclose(a, b) for a, b in zip(point, (
                    settings.fov_deg, settings.trigger_ttc_s, settings.reaction_s),
                    strict=True)):
                self.report(f'evaluator: its row for case {self.case.case_id!r} is for FOV '
                            f'{point[0]:g}, trigger {point[1]:g}, reaction {point[2]:g}; the run '
                            f'is FOV {settings.fov_deg:g}, trigger {settings.trigger_ttc_s:g}, '
                            f'reaction {settings.reaction_s:g} (start stream_node evaluator '
                            "with the run's grid point): not taken")
                return
            self.result = RunResult(row.outcome, row.reason, row.warning_time_s,
                                    row.brake_time_s, row.brake_source, row.impact_speed_mps,
                                    row.speed_reduction_mps, k + 1)
        self._taken = k
