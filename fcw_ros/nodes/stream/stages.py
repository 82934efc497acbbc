# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The stream stages (shared/SPEC-stream.md 2): sensor, fcw (with the AEB), driver_model.

Each stage joins its inputs by stamp (:class:`StepJoin`), answers every step exactly once
with the step's stamp and case id, and computes its answer at step k from what it has
received up to step k, with the core's stage functions applied to that step:

- sensor: :func:`fcw_ros.core.sensor.sight_lines_from` and
  :func:`~fcw_ros.core.sensor.detections_at` on the step's car and road-user states (SPEC 2,
  M1 visibility), :func:`~fcw_ros.core.sensor.confirmed` over the last ``confirm_frames``
  steps;
- fcw: :func:`fcw_ros.core.models.pipeline.decides_at` (the condition of
  :func:`~fcw_ros.core.models.pipeline.decide`) on the step's detection and TTC, where the TTC
  is the ground truth (``ideal``) or :func:`fcw_ros.core.models.ttc.first_contact` of the
  step's states (``estimated``, the cyclist's velocity the backward difference of its last two
  positions, M2), or :func:`fcw_ros.core.models.ttc.turn_rate_ttc_at` of the last three
  steps' states (``ctrv``, ``ctra``, SPEC-models-2 M9); the decision takes effect
  ``sensor.latency_s`` later (M1), the AEB brakes ``aeb.latency_s`` after its own (M3),
  which with ``aeb.trigger btn:X`` (M10) is the step's brake threat number
  :func:`fcw_ros.core.models.threat.brake_threat_number` at least X: the distance the
  predicted path's length to the predicted contact (``v TTC``, or
  :func:`fcw_ros.core.models.ttc.predicted_path_length` of the last three steps' states),
  for ``ideal`` the car's arc length along its original path to the original contact, and
  ``a_max`` the case's :func:`~fcw_ros.core.models.pipeline.effective_decel` (its mu):
  these two are the case's knowledge our fcw stage is given per run (:meth:`FcwStage.prepare`,
  not on the topics; the arc length is knowledge of the future, as ``ground_truth_ttc``);
- driver_model: brakes ``reaction`` after the first warning step, or from the AEB's first
  braking step if that comes first (the driver on a tie, M3); the first request holds.

A run (one case at one combination) starts with the case's occluders (transient-local);
a stage keeps the state of the current run only. Answers twice for a step, or a message of
another case, are reported (``report``) and dropped.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
import functools
import math
from typing import Any

import numpy as np

from fcw_msgs.msg import (
    BrakeRequest,
    FcwState,
    StreamDetection,
    StreamDetections,
    StreamObjects,
    StreamOccluders,
    StreamTTC,
)
from fcw_ros.core.case import DT
from fcw_ros.core.geometry import prepared_polygons
from fcw_ros.core.models.keys import ModelConfig
from fcw_ros.core.models.pipeline import (
    CaseWork,
    decides_at,
    effective_decel,
    ttc_horizon,
    ttc_limit,
)
from fcw_ros.core.models.stages import AEB_TRIGGER, SYSTEM, TTC
from fcw_ros.core.models.threat import brake_threat_number, BTN_TOLERANCE
from fcw_ros.core.models.ttc import (
    first_contact,
    Motion,
    original_path_length,
    predicted_path_length,
    turn_rate_ttc_at,
)
from fcw_ros.core.sensor import detections_at, required_points, sight_lines_from
from fcw_ros.nodes.stream import topics as tp

__all__ = ['DriverStage', 'FcwStage', 'Report', 'SensorStage', 'StageSettings', 'StepJoin']

Report = Callable[[str], None]
_NS = 1_000_000_000
RUN_GAP_NS = 1_000_000_000
"""The least simulated time between the last step of a run and the first of the next."""


def seconds_ns(value: float) -> int:
    """A duration on the dt grid in nanoseconds."""
    return round(float(value) * _NS)


@dataclass(frozen=True)
class StageSettings:
    """What our stages need of a run: the configuration and the grid point.

    :param config: the model keys
    :param fov_deg: the sensor's FOV half-angle
    :param trigger_ttc_s: the FCW trigger
    :param reaction_s: the driver's reaction time
    """

    config: ModelConfig
    fov_deg: float
    trigger_ttc_s: float
    reaction_s: float


class StepJoin:
    """The inputs of one stage, joined by stamp, handed on in stamp order once complete.

    :param topics: the input topics (each one message per step)
    :param name: the stage (for the reports)
    :param ready: called with ``(stamp_ns, {topic: message})`` for each complete step
    :param report: where duplicates and foreign messages are reported
    """

    def __init__(self, name: str, topics: Sequence[str],
                 ready: Callable[[int, dict[str, Any]], None], report: Report):
        self.name = name
        self.topics = tuple(topics)
        self._n = len(self.topics)
        self._ready = ready
        self._report = report
        self._pending: dict[int, dict[str, Any]] = {}
        self.case_id = ''
        self.base_ns = -1
        self.last_ns = -1

    def begin(self, case_id: str, base_ns: int) -> None:
        """A new run: its case and first stamp; what is pending of an earlier run goes."""
        self.case_id = case_id
        self.base_ns = base_ns
        self.last_ns = base_ns - 1
        self._flush()

    def has(self, stamp: int, topic: str) -> bool:
        """Whether ``topic`` has come for the step ``stamp`` (or the step is done)."""
        return stamp <= self.last_ns or topic in self._pending.get(stamp, {})

    def take(self, stamp: int) -> dict[str, Any]:
        """The parts of step ``stamp`` as they are, the step then counted done (real time:
        the step is evaluated without waiting for what has not come)."""
        parts = self._pending.pop(stamp, {})
        for older in [s for s in self._pending if s < stamp]:
            del self._pending[older]
        self.last_ns = max(self.last_ns, stamp)
        return parts

    def on(self, topic: str) -> Callable[[Any], None]:
        """The subscription callback of ``topic`` (a partial of a bound method, not a
        closure, so that a copied stage system calls its own copy)."""
        return functools.partial(self.add, topic)

    def add(self, topic: str, msg: Any) -> None:
        """Take one input message (held until its step is complete and its run begun)."""
        stamp = msg.header.stamp
        stamp = stamp.sec * _NS + stamp.nanosec
        if stamp <= self.last_ns:
            if stamp >= self.base_ns:
                self._report(f'{self.name}: a second {topic} for step {stamp} of case '
                             f'{self.case_id!r}: dropped')
            else:
                self._report(f'{self.name}: {topic} with stamp {stamp}, before the run of '
                             f'case {self.case_id!r} (from {self.base_ns}): dropped')
            return
        pending = self._pending
        parts = pending.get(stamp)
        if parts is None:
            parts = pending[stamp] = {}
        elif topic in parts:
            self._report(f'{self.name}: a second {topic} for step {stamp}: dropped')
            return
        parts[topic] = msg
        if len(parts) == self._n and self.base_ns >= 0:
            if len(pending) == 1 and self.base_ns <= stamp <= self.last_ns + RUN_GAP_NS // 2:
                # the step in play complete, nothing else pending (lockstep): what _flush
                # does for it, without its search
                case_id = self.case_id
                for part in parts.values():
                    if getattr(part, 'case_id', case_id) != case_id:
                        break
                else:
                    del pending[stamp]
                    self.last_ns = stamp
                    self._ready(stamp, parts)
                    return
            self._flush()

    def _flush(self) -> None:
        while self._pending:
            stamp = min(self._pending) if len(self._pending) > 1 else next(iter(self._pending))
            parts = self._pending[stamp]
            if stamp < self.base_ns:
                del self._pending[stamp]
                continue
            if stamp > self.last_ns + RUN_GAP_NS // 2:   # of a later run: wait for its begin
                return
            case_id = self.case_id
            for topic in [t for t, m in parts.items()
                          if getattr(m, 'case_id', case_id) != case_id]:
                self._report(f'{self.name}: {topic} at stamp {stamp} carries case '
                             f'{parts[topic].case_id!r}, the step is of case '
                             f'{case_id!r}: dropped')
                del parts[topic]
            if len(parts) < len(self.topics):
                return
            del self._pending[stamp]
            self.last_ns = stamp
            self._ready(stamp, parts)


class _Stage:
    """What the three stages share: the run context (occluders) and the join."""

    name = ''
    inputs: tuple[str, ...] = ()

    def __init__(self, port: Any, report: Report, settings: StageSettings | None = None):
        self.settings = settings
        if settings is not None:
            self.configure(settings)
        self.report = report
        self.join = StepJoin(self.name, self.inputs, self._step, report)
        self.case_id = ''
        self.occluders: Any = None
        types = {tp.EGO: _odometry(), tp.OBJECTS: StreamObjects, tp.DETECTIONS: StreamDetections,
                 tp.FCW_STATE: FcwState, tp.GROUND_TRUTH_TTC: StreamTTC}
        for topic in self.inputs:
            port.subscribe(topic, types[topic], self.join.on(topic), tp.step_qos())
        port.subscribe(tp.OCCLUDERS, StreamOccluders, self._on_occluders, tp.latched_qos())

    def configure(self, settings: StageSettings) -> None:
        """The settings of the next run (in-process use; a separate process keeps its own)."""
        self.settings = settings

    def prepare(self, work: CaseWork) -> None:
        """What of the next run's case a stage of ours is given besides the topics (after
        :meth:`configure`; in-process use): nothing, except for the fcw stage."""

    def use_scenarios(self, port: Any) -> None:
        """As a process of its own: take each run's case from :data:`~.tp.SCENARIO` and
        :meth:`prepare` the run with it before its first step (the run begins once both its
        occluders and its case have come, in either order)."""
        from fcw_msgs.msg import Scenario  # noqa: PLC0415

        self._scenarios = True
        self._case: Any = None
        self._occluders_waiting: Any = None
        port.subscribe_raw(tp.SCENARIO, Scenario, self._on_scenario, tp.latched_qos())

    _scenarios = False

    def _on_scenario(self, raw: bytes) -> None:
        got = tp.scenario_case(raw, self.report, self.name)
        if got is None:
            return
        self._case = got
        self._start()

    def _on_occluders(self, msg: Any) -> None:
        stamp = tp.ns_of(msg.header.stamp)
        if msg.case_id == self.case_id and stamp == self.join.base_ns:
            self.report(f'{self.name}: the occluders of case {msg.case_id!r} twice')
            return
        if self._scenarios:
            self._occluders_waiting = msg
            self._start()
            return
        self._begin_run(msg, stamp)

    def _start(self) -> None:
        """Begin the run whose occluders and case have both come."""
        msg, found = self._occluders_waiting, self._case
        if msg is None or found is None:
            return
        case, stamp = found
        if case.case_id != msg.case_id or stamp != tp.ns_of(msg.header.stamp):
            return
        self._occluders_waiting = None
        self.prepare(CaseWork(case))
        self._begin_run(msg, stamp)

    def _begin_run(self, msg: Any, stamp: int) -> None:
        self.case_id = msg.case_id
        self.occluders = msg
        self.begin(msg)
        self.join.begin(msg.case_id, stamp)

    def begin(self, occluders: Any) -> None:
        """Reset the run state."""

    def _step(self, stamp: int, parts: dict[str, Any]) -> None:
        raise NotImplementedError


def _odometry() -> Any:
    from nav_msgs.msg import Odometry  # noqa: PLC0415

    return Odometry


def _answer(msg: Any) -> Any:
    """A stage's answer message, made once and refilled at every step: a publisher hands
    it on (in one process) or serialises it (DDS, the recording) before the next step, as
    the player's messages (:meth:`~.player.StreamPlayer.publish_step`)."""
    msg.header.frame_id = 'map'
    return msg


def _header(msg: Any, stamp: int, case_id: str) -> Any:
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp, _NS)
    msg.case_id = case_id
    return msg


class SensorStage(_Stage):
    """The sensor: one :class:`StreamDetection` per road user and step (SPEC 2, M1)."""

    name = 'sensor'
    inputs = (tp.EGO, tp.OBJECTS)

    def __init__(self, port: Any, report: Report, settings: StageSettings | None = None):
        super().__init__(port, report, settings)
        self.publish = port.publisher(tp.DETECTIONS, StreamDetections, tp.step_qos())
        self._out = _answer(StreamDetections())
        self._polygons: list[Any] = []
        self._raw: dict[str, list[bool]] = {}
        self._range: dict[str, float] = {}

    def begin(self, occluders: Any) -> None:
        self._polygons = prepared_polygons(
            [np.column_stack((np.asarray(o.x, dtype=np.float64),
                              np.asarray(o.y, dtype=np.float64)))
             for o in occluders.occluders])
        self._raw = {}
        self._range = {}

    def configure(self, settings: StageSettings) -> None:
        self.settings = settings
        config = settings.config
        self._frames = int(config.sensor_confirm_frames)
        self._visibility = str(config.sensor_visibility)
        self._range_m = float(config.sensor_range_m)
        self._mount = (float(config.sensor_mount_x), float(config.sensor_mount_y))
        self._fov = float(settings.fov_deg)

    def _step(self, stamp: int, parts: dict[str, Any]) -> None:
        assert self.settings is not None
        ego = parts[tp.EGO].pose.pose
        yaw = tp.yaw_of(ego.orientation)
        car_x = np.array([ego.position.x])
        car_y = np.array([ego.position.y])
        car_yaw = np.array([yaw])
        frames = self._frames
        mount_x, mount_y = self._mount
        cos, sin = math.cos(yaw), math.sin(yaw)
        sx = ego.position.x + mount_x * cos - mount_y * sin
        sy = ego.position.y + mount_x * sin + mount_y * cos
        out = self._out
        objects = parts[tp.OBJECTS].objects
        answers = out.detections
        while len(answers) < len(objects):
            answers.append(StreamDetection())
        del answers[len(objects):]
        for obj, det in zip(objects, answers, strict=True):
            position = obj.pose.position
            lines = sight_lines_from(
                car_x, car_y, car_yaw, np.array([position.x]), np.array([position.y]),
                np.array([tp.yaw_of(obj.pose.orientation)]), float(obj.length),
                float(obj.width), self._polygons, range_m=self._range_m, mount_x=mount_x,
                mount_y=mount_y, visibility=self._visibility)
            required = required_points(self._visibility, int(lines.bearing.shape[1]))
            raw = bool(detections_at(lines, self._fov, required).detected[0])
            history = self._raw.setdefault(obj.id, [])
            history.append(raw)
            if len(history) > frames:
                del history[0]
            det.object_id = obj.id
            det.seen = len(history) == frames and all(history)
            # the centre in the sensor frame
            dx, dy = position.x - sx, position.y - sy
            det.x = dx * cos + dy * sin
            det.y = -dx * sin + dy * cos
            det.range_m = math.hypot(dx, dy)
            det.bearing_rad = float(lines.bearing[0, 0])
            before = self._range.get(obj.id)
            det.range_rate_mps = 0.0 if before is None else (det.range_m - before) / DT
            self._range[obj.id] = det.range_m
        self.publish(_header(out, stamp, self.case_id))


class _Decisions:
    """When the FCW and the AEB decided (stamps), None before."""

    def __init__(self) -> None:
        self.warn_ns: int | None = None
        self.aeb_ns: int | None = None
        self.previous: tuple[float, float] | None = None
        #: the last three ego (x, y, yaw, speed) and road-user (x, y, yaw) states, for M9
        self.ego_states: list[tuple[float, float, float, float]] = []
        self.object_states: list[tuple[float, float, float]] = []


class FcwStage(_Stage):
    """The FCW with the AEB: one :class:`FcwState` per step (SPEC 3, M1-M3)."""

    name = 'fcw'
    inputs = (tp.EGO, tp.OBJECTS, tp.DETECTIONS, tp.GROUND_TRUTH_TTC)

    def __init__(self, port: Any, report: Report, settings: StageSettings | None = None,
                 ego_size: Callable[[], tuple[float, float]] | None = None):
        super().__init__(port, report, settings)
        self.publish = port.publisher(tp.FCW_STATE, FcwState, tp.step_qos())
        self._out = _answer(FcwState())
        self._state = _Decisions()
        self._ego_size = (4.4, 1.8)
        from geometry_msgs.msg import PolygonStamped  # noqa: PLC0415

        port.subscribe(tp.EGO_FOOTPRINT, PolygonStamped, self._on_footprint, tp.latched_qos())

    def _on_footprint(self, msg: Any) -> None:
        xs = [p.x for p in msg.polygon.points]
        ys = [p.y for p in msg.polygon.points]
        if xs:
            self._ego_size = (max(xs) - min(xs), max(ys) - min(ys))

    def begin(self, occluders: Any) -> None:
        self._state = _Decisions()

    @staticmethod
    def needs_case(config: ModelConfig) -> bool:
        """Whether the stage needs :meth:`prepare` (the case's mu and arc length, not on the
        topics): with an AEB on the brake threat number (M10)."""
        return SYSTEM.model(config.system).aeb and \
            AEB_TRIGGER.model(config.aeb_trigger).brake_threat is not None

    def prepare(self, work: CaseWork) -> None:
        """The case's ``a_max`` (mu, M5) and, for ``ideal``, the car's arc length from each
        sample to the original contact: what the brake threat number needs (M10)."""
        if self._brake_threat is None:
            return
        assert self.settings is not None
        self._a_max = effective_decel(work.case, self.settings.config)
        self._arc = original_path_length(work.case) if self._ideal else None

    def _threatens(self, step: int, t: float, seen: bool, ttc: float | None,
                   speed: float) -> bool:
        """The condition of :func:`fcw_ros.core.models.pipeline.decide_brake_threat` at this
        step: detected, ``t < -dt/2`` and ``BTN >= X - 1e-9``."""
        threshold = self._brake_threat
        assert threshold is not None
        if not decides_at(t, seen, -math.inf, 0.0):   # detected and t < -dt/2
            return False
        if ttc is None:
            assert self._arc is not None
            distance = float(self._arc[step])
        elif not math.isfinite(ttc):
            distance = math.inf
        elif self._turn_rate:
            car = np.array(self._state.ego_states).T
            mover = Motion.of(car[0], car[1], car[2], car[3], accel=self._accel)
            now = np.array([car.shape[1] - 1])
            steps = np.rint(np.array([ttc]) / DT).astype(np.int64)
            distance = float(predicted_path_length(mover.take(now), steps,
                                                   accel=self._accel)[0])
        else:
            distance = speed * ttc
        threat = brake_threat_number(np.array([speed]), np.array([distance]), self._a_max)
        return bool(threat[0] >= threshold - BTN_TOLERANCE)

    def _ttc(self, parts: dict[str, Any], obj: Any) -> float:
        ego = parts[tp.EGO]
        pose = ego.pose.pose
        car_x = np.array([pose.position.x])
        car_y = np.array([pose.position.y])
        car_yaw = np.array([tp.yaw_of(pose.orientation)])
        speed = np.array([ego.twist.twist.linear.x])
        x, y = float(obj.pose.position.x), float(obj.pose.position.y)
        previous = self._state.previous
        self._state.previous = (x, y)
        if previous is None:   # the first step: no earlier position (M2 takes the next one)
            vx, vy = np.array([obj.velocity.x]), np.array([obj.velocity.y])
        else:
            vx = (np.array([x]) - np.array([previous[0]])) / DT
            vy = (np.array([y]) - np.array([previous[1]])) / DT
        wx = vx - speed * np.cos(car_yaw)
        wy = vy - speed * np.sin(car_yaw)
        length, width = self._ego_size
        ttc = first_contact(np.array([x]) - car_x, np.array([y]) - car_y, wx, wy, car_yaw,
                            length, width, np.array([tp.yaw_of(obj.pose.orientation)]),
                            float(obj.length), float(obj.width))
        return float(ttc[0])

    def _turn_rate_ttc(self, parts: dict[str, Any], obj: Any) -> float:
        """SPEC-models-2 M9 at this step: :func:`fcw_ros.core.models.ttc.turn_rate_ttc_at` on
        the last three steps' states (the backward differences of the whole track's)."""
        pose = parts[tp.EGO].pose.pose
        state = self._state
        state.ego_states = [*state.ego_states[-2:], (
            float(pose.position.x), float(pose.position.y), tp.yaw_of(pose.orientation),
            float(parts[tp.EGO].twist.twist.linear.x))]
        state.object_states = [*state.object_states[-2:], (
            float(obj.pose.position.x), float(obj.pose.position.y),
            tp.yaw_of(obj.pose.orientation))]
        car = np.array(state.ego_states).T
        cyc = np.array(state.object_states).T
        assert self._horizon is not None
        return turn_rate_ttc_at(car[0], car[1], car[2], car[3], cyc[0], cyc[1], cyc[2],
                                self._ego_size, (float(obj.length), float(obj.width)),
                                accel=self._accel, horizon_s=self._horizon,
                                limit_s=self._limit)

    def configure(self, settings: StageSettings) -> None:
        self.settings = settings
        config = settings.config
        system = SYSTEM.model(config.system)
        self._driver, self._aeb = system.driver, system.aeb
        self._ideal = TTC.model(config.fcw_ttc).ideal
        self._latency_ns = seconds_ns(config.sensor_latency_s)
        self._aeb_latency_ns = seconds_ns(config.aeb_latency_s)
        self._trigger = float(settings.trigger_ttc_s)
        self._aeb_trigger = float(config.aeb_trigger_ttc_s)
        self._decel = float(config.brake_decel_mps2)
        self._turn_rate = config.fcw_ttc in ('ctrv', 'ctra')   # SPEC-models-2 M9
        self._accel = config.fcw_ttc == 'ctra'
        self._horizon = ttc_horizon(config)   # K2: None for estimated at the default
        self._limit = ttc_limit(config, [self._trigger])
        self._brake_threat = (AEB_TRIGGER.model(config.aeb_trigger).brake_threat
                              if self._aeb else None)   # M10
        self._a_max = float(config.brake_decel_mps2)
        self._arc = None

    def _step(self, stamp: int, parts: dict[str, Any]) -> None:
        assert self.settings is not None
        ideal = self._ideal
        truth = float(parts[tp.GROUND_TRUTH_TTC].ttc_s)
        t = -truth
        objects = parts[tp.OBJECTS].objects
        detections = parts[tp.DETECTIONS].detections
        seen = bool(detections[0].seen) if detections else False
        ttc: float | None = None
        if not ideal and objects:
            if self._turn_rate:
                ttc = self._turn_rate_ttc(parts, objects[0])
            else:
                ttc = self._ttc(parts, objects[0])
                if self._horizon is not None and ttc > self._horizon:
                    ttc = math.inf
        state = self._state
        if self._driver and state.warn_ns is None and decides_at(t, seen, ttc, self._trigger):
            state.warn_ns = stamp + self._latency_ns
        if self._aeb and state.aeb_ns is None and (
                decides_at(t, seen, ttc, self._aeb_trigger) if self._brake_threat is None
                else self._threatens((stamp - self.join.base_ns) // tp.STEP_NS, t, seen, ttc,
                                     float(parts[tp.EGO].twist.twist.linear.x))):
            state.aeb_ns = stamp + self._latency_ns + self._aeb_latency_ns
        out = self._out
        out.warning = state.warn_ns is not None and stamp >= state.warn_ns
        out.ttc_s = truth if ttc is None else ttc
        out.aeb_decel_mps2 = (self._decel if state.aeb_ns is not None
                              and stamp >= state.aeb_ns else 0.0)
        self.publish(_header(out, stamp, self.case_id))


class DriverStage(_Stage):
    """The driver model: one :class:`BrakeRequest` per step (SPEC 4, M3)."""

    name = 'driver_model'
    inputs = (tp.FCW_STATE,)

    def __init__(self, port: Any, report: Report, settings: StageSettings | None = None):
        super().__init__(port, report, settings)
        self.publish = port.publisher(tp.BRAKE_REQUEST, BrakeRequest, tp.step_qos())
        self._out = _answer(BrakeRequest())
        self._onset_ns: int | None = None
        self.warning_ns: int | None = None
        self._aeb: tuple[int, float] | None = None
        self._request: tuple[float, str] | None = None

    def begin(self, occluders: Any) -> None:
        self._onset_ns = None
        self.warning_ns = None
        self._aeb = None
        self._request = None

    def restart_onset(self) -> None:
        """After :meth:`configure` with another reaction: the onset from the warning seen
        (a copied driver of a shared prefix)."""
        if self.warning_ns is not None:
            self._onset_ns = self.warning_ns + self._reaction_ns

    def configure(self, settings: StageSettings) -> None:
        self.settings = settings
        self._reaction_ns = seconds_ns(settings.reaction_s)
        self._decel = float(settings.config.brake_decel_mps2)

    def _step(self, stamp: int, parts: dict[str, Any]) -> None:
        assert self.settings is not None
        state = parts[tp.FCW_STATE]
        if state.warning and self._onset_ns is None:
            self.warning_ns = stamp
            self._onset_ns = stamp + self._reaction_ns
        if state.aeb_decel_mps2 > 0.0 and self._aeb is None:
            self._aeb = (stamp, float(state.aeb_decel_mps2))
        if self._request is None:
            if self._onset_ns is not None and stamp >= self._onset_ns:
                self._request = (self._decel, 'driver')
            elif self._aeb is not None:
                self._request = (self._aeb[1], 'aeb')
        out = self._out
        out.decel_mps2, out.source = self._request or (0.0, '')
        self.publish(_header(out, stamp, self.case_id))
