# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""docs/stream.md, the contract an external node implements, says what the engine does:
its topics and types, every field of the stream messages with its type, the QoS depth."""

from __future__ import annotations

from pathlib import Path
import re

import pytest

pytest.importorskip('rclpy')

from fcw_ros.nodes.stream import topics as tp

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / 'docs' / 'stream.md').read_text(encoding='utf-8')
PRIMITIVES = {'bool', 'string', 'float64', 'float32', 'int32', 'uint32', 'uint8', 'int64'}


def _rows() -> list[list[str]]:
    return [[cell.strip() for cell in line.strip().strip('|').split('|')]
            for line in DOC.splitlines() if line.startswith('| ')]


def _msg_fields(name: str) -> list[tuple[str, str]]:
    """(field, type) of msg_defs/msg/NAME.msg, package-qualified as the doc writes them."""
    fields = []
    for raw in (ROOT / 'msg_defs' / 'msg' / f'{name}.msg').read_text().splitlines():
        line = raw.split('#', 1)[0].strip()
        if not line or '=' in line:
            continue
        kind, field = line.split()[:2]
        base = kind.removesuffix('[]')
        if base not in PRIMITIVES and '/' not in base:
            kind = f'fcw_msgs/{kind}'
        fields.append((field, kind))
    return fields


def test_every_topic_with_its_type() -> None:
    documented = {}
    for cells in _rows():
        topics = [t for t in re.findall(r'`(/[^`]+)`', cells[0])]
        types = [t for cell in cells[1:2] for t in re.findall(r'`([a-z_]+/msg/[A-Za-z]+)`',
                                                                    cell)]
        if len(topics) == 1 and len(types) == 1:
            documented[topics[0]] = types[0]
    engine = {**tp.STREAM_TOPICS, **tp.PROCESS_TOPICS,
              tp.MARKERS: 'visualization_msgs/msg/MarkerArray'}
    for topic, msg_type in engine.items():
        if topic in documented:
            assert documented[topic] == msg_type, topic
        else:   # in prose: "sensor, `/fcw/...`, `type`", "`/fcw/...` (`type`"
            assert re.search(rf'`{re.escape(topic)}`(, | \()`{re.escape(msg_type)}`', DOC), \
                topic
    assert set(documented) <= set(engine)


@pytest.mark.parametrize('message', ['StreamObjects', 'StreamObject', 'StreamOccluders',
                                     'StreamDetection', 'FcwState', 'BrakeRequest'])
def test_every_field_with_its_type(message: str) -> None:
    """Each field of the message has a table row naming it (first cell) with its type."""
    typed: dict[str, set[str]] = {}
    for cells in _rows():
        if len(cells) >= 2:
            for name in re.findall(r'`([a-z_0-9]+)`', cells[0]):
                typed.setdefault(name, set()).add(cells[1].strip('`'))
    for field, kind in _msg_fields(message):
        assert kind in typed.get(field, set()), f'{message}.{field}: {kind}'


def test_the_messages_given_in_prose() -> None:
    for field, kind in _msg_fields('StreamDetections') + _msg_fields('StreamTTC'):
        assert f'`{kind} {field}`' in DOC, (field, kind)
    for field, kind in _msg_fields('Occluder'):
        assert f'`{kind} {field}`' in DOC, (field, kind)


def test_qos_depths() -> None:
    assert f'keep last, depth {tp.STREAM_QOS_DEPTH}' in DOC
    assert tp.step_qos().depth == tp.STREAM_QOS_DEPTH
    assert 'keep last, depth 1 | transient local' in DOC and tp.latched_qos().depth == 1
