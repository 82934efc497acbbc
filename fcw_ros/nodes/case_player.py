# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``case_player`` node: publishes one ``fcw_msgs/Scenario`` per case.

Cases come from a case file (fcw-case/1 JSON Lines, ``.jsonl`` / ``.jsonl.gz``), from CSV
tables (``cases.csv``, ``samples.csv``, ``occluders.csv``), from a bag (a rosbag2
directory or an ``.mcap`` file: the ``/fcw/scenario`` topic of a bag the evaluator
recorded, or a pose-level bag of car and cyclist ``PoseStamped``), or, inside the
``sweep``, from :meth:`CasePlayerNode.play`. Bad cases are logged (case id and field) and
left out.

The player waits until the graph is ready (``min_subscribers`` matched subscriptions on
``/fcw/scenario`` and, with ``wait_for_graph``, a publisher and ``downstream_subscribers``
subscribers on every downstream /fcw topic), then publishes, keeping at most
``max_in_flight`` cases without an answer on ``/fcw/outcomes`` (0: all at once; the topic
depth must then hold them all).
With ``publish_poses`` it also plays every case step by step for live viewers: car and
cyclist ``geometry_msgs/PoseStamped`` and ``/clock``, at ``playback_rate`` times real time.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import math
import os
from pathlib import Path
import time
from typing import Any

from geometry_msgs.msg import PoseStamped
from rclpy.qos import QoSProfile
from rclpy.task import Future
from rosgraph_msgs.msg import Clock

from fcw_msgs.msg import Outcomes, Scenario
from fcw_ros.core.case import Case, DT
from fcw_ros.core.errors import ParameterError
from fcw_ros.io.bag import (
    BRAKE_COMMANDS_TOPIC,
    DETECTIONS_TOPIC,
    OUTCOMES_TOPIC,
    SCENARIO_TOPIC,
    WARNINGS_TOPIC,
)
from fcw_ros.io.messages import encode_scenario, peek_case_id, SHARED_SCENARIO_DECODER
from fcw_ros.nodes.interface import NodeInterface
from fcw_ros.nodes.parameters import finite, Param, QOS_DEPTH_PARAM, ValidatedNode
from fcw_ros.nodes.qos import pipeline_qos
from fcw_ros.nodes.run import run_node
from fcw_ros.process.exits import EXIT_INCOMPLETE, EXIT_OK

__all__ = ['CasePlayerNode', 'INTERFACE', 'PLAYER_PARAMS', 'load_case_source', 'main']

CAR_POSE_TOPIC = '/car/pose'
CYCLIST_POSE_TOPIC = '/cyclist/pose'
"""The pose topics (the defaults of the pose-bag importer, so a recording re-imports)."""


def load_case_source(path: str | os.PathLike[str]) -> Any:
    """Read cases from any case source: :func:`fcw_ros.io.read.read_cases` (chosen by
    content: JSON Lines, case store, CSV or PCM tables, scenario or pose bag, OpenSCENARIO,
    CommonRoad; see ``docs/import.md``).

    :returns: a :class:`fcw_ros.io.read.ReadResult` (cases, errors, warnings)
    :raises FormatError: when the path cannot be read at all or is of no known kind
    """
    from fcw_ros.io.read import read_cases  # noqa: PLC0415

    return read_cases(path)


def _positive(name: str) -> Callable[[float], float]:
    return lambda v: finite(name, v, minimum=0.0, strict=True)


def _non_negative(name: str) -> Callable[[float], float]:
    return lambda v: finite(name, v, minimum=0.0)


def _counts(name: str) -> Callable[[Sequence[int]], tuple[int, ...]]:
    def check(values: Sequence[int]) -> tuple[int, ...]:
        out = tuple(int(v) for v in values)
        if len(out) != 3 or min(out) < 0:
            raise ParameterError(name, f'expected three integers >= 0, got {list(out)}')
        return out
    return check


def _count(name: str) -> Callable[[int], int]:
    def check(value: int) -> int:
        if int(value) < 0:
            raise ParameterError(name, f'must be >= 0, got {value}')
        return int(value)
    return check


PLAYER_PARAMS = (
    Param('cases_file', '', 'Cases to play: any case source (fcw-case/1 JSON Lines, CSV or '
          "PCM tables, OpenSCENARIO, CommonRoad, ...; docs/import.md); '' for none.",
          read_only=True),
    Param('bag_file', '', 'Bag to play (rosbag2 directory or .mcap): its /fcw/scenario topic, '
          "or a pose-level bag; '' for none.", read_only=True),
    Param('source', '', "Label of the data in the scenario messages ('' = the file name).",
          read_only=True),
    Param('frame_id', 'map', 'World frame of the published poses.', read_only=True),
    Param('min_subscribers', 4, 'Matched subscriptions on /fcw/scenario to wait for before '
          'publishing (sensor, fcw, driver_model, evaluator).', check=_count('min_subscribers'),
          int_range=(0, 1000)),
    Param('wait_for_graph', True, 'Also wait for a publisher and downstream_subscribers '
          'subscribers on every downstream /fcw topic.'),
    Param('downstream_subscribers', [2, 2, 1], 'Subscribers to wait for on /fcw/detections '
          '(fcw, evaluator), /fcw/warnings (driver_model, evaluator) and '
          '/fcw/brake_commands (evaluator).', check=_counts('downstream_subscribers'),
          constraints='three integers >= 0'),
    Param('wait_timeout_s', 30.0, 'Give up (error, nothing published) when the graph is not '
          'ready after this long (s); 0 waits forever.', check=_non_negative('wait_timeout_s'),
          float_range=(0.0, 3600.0)),
    Param('settle_s', 0.5, 'Extra wait once the graph looks ready, for the other processes '
          'to match their own endpoints (s).', check=_non_negative('settle_s'),
          float_range=(0.0, 60.0)),
    Param('max_in_flight', 64, 'Most cases published without an answer on /fcw/outcomes; 0 '
          'publishes every case at once.', check=_count('max_in_flight'),
          int_range=(0, 1_000_000)),
    Param('publish_poses', False, 'Play every case step by step for live viewers: car and '
          f'cyclist PoseStamped ({CAR_POSE_TOPIC}, {CYCLIST_POSE_TOPIC}) and /clock.'),
    Param('playback_rate', 1.0, 'Speed of the pose playback relative to real time.',
          check=_positive('playback_rate'), float_range=(0.0, 1000.0), constraints='> 0'),
    Param('shutdown_when_done', False, 'Stop once every case has been answered on '
          '/fcw/outcomes.', read_only=True),
    QOS_DEPTH_PARAM,
)

INTERFACE = NodeInterface(
    'case_player',
    'reads cases (fcw-case/1 .jsonl / .jsonl.gz, CSV tables, or a bag: the /fcw/scenario '
    'topic the evaluator recorded, or car and cyclist poses) and publishes one scenario per '
    'case once the graph is ready, at most max_in_flight cases ahead of the outcomes. '
    'Optionally it plays every case step by step for live viewers.',
    subscribes=((OUTCOMES_TOPIC, 'fcw_msgs/msg/Outcomes, flow control'),),
    publishes=((SCENARIO_TOPIC, 'fcw_msgs/msg/Scenario'),
               (CAR_POSE_TOPIC, 'geometry_msgs/msg/PoseStamped, with publish_poses'),
               (CYCLIST_POSE_TOPIC, 'geometry_msgs/msg/PoseStamped, with publish_poses'),
               ('/clock', 'rosgraph_msgs/msg/Clock, with publish_poses')),
    params=PLAYER_PARAMS, config='config/case_player.yaml',
    example='bag_file:=bags/euro_ncap.mcap',
    incomplete='the graph was not ready within wait_timeout_s (nothing published)')


def _quaternion_z(yaw: float) -> tuple[float, float]:
    return math.sin(0.5 * yaw), math.cos(0.5 * yaw)


class CasePlayerNode(ValidatedNode):
    """Plays cases as scenario messages, with flow control on the outcomes.

    :param node_name: node name (default ``case_player``)
    :param kwargs: passed to :class:`rclpy.node.Node`
    :raises FormatError: when ``cases_file`` / ``bag_file`` cannot be read
    """

    def __init__(self, node_name: str = 'case_player', **kwargs: Any):
        super().__init__(node_name, PLAYER_PARAMS, **kwargs)
        p = self.p
        self.qos = pipeline_qos(p['qos_depth'])
        self.publisher = self.create_publisher(Scenario, SCENARIO_TOPIC, self.qos)
        self.outcome_subscription = self.create_subscription(
            Outcomes, OUTCOMES_TOPIC, self.on_outcomes, self.qos, raw=True)
        self.cases: list[Case] = []
        self._first_index, self._count = 0, 0   # set by play()
        self.source = ''
        self.done = Future()
        self.published = 0
        self.answered = 0
        self.failed = False
        self._outstanding: set[str] = set()
        self._ready: Callable[[], bool] | None = None
        self._playing = False
        self._ready_since: float | None = None
        self._wait_start = time.monotonic()
        self._pose_publishers: tuple[Any, Any, Any] | None = None
        self._pose_timer: Any = None
        self._pose_case: Case | None = None
        self._pose_step = 0
        self._clock_ns = 0
        if p['publish_poses']:
            viewer_qos = QoSProfile(depth=100)
            self._pose_publishers = (
                self.create_publisher(PoseStamped, CAR_POSE_TOPIC, viewer_qos),
                self.create_publisher(PoseStamped, CYCLIST_POSE_TOPIC, viewer_qos),
                self.create_publisher(Clock, '/clock', viewer_qos))
        files = [name for name in ('cases_file', 'bag_file') if p[name]]
        if len(files) == 2:
            raise ParameterError('bag_file', 'set either cases_file or bag_file, not both')
        if files:
            path = p[files[0]]
            result = load_case_source(path)
            for error in result.errors:
                self.get_logger().error(f'skipping bad case: {error}')
            for warning in getattr(result, 'warnings', ()):
                self.get_logger().warning(str(warning))
            crashes = [c for c in result.cases if c.kind == 'crash']
            if len(crashes) < len(result.cases):
                # near misses have no outcome: sweep runs them for their warnings only
                self.get_logger().warning(
                    f'not playing {len(result.cases) - len(crashes)} conflict case(s) '
                    '(kind: conflict): their nuisance-warning rates come from sweep')
            self.play(crashes, source=p['source'] or Path(path).name)
        self._timer = self.create_timer(0.05, self._tick)

    # ------------------------------------------------------------------ control

    def play(self, cases: Sequence[Case], *, source: str = '',
             ready: Callable[[], bool] | None = None, first_index: int = 0,
             count: int | None = None) -> Future:
        """Publish these cases as soon as the graph is ready.

        :param cases: the cases, published in this order (``index`` / ``count`` accordingly)
        :param source: the ``source`` label of the messages
        :param ready: optional readiness test replacing the subscriber checks (the sweep
            passes one that looks at every publisher of the graph it built)
        :param first_index: the ``index`` of the first case, and ``count`` the cases of the
            whole run (default: these cases), when they are one share of a larger run
        :returns: :attr:`done`, completed when every case has been answered
        """
        self.cases = list(cases)
        self._first_index = first_index
        self._count = len(self.cases) if count is None else count
        self.source = source
        self._ready = ready
        self._playing = True
        self._wait_start = time.monotonic()
        if not self.cases and not self.done.done():
            self.done.set_result(0)
        return self.done

    def graph_ready(self) -> bool:
        """Whether the subscribers the player waits for are there."""
        if self._ready is not None:
            return self._ready()
        if self.publisher.get_subscription_count() < self.p['min_subscribers']:
            return False
        if self.p['wait_for_graph']:
            for topic, need in zip((DETECTIONS_TOPIC, WARNINGS_TOPIC, BRAKE_COMMANDS_TOPIC),
                                   self.p['downstream_subscribers'], strict=True):
                if self.count_publishers(topic) < 1 or self.count_subscribers(topic) < need:
                    return False
        return True

    def _tick(self) -> None:
        if not self._playing or self.failed or self.published >= len(self.cases):
            return
        if self.published == 0 and self._ready_since is None:
            if not self.graph_ready():
                timeout = self.p['wait_timeout_s']
                if timeout > 0 and time.monotonic() - self._wait_start > timeout:
                    self.failed = True
                    self.get_logger().error(
                        f'graph not ready after {timeout:g} s: '
                        f'{self.publisher.get_subscription_count()} subscriber(s) on '
                        f'{SCENARIO_TOPIC}, need {self.p["min_subscribers"]}; nothing '
                        'published, exiting with status 1')
                    if not self.done.done():
                        self.done.set_result(0)
                return
            self._ready_since = time.monotonic()
        settle = 0.0 if self._ready is not None else self.p['settle_s']
        if time.monotonic() - (self._ready_since or 0.0) < settle:
            return
        self._fill()

    def _fill(self) -> None:
        limit = self.p['max_in_flight']
        while self.published < len(self.cases) and self._pose_case is None and (
                limit == 0 or len(self._outstanding) < limit):
            self._publish(self.published)

    def _publish(self, index: int) -> None:
        case = self.cases[index]
        raw = encode_scenario(case, index=self._first_index + index, count=self._count,
                              source=self.source,
                              frame_id=self.p['frame_id'], stamp=self.stamp_pair())
        # the nodes of this process (the sweep's graph) get the case without validating it
        # again; those of other processes decode and validate the message themselves
        SHARED_SCENARIO_DECODER.remember(raw, case)
        self._outstanding.add(case.case_id)
        self.published += 1
        self.publisher.publish(raw)
        if self._pose_publishers is not None:
            self._start_poses(case)

    def on_outcomes(self, raw: bytes) -> None:
        """An answer for one case (only its id is read): free a slot, publish the next."""
        try:
            case_id = peek_case_id(raw)
        except ValueError:
            return
        if case_id not in self._outstanding:
            return
        self._outstanding.discard(case_id)
        self.answered += 1
        if self.answered >= len(self.cases):
            if not self.done.done():
                self.done.set_result(self.answered)
            return
        if self._ready_since is not None or self._ready is not None:
            self._fill()

    # ------------------------------------------------------------------ poses

    def _start_poses(self, case: Case) -> None:
        self._pose_case = case
        self._pose_step = 0
        period = DT / self.p['playback_rate']
        self._pose_timer = self.create_timer(period, self._pose_tick)

    def _pose_tick(self) -> None:
        case = self._pose_case
        assert self._pose_publishers is not None
        if case is None:
            return
        k = self._pose_step
        if k >= case.n_samples:
            self.destroy_timer(self._pose_timer)
            self._pose_timer = None
            self._pose_case = None
            self._fill()
            return
        car_pub, cyc_pub, clock_pub = self._pose_publishers
        self._clock_ns += round(DT * 1e9)
        sec, nanosec = divmod(self._clock_ns, 1_000_000_000)
        clock = Clock()
        clock.clock.sec, clock.clock.nanosec = sec, nanosec
        clock_pub.publish(clock)
        for agent, pub in ((case.car, car_pub), (case.cyclist, cyc_pub)):
            pose = PoseStamped()
            pose.header.frame_id = self.p['frame_id']
            pose.header.stamp = clock.clock
            pose.pose.position.x = float(agent.track.x[k])
            pose.pose.position.y = float(agent.track.y[k])
            z, w = _quaternion_z(float(agent.track.yaw[k]))
            pose.pose.orientation.z, pose.pose.orientation.w = z, w
            pub.publish(pose)
        self._pose_step += 1


def main(argv: Sequence[str] | None = None) -> int:
    """Run the case player (``ros2 run fcw_ros case_player --ros-args -p cases_file:=...``).

    With ``shutdown_when_done`` the process exits once every case has been answered. When
    the graph is not ready within ``wait_timeout_s`` it exits with status 1 (with or
    without ``shutdown_when_done``).
    """
    state: dict[str, Any] = {}

    def factory(**kwargs: Any) -> CasePlayerNode:
        node = CasePlayerNode(**kwargs)
        state['node'] = node
        return node

    def until_done(node: Any) -> Future:
        if node.p['shutdown_when_done']:
            return node.done
        gave_up = Future()   # without shutdown_when_done: only when the graph never came
        node.done.add_done_callback(lambda _: gave_up.set_result(1) if node.failed else None)
        return gave_up

    code = run_node(factory, argv, interface=INTERFACE, until_done=until_done)
    node = state.get('node')
    if code == EXIT_OK and node is not None and node.failed:
        return EXIT_INCOMPLETE
    return code


if __name__ == '__main__':
    raise SystemExit(main())
