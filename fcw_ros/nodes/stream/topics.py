# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The stream contract (shared/SPEC-stream.md 2): topics, QoS, stamps, message builders.

Time base: run ``r`` (one case at one grid combination) starts at ``base_ns`` and its step
``k`` is stamped ``base_ns + k * 10 ms``; the next run starts at least 1 s after the last
step of the one before, on a whole second. Every message carries that stamp and the case
id; a stage answers a step with the stamp of the step.
"""

from __future__ import annotations

from collections.abc import Callable
import math
from typing import Any, TYPE_CHECKING

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

if TYPE_CHECKING:
    from fcw_ros.core.case import Case

__all__ = ['ANSWER_TOPICS', 'BRAKE_REQUEST', 'CLOCK', 'DETECTIONS', 'EGO', 'EGO_FOOTPRINT',
           'EVALUATOR', 'EXTERNAL', 'FCW_STATE', 'GROUND_TRUTH_TTC', 'MARKERS', 'OBJECTS',
           'OCCLUDERS', 'OUTCOME', 'PROCESS_TOPICS', 'SCENARIO', 'STAGES', 'STEP_NS',
           'STREAM_QOS_DEPTH', 'STREAM_TOPICS', 'latched_qos', 'ns_of', 'scenario_case',
           'set_stamp', 'step_qos', 'yaw_of']

CLOCK = '/clock'
EGO = '/fcw/stream/ego'
EGO_FOOTPRINT = '/fcw/stream/ego_footprint'
OBJECTS = '/fcw/stream/objects'
OCCLUDERS = '/fcw/stream/occluders'
GROUND_TRUTH_TTC = '/fcw/stream/ground_truth_ttc'
DETECTIONS = '/fcw/stream/detections'
FCW_STATE = '/fcw/stream/fcw_state'
BRAKE_REQUEST = '/fcw/stream/brake_request'
MARKERS = '/fcw/stream/markers'
SCENARIO = '/fcw/stream/scenario'
"""The run's case (fcw_msgs/Scenario, once per run, transient-local; DDS only): the whole
reconstruction, knowledge of the future like ``ground_truth_ttc``, for the project's own
evaluator and fcw stage as processes of their own."""
OUTCOME = '/fcw/stream/outcome'
"""The evaluator's answer to every step (fcw_msgs/Outcomes): no rows while the run goes on,
the run's one row at the step that ends it."""

STAGES = ('sensor', 'fcw', 'driver_model')
"""The stages the player waits for, in pipeline order."""
ANSWER_TOPICS = {'sensor': DETECTIONS, 'fcw': FCW_STATE, 'driver_model': BRAKE_REQUEST}
"""The topic each stage answers on."""
EVALUATOR = 'evaluator'
EXTERNAL = (*STAGES, EVALUATOR)
"""What ``--external`` can name: the stages and the evaluator (which answers on
:data:`OUTCOME`)."""

STREAM_TOPICS = {
    CLOCK: 'rosgraph_msgs/msg/Clock',
    EGO: 'nav_msgs/msg/Odometry',
    EGO_FOOTPRINT: 'geometry_msgs/msg/PolygonStamped',
    OBJECTS: 'fcw_msgs/msg/StreamObjects',
    OCCLUDERS: 'fcw_msgs/msg/StreamOccluders',
    GROUND_TRUTH_TTC: 'fcw_msgs/msg/StreamTTC',
    DETECTIONS: 'fcw_msgs/msg/StreamDetections',
    FCW_STATE: 'fcw_msgs/msg/FcwState',
    BRAKE_REQUEST: 'fcw_msgs/msg/BrakeRequest',
}
"""Every topic of a stream run and its type (what the recording holds)."""
PROCESS_TOPICS = {
    SCENARIO: 'fcw_msgs/msg/Scenario',
    OUTCOME: 'fcw_msgs/msg/Outcomes',
}
"""The topics our evaluator and fcw stage use as processes of their own, over DDS only (not
recorded: the scenario is the case, the outcome rows are the run's tables)."""

STEP_NS = 10_000_000
"""One step, dt = 0.01 s, in nanoseconds."""
STREAM_QOS_DEPTH = 2000
"""Keep-last depth of every stream topic: more steps than a case of the project's data has
before its first contact plus the braking (20 s; assumed: in lockstep at most one message
per topic is in flight, the depth matters for ``--realtime`` only)."""


def step_qos(depth: int = STREAM_QOS_DEPTH) -> QoSProfile:
    """Reliable, keep-last ``depth``, volatile: the per-step topics."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.VOLATILE)


def latched_qos(depth: int = 1) -> QoSProfile:
    """Reliable, keep-last, transient-local: the once-per-case topics (occluders, footprint)."""
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


def set_stamp(header_stamp: Any, stamp_ns: int) -> None:
    """Set a ``builtin_interfaces/Time`` from nanoseconds."""
    header_stamp.sec, header_stamp.nanosec = divmod(int(stamp_ns), 1_000_000_000)


def ns_of(stamp: Any) -> int:
    """Nanoseconds of a ``builtin_interfaces/Time``."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def scenario_case(raw: bytes, report: Callable[[str], None], who: str
                  ) -> tuple[Case, int] | None:
    """The case of a serialised ``fcw_msgs/Scenario`` of :data:`SCENARIO` (one run's case,
    sent once per run to the stages in other processes) and its stamp (ns); None when the
    message holds no valid case, reported as ``who: the error`` naming case and field."""
    from fcw_ros.core.errors import CaseError  # noqa: PLC0415
    from fcw_ros.io.messages import decode_scenario, scenario_to_case  # noqa: PLC0415

    msg = decode_scenario(raw)
    try:
        case = scenario_to_case(msg, source=SCENARIO)
    except CaseError as exc:
        report(f'{who}: {exc}')
        return None
    return case, ns_of(msg.header.stamp)


def yaw_of(orientation: Any) -> float:
    """Yaw (rad) of a quaternion about z."""
    return 2.0 * math.atan2(float(orientation.z), float(orientation.w))
