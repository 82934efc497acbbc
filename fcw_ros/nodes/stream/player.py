# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The case player and the vehicle model of the closed loop (shared/SPEC-stream.md 1, 2, 4).

The player publishes, per step and in this order, ``/clock``, the car (``ego``), the road
users (``objects``) and the ideal TTC (``ground_truth_ttc``); at the start of a run the
occluders and the car's footprint (transient-local). It applies the first brake request of
the run through :class:`VehicleModel`.

:class:`VehicleModel` is the batch counterfactual of SPEC.md 5 / SPEC-models M5 taken step
by step: until the first request the car is on its original track (and, after t = 0, on
the path extension at its last speed); a request for step k whose onset passes SPEC 4 / M5
(:func:`fcw_ros.core.models.pipeline.onset_rule`) starts the braking of
:func:`fcw_ros.core.kinematics.braking_steps` at ``t_k``, so step ``k + j`` is its row ``j``
(the car and the cyclist at ``t_k + j dt``, as the batch outcome test places them) until the
car stands. Later requests are recorded by the evaluator, never applied.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from fcw_msgs.msg import Occluder, StreamObject, StreamObjects, StreamOccluders, StreamTTC
from fcw_ros.core.case import Case, DT, G
from fcw_ros.core.fcw import TIME_DECIMALS
from fcw_ros.core.kinematics import braking_steps, BrakingSteps, ramp_state
from fcw_ros.core.models.keys import ModelConfig
from fcw_ros.core.models.pipeline import CaseWork, onset_rule
from fcw_ros.core.models.stages import BRAKE
from fcw_ros.core.outcome import CaseKinematics
from fcw_ros.nodes.stream import topics as tp

__all__ = ['CarState', 'StreamPlayer', 'VehicleModel', 'step_time']


def step_time(case: Case, k: int) -> float:
    """Case time of step ``k`` (s): the grid up to t = 0, then ``j dt`` after it."""
    n = case.n_samples
    if k < n:
        return float(case.t[k])
    return round((k - n + 1) * DT, TIME_DECIMALS)


@dataclass(frozen=True)
class CarState:
    """Car and road user at one step (the cyclist yaw as the batch has it)."""

    x: float
    y: float
    yaw: float
    speed: float
    cyc_x: float
    cyc_y: float
    cyc_yaw: float
    cyc_vx: float
    cyc_vy: float


class VehicleModel:
    """The closed-loop car of one run (see the module docstring).

    :param work: the case's shared work (its :class:`CaseKinematics` is built once)
    :param config: the model keys (brake model, jerk, assist)
    """

    def __init__(self, work: CaseWork, config: ModelConfig):
        self.work = work
        self.case = work.case
        self.config = config
        if work.kinematics is None:
            work.kinematics = CaseKinematics.of(work.case)
        self.kinematics: CaseKinematics = work.kinematics
        self.request_step: int | None = None
        self.request_source = ''
        self.rule_reason = ''
        self.onset_step: int | None = None
        self.steps: BrakingSteps | None = None
        self._stop_s = 0.0

    @property
    def braking(self) -> bool:
        """Whether the counterfactual braking runs (a request was applied)."""
        return self.onset_step is not None

    def request(self, k: int, decel_mps2: float, source: str) -> bool:
        """The brake request for step ``k``; True if it is the first (later ones are not
        applied). The rules of SPEC 4 / M5 decide whether the braking runs."""
        if self.request_step is not None:
            return False
        self.request_step = k
        self.request_source = source
        onset = round(step_time(self.case, k), TIME_DECIMALS)
        reason, a0 = onset_rule(self.work, self.config, onset)
        self.rule_reason = reason
        if reason:
            return True
        decel = float(decel_mps2)
        if self.case.mu is not None:
            decel = min(decel, float(self.case.mu) * G)
        ramp = BRAKE.model(self.config.brake_model).ramp
        jerk = float(self.config.brake_jerk_mps3) if ramp else None
        case = self.case
        steps = braking_steps(self.kinematics.path, case.t, case.car.track.speed, [onset], decel,
                              jerk_mps3=jerk, a0=[a0] if ramp else None)
        self.steps = steps
        self.onset_step = k
        v_b = float(steps.onset_speed[0])
        s_b = float(np.interp(onset, case.t, self.kinematics.path.sample_s))
        if jerk is None:
            self._stop_s = s_b + v_b * v_b / (2.0 * decel)
        else:
            _, dist = ramp_state(np.array([1e9]), np.array([v_b]), decel, jerk, np.array([a0]))
            self._stop_s = s_b + float(dist[0])
        return True

    def stopped(self, k: int) -> bool:
        """Whether the car stands at step ``k`` (the batch tests no step from t_stop on)."""
        if self.onset_step is None or self.steps is None:
            return False
        return k - self.onset_step >= self.steps.t.shape[0]

    def state(self, k: int) -> CarState:
        """Car and road user at step ``k``."""
        case = self.case
        kin = self.kinematics
        path, cyclist = kin.path, kin.cyclist
        n = case.n_samples
        if self.onset_step is not None and k >= self.onset_step and self.steps is not None:
            j = k - self.onset_step
            steps = self.steps
            if j < steps.t.shape[0]:
                s, speed, t = float(steps.s[j]), float(steps.speed[j]), float(steps.t[j])
            else:
                s, speed, t = self._stop_s, 0.0, step_time(case, k)
            x, y = path.position(np.array([s]))
            yaw = float(path.yaw(np.array([s]))[0])
            cx, cy = cyclist.position(np.array([t]))
            cyaw = float(cyclist.yaw_at(np.array([t]))[0])
            vx, vy = _cyclist_velocity(case, k, cyaw)
            return CarState(float(x[0]), float(y[0]), yaw, speed, float(cx[0]), float(cy[0]),
                            cyaw, vx, vy)
        if k < n:
            car, cyc = case.car.track, case.cyclist.track
            vx, vy = _cyclist_velocity(case, k, float(cyc.yaw[k]))
            return CarState(float(car.x[k]), float(car.y[k]), float(car.yaw[k]),
                            float(car.speed[k]), float(cyc.x[k]), float(cyc.y[k]),
                            float(cyc.yaw[k]), vx, vy)
        t = step_time(case, k)
        v_end = float(case.car.track.speed[-1])
        s = float(path.sample_s[-1]) + t * v_end
        x, y = path.position(np.array([s]))
        cx, cy = cyclist.position(np.array([t]))
        return CarState(float(x[0]), float(y[0]), float(path.yaw(np.array([s]))[0]), v_end,
                        float(cx[0]), float(cy[0]), float(cyclist.yaw_at(np.array([t]))[0]),
                        cyclist.vx_end, cyclist.vy_end)


def _cyclist_velocity(case: Case, k: int, yaw: float) -> tuple[float, float]:
    """Map-frame velocity of the road user: its track speed along its yaw, then the
    straight extension's (SPEC.md 5)."""
    track = case.cyclist.track
    if k < case.n_samples:
        speed = float(track.speed[k])
        return speed * math.cos(yaw), speed * math.sin(yaw)
    return (float(track.x[-1] - track.x[-2]) / DT, float(track.y[-1] - track.y[-2]) / DT)


def _wrap(angle: float) -> float:
    """The angle wrapped to (-pi, pi]."""
    wrapped = math.remainder(angle, 2.0 * math.pi)
    return math.pi if wrapped == -math.pi else wrapped


def _quaternion(orientation: Any, yaw: float) -> None:
    orientation.z = math.sin(0.5 * yaw)
    orientation.w = math.cos(0.5 * yaw)


class StreamPlayer:
    """The case player with the vehicle model (see the module docstring).

    :param port: its transport port
    :param report: where a brake request of another case or run is reported
    :param scenarios: also publish each run's case on :data:`~.tp.SCENARIO` (DDS: for our
        evaluator and fcw stage as processes of their own)
    """

    def __init__(self, port: Any, report: Any, *, scenarios: bool = False):
        from geometry_msgs.msg import PolygonStamped  # noqa: PLC0415
        from nav_msgs.msg import Odometry  # noqa: PLC0415
        from rosgraph_msgs.msg import Clock  # noqa: PLC0415

        from fcw_msgs.msg import BrakeRequest  # noqa: PLC0415

        self._types = (Clock, Odometry, PolygonStamped)
        self.report = report
        self.pub_clock = port.publisher(tp.CLOCK, Clock, tp.step_qos(10))
        self.pub_ego = port.publisher(tp.EGO, Odometry, tp.step_qos())
        self.pub_objects = port.publisher(tp.OBJECTS, StreamObjects, tp.step_qos())
        self.pub_ttc = port.publisher(tp.GROUND_TRUTH_TTC, StreamTTC, tp.step_qos())
        self.pub_occluders = port.publisher(tp.OCCLUDERS, StreamOccluders, tp.latched_qos())
        self.pub_footprint = port.publisher(tp.EGO_FOOTPRINT, PolygonStamped, tp.latched_qos())
        port.subscribe(tp.BRAKE_REQUEST, BrakeRequest, self._on_request, tp.step_qos())
        self.pub_scenario = None
        if scenarios:
            from fcw_msgs.msg import Scenario  # noqa: PLC0415

            self.pub_scenario = port.publisher(tp.SCENARIO, Scenario, tp.latched_qos())
        self.heard_ns = -1
        self.case: Case | None = None
        self.vehicle: VehicleModel | None = None
        self.base_ns = 0
        self.published = -1
        self.realtime = False
        self._reused: tuple[Any, Any, Any, Any] | None = None
        self._last_yaw: tuple[int, float] | None = None

    def begin(self, work: CaseWork, config: ModelConfig, base_ns: int) -> VehicleModel:
        """Start a run of ``work.case`` at ``base_ns``: occluders and footprint go out."""
        case = work.case
        self.case = case
        self.base_ns = base_ns
        self.published = -1
        self._last_yaw = None
        self.vehicle = VehicleModel(work, config)
        occ = StreamOccluders()
        tp.set_stamp(occ.header.stamp, base_ns)
        occ.header.frame_id = 'map'
        occ.case_id = case.case_id
        for o in case.occluders:
            msg = Occluder()
            msg.id = o.id
            msg.kind = o.kind
            msg.x = o.polygon[:, 0].tolist()
            msg.y = o.polygon[:, 1].tolist()
            occ.occluders.append(msg)
        footprint = self._types[2]()
        tp.set_stamp(footprint.header.stamp, base_ns)
        footprint.header.frame_id = 'base_link'
        from geometry_msgs.msg import Point32  # noqa: PLC0415

        half_l, half_w = 0.5 * case.car.length, 0.5 * case.car.width
        for px, py in ((half_l, half_w), (-half_l, half_w), (-half_l, -half_w),
                       (half_l, -half_w)):
            point = Point32()
            point.x, point.y = px, py
            footprint.polygon.points.append(point)
        if self.pub_scenario is not None:
            from fcw_ros.io.messages import encode_scenario  # noqa: PLC0415

            self.pub_scenario(encode_scenario(case, stamp=divmod(base_ns, 1_000_000_000)))
        self.heard_ns = -1
        self.pub_occluders(occ)
        self.pub_footprint(footprint)
        return self.vehicle

    def _messages(self) -> tuple[Any, Any, Any, Any]:
        """The step's messages, built once and refilled at every step (a publisher hands
        each on, or serialises it, before the next step is built)."""
        if self._reused is None:
            clock_type, odom_type, _ = self._types
            ego = odom_type()
            ego.header.frame_id = 'map'
            ego.child_frame_id = 'base_link'
            objects = StreamObjects()
            objects.header.frame_id = 'map'
            objects.objects.append(StreamObject())
            ttc = StreamTTC()
            ttc.header.frame_id = 'map'
            self._reused = (clock_type(), ego, objects, ttc)
        return self._reused

    def stamp_of(self, k: int) -> int:
        """The stamp of step ``k`` of the run (ns)."""
        return self.base_ns + k * tp.STEP_NS

    def publish_step(self, k: int) -> CarState:
        """Publish step ``k``: clock, ego, objects, ground-truth TTC."""
        assert self.case is not None and self.vehicle is not None
        case = self.case
        state = self.vehicle.state(k)
        stamp = self.stamp_of(k)
        clock, ego, objects, ttc = self._messages()
        sec, nanosec = divmod(stamp, 1_000_000_000)
        clock.clock.sec, clock.clock.nanosec = sec, nanosec
        ego.header.stamp.sec, ego.header.stamp.nanosec = sec, nanosec
        pose = ego.pose.pose
        pose.position.x = state.x
        pose.position.y = state.y
        _quaternion(pose.orientation, state.yaw)
        ego.twist.twist.linear.x = state.speed
        ego.twist.twist.angular.z = self._yaw_rate(k, state.yaw)
        objects.header.stamp.sec, objects.header.stamp.nanosec = sec, nanosec
        objects.case_id = case.case_id
        obj = objects.objects[0]
        obj.id = case.vru_type
        obj.type = case.vru_type
        obj.pose.position.x = state.cyc_x
        obj.pose.position.y = state.cyc_y
        _quaternion(obj.pose.orientation, state.cyc_yaw)
        obj.velocity.x = state.cyc_vx
        obj.velocity.y = state.cyc_vy
        obj.length = float(case.cyclist.length)
        obj.width = float(case.cyclist.width)
        ttc.header.stamp.sec, ttc.header.stamp.nanosec = sec, nanosec
        ttc.case_id = case.case_id
        ttc.ttc_s = -step_time(case, k)
        self.pub_clock(clock)
        self.pub_ego(ego)
        self.pub_objects(objects)
        self.pub_ttc(ttc)
        self.published = k
        return state

    def _yaw_rate(self, k: int, yaw: float) -> float:
        """The car's yaw rate at step ``k`` (rad/s): wrap(yaw_k - yaw_{k-1}) / dt, the
        forward difference at the first step (the rule of SPEC-models-2 M9)."""
        assert self.vehicle is not None
        if k == 0:
            rate = _wrap(self.vehicle.state(1).yaw - yaw) / DT
        elif self._last_yaw is not None and self._last_yaw[0] == k - 1:
            rate = _wrap(yaw - self._last_yaw[1]) / DT
        else:
            rate = _wrap(yaw - self.vehicle.state(k - 1).yaw) / DT
        self._last_yaw = (k, yaw)
        return rate

    def _on_request(self, msg: Any) -> None:
        if self.case is None or self.vehicle is None or msg.case_id != self.case.case_id:
            return
        stamp = tp.ns_of(msg.header.stamp)
        self.heard_ns = max(self.heard_ns, stamp)
        if not msg.decel_mps2 > 0.0:
            return
        k = (stamp - self.base_ns) // tp.STEP_NS
        if stamp < self.base_ns or (stamp - self.base_ns) % tp.STEP_NS or k > self.published:
            return
        if self.realtime:        # cannot act in the past: from the next step published
            k = self.published + 1
        self.vehicle.request(k, float(msg.decel_mps2), msg.source)
