# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Viewer bags: written with rosbags (MCAP), read back with rosbags AnyReader and with the
mcap reader (mcap_ros2 decoder); poses and markers follow the known crossing case."""

from __future__ import annotations

import itertools
import json
import math
from pathlib import Path
from typing import Any

import pytest

from fcw_ros.core.case import G
from fcw_ros.report import scenes
from fcw_ros.report.scenes import SceneBagError, write_scene_bag

COMBINATION = (30.0, 2.0, 0.6)  # warning at -2 s, brake onset at -1.4 s: avoided
STEP = 0.1
POSE_TOPICS = (scenes.CAR_POSE_TOPIC, scenes.CAR_CF_POSE_TOPIC, scenes.CYCLIST_POSE_TOPIC)


@pytest.fixture
def bag(crossing: Any, tmp_path: Path) -> scenes.SceneBag:
    cases = [crossing.make('A-1'), crossing.make('B-2', occluded=True)]
    return write_scene_bag(tmp_path / 'scene_bag', cases, COMBINATION, frame_step_s=STEP)


def _read_all(path: Path) -> list[tuple[str, int, Any]]:
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import get_typestore, Stores

    out = []
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_JAZZY)) as reader:
        assert {c.topic: c.msgtype for c in reader.connections} == scenes.TOPICS
        for connection, timestamp, raw in reader.messages():
            out.append((connection.topic, timestamp,
                        reader.deserialize(raw, connection.msgtype)))
    return out


def _stamp_ns(header: Any) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def test_rosbags_reads_the_bag_back(bag: scenes.SceneBag, crossing: Any) -> None:
    messages = _read_all(bag.path)
    counts: dict[str, int] = {}
    for topic, _, _ in messages:
        counts[topic] = counts.get(topic, 0) + 1
    assert counts == bag.n_messages
    assert counts[scenes.INFO_TOPIC] == 2
    steps = counts[scenes.CLOCK_TOPIC]
    assert counts[scenes.MARKERS_TOPIC] == counts[scenes.CAR_POSE_TOPIC] == steps
    # /clock runs forward and every header carries the bag time
    clock = [(ts, m) for topic, ts, m in messages if topic == scenes.CLOCK_TOPIC]
    assert all(a[0] < b[0] for a, b in itertools.pairwise(clock))
    assert all(ts == m.clock.sec * 1_000_000_000 + m.clock.nanosec for ts, m in clock)
    for topic, ts, message in messages:
        if topic in POSE_TOPICS:
            assert _stamp_ns(message.header) == ts and message.header.frame_id == 'map'
    # the first case: poses follow the closed-form motion up to the impact
    info = [json.loads(m.data) for t, _, m in messages if t == scenes.INFO_TOPIC]
    assert [i['case_id'] for i in info] == ['A-1', 'B-2']
    assert info[0]['outcome'] == 'avoided' and info[0]['brake_time_s'] == pytest.approx(-1.4)
    start_ns = bag.segments[0][1]
    t_start = -2.0 - 0.5  # the animation starts half a second before the warning
    decel = 0.8 * G
    for topic, ts, message in messages:
        if ts > bag.segments[0][2]:
            break
        t = t_start + (ts - start_ns) * 1e-9
        position = message.pose.position if topic in POSE_TOPICS else None
        if topic == scenes.CAR_POSE_TOPIC:
            assert position.x == pytest.approx(crossing.car_x(min(t, 0.0)), abs=1e-6)
            assert position.y == pytest.approx(0.0, abs=1e-9)
        elif topic == scenes.CYCLIST_POSE_TOPIC:
            assert position.y == pytest.approx(crossing.cyclist_y(min(t, 0.0)), abs=1e-6)
            orientation = message.pose.orientation
            assert 2.0 * math.atan2(orientation.z, orientation.w) == pytest.approx(math.pi / 2)
        elif topic == scenes.CAR_CF_POSE_TOPIC:
            elapsed = min(max(t + 1.4, 0.0), crossing.car_speed / decel)
            if t <= -1.4:
                expected = crossing.car_x(t)
            else:
                expected = (crossing.car_x(-1.4) + crossing.car_speed * elapsed
                            - 0.5 * decel * elapsed ** 2)
            assert position.x == pytest.approx(expected, abs=1e-6), t


def test_markers(bag: scenes.SceneBag, crossing: Any) -> None:
    arrays = [(ts, m) for topic, ts, m in _read_all(bag.path) if topic == scenes.MARKERS_TOPIC]
    _, first = arrays[0]
    marker_type = first.markers[1].__class__
    assert first.markers[0].action == marker_type.DELETEALL
    by_ns = {m.ns: m for m in first.markers[1:]}
    assert set(by_ns) >= {scenes.NS_CAR, scenes.NS_CAR_CF, scenes.NS_CYCLIST, scenes.NS_CONE,
                          scenes.NS_CONE_EDGE, scenes.NS_SIGHT, scenes.NS_PATHS,
                          scenes.NS_LABEL}
    car = by_ns[scenes.NS_CAR]
    assert car.type == marker_type.CUBE
    assert (car.scale.x, car.scale.y) == pytest.approx((4.4, 1.8))
    cone = by_ns[scenes.NS_CONE]
    assert cone.type == marker_type.TRIANGLE_LIST
    assert len(cone.points) == 3 * scenes.CONE_SEGMENTS
    # every rim point of the cone is range_m from the apex, within +-FOV of the car heading
    apex = cone.points[0]
    for point in cone.points:
        if (point.x, point.y) == (apex.x, apex.y):
            continue
        assert math.hypot(point.x - apex.x, point.y - apex.y) == pytest.approx(50.0)
        assert abs(math.degrees(math.atan2(point.y - apex.y, point.x - apex.x))) <= 30.0 + 1e-9
    # the second case has its parked car; its line of sight is red while hidden (-2 s)
    start_b = bag.segments[1][1]
    arrays_b = [m for ts, m in arrays if ts >= start_b]
    occluders = [m for m in arrays_b[0].markers if m.ns == scenes.NS_OCCLUDERS]
    assert len(occluders) == 1 and len(occluders[0].points) % 3 == 0
    xs = [p.x for p in occluders[0].points]
    ys = [p.y for p in occluders[0].points]
    assert (min(xs), max(xs), min(ys), max(ys)) == pytest.approx((8.0, 12.0, -5.5, -3.5))
    at_minus_2 = arrays_b[round(0.5 / STEP)]  # 0.5 s after the start at -2.5 s
    sight = next(m for m in at_minus_2.markers if m.ns == scenes.NS_SIGHT)
    assert (sight.color.r, sight.color.g) == pytest.approx((1.0, 0.0))
    assert sight.points[1].x == pytest.approx(crossing.cyclist_x)
    assert sight.points[1].y == pytest.approx(crossing.cyclist_y(-2.0))


def test_mcap_reader_decodes_the_bag(bag: scenes.SceneBag) -> None:
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    (mcap_file,) = bag.mcap_files
    seen: dict[str, int] = {}
    with open(mcap_file, 'rb') as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        for schema in summary.schemas.values():
            assert schema.encoding == 'ros2msg'
        for channel in summary.channels.values():
            assert channel.message_encoding == 'cdr'
        for schema, channel, _, decoded in reader.iter_decoded_messages():
            seen[channel.topic] = seen.get(channel.topic, 0) + 1
            if channel.topic == scenes.MARKERS_TOPIC:
                assert schema.name == 'visualization_msgs/msg/MarkerArray'
                assert all(m.header.frame_id == 'map' for m in decoded.markers)
    assert seen == bag.n_messages


def test_existing_path_is_refused_unless_it_is_a_bag(crossing: Any, tmp_path: Path) -> None:
    path = tmp_path / 'bag'
    write_scene_bag(path, [crossing.make()], COMBINATION, frame_step_s=0.5)
    with pytest.raises(SceneBagError, match='exists'):
        write_scene_bag(path, [crossing.make()], COMBINATION, frame_step_s=0.5)
    again = write_scene_bag(path, [crossing.make('X-9')], COMBINATION, frame_step_s=0.5,
                            overwrite=True)
    assert again.case_ids == ['X-9'] and len(again.mcap_files) == 1
    other = tmp_path / 'not_a_bag'
    other.mkdir()
    (other / 'keep.txt').write_text('mine')
    with pytest.raises(SceneBagError, match='not a rosbag2'):
        write_scene_bag(other, [crossing.make()], COMBINATION, overwrite=True)
    assert (other / 'keep.txt').exists()
    with pytest.raises(SceneBagError, match='no case'):
        write_scene_bag(tmp_path / 'empty', [], COMBINATION)
