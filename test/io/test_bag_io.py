# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""MCAP bags in rosbag2 layout: read back by two independent readers, definitions inside."""

from __future__ import annotations

import json
from pathlib import Path
import shutil

import numpy as np
import pytest

pytest.importorskip('rclpy')
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader
from rosbags.typesys import get_types_from_msg

import fcw_msgs
from fcw_ros.core.errors import FormatError
from fcw_ros.core.evaluate import evaluate_case
from fcw_ros.io import bag as bagio
from msg_builders import case_to_scenario, outcomes_to_msg
from nodes_helpers import small_cases, SMALL_GRID


def _write_mixed_bag(path: Path) -> tuple[list, list]:
    cases = small_cases(4)
    records = [evaluate_case(c, SMALL_GRID) for c in cases]
    with bagio.BagRecorder(path) as bag:
        for i, (case, recs) in enumerate(zip(cases, records, strict=True)):
            bag.write(bagio.SCENARIO_TOPIC, serialize_message(
                case_to_scenario(case, index=i, count=len(cases))), 1000 + 10 * i)
            bag.write(bagio.OUTCOMES_TOPIC, serialize_message(
                outcomes_to_msg(case.case_id, case.scenario, case.weight, recs)), 1005 + 10 * i)
        assert bag.counts[bagio.SCENARIO_TOPIC] == 4
    return cases, records


def test_rosbags_anyreader_reads_messages_with_embedded_definitions(tmp_path: Path) -> None:
    cases, records = _write_mixed_bag(tmp_path / 'bag')
    assert (tmp_path / 'bag' / 'metadata.yaml').is_file()
    with AnyReader([tmp_path / 'bag']) as reader:
        topics = {c.topic: c for c in reader.connections}
        assert set(topics) == set(bagio.FCW_TOPICS)
        for topic, conn in topics.items():
            assert conn.msgtype == bagio.FCW_TOPICS[topic]
            assert 'MSG: std_msgs/Header' in conn.msgdef.data
        # AnyReader builds its types from the bag alone
        assert 'fcw_msgs/msg/Scenario' in reader.typestore.fielddefs
        scen = [reader.deserialize(raw, conn.msgtype) for conn, _, raw in
                reader.messages(connections=[topics[bagio.SCENARIO_TOPIC]])]
        outs = [reader.deserialize(raw, conn.msgtype) for conn, _, raw in
                reader.messages(connections=[topics[bagio.OUTCOMES_TOPIC]])]
    assert [m.case_id for m in scen] == [c.case_id for c in cases]
    np.testing.assert_array_equal(scen[2].cyclist.x, cases[2].cyclist.track.x)
    assert [m.index for m in scen] == [0, 1, 2, 3]
    assert list(outs[1].outcome) == [r.outcome for r in records[1]]
    np.testing.assert_array_equal(outs[1].impact_speed, [r.impact_speed_mps for r in records[1]])


def test_mcap_reader_with_ros2_decoder(tmp_path: Path) -> None:
    cases, records = _write_mixed_bag(tmp_path / 'bag')
    with open(tmp_path / 'bag' / 'bag.mcap', 'rb') as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None
        schemas = {s.name: s for s in summary.schemas.values()}
        assert {c.message_encoding for c in summary.channels.values()} == {'cdr'}
        for name in bagio.FCW_TOPICS.values():
            assert schemas[name].encoding == 'ros2msg'
            assert schemas[name].data.decode().strip()
        decoded = list(reader.iter_decoded_messages(topics=[bagio.OUTCOMES_TOPIC]))
    assert [d.decoded_message.case_id for d in decoded] == [c.case_id for c in cases]
    last = decoded[-1].decoded_message
    assert list(last.reason) == [r.reason for r in records[-1]]
    assert list(last.speed_reduction) == [r.speed_reduction_mps for r in records[-1]]
    assert [d.message.log_time for d in decoded] == [1005, 1015, 1025, 1035]


def test_definitions_hash_like_ros(tmp_path: Path) -> None:
    """The type hash in the bag equals the one rosidl computed for the installed fcw_msgs."""
    share = Path(fcw_msgs.__file__).resolve().parents[4] / 'share' / 'fcw_msgs' / 'msg'
    if not (share / 'Scenario.json').exists():
        pytest.skip('installed fcw_msgs has no type description JSON')
    store = bagio.fcw_typestore()
    for name in ('Scenario', 'Detections', 'Warnings', 'BrakeCommands', 'Outcomes'):
        desc = json.loads((share / f'{name}.json').read_text())
        ros_hash = next(h['hash_string'] for h in desc['type_hashes']
                        if h['type_name'] == f'fcw_msgs/msg/{name}')
        assert store.hash_rihs01(f'fcw_msgs/msg/{name}') == ros_hash


def test_typestore_from_the_field_tables_equals_rosbags_parser() -> None:
    """The fcw types are converted from the project's field tables; rosbags' own parser on
    the .msg files (on its Jazzy store) gives the same definitions of every fcw type and of
    the standard types they nest, so the same ros2msg text and hash go into every bag,
    whichever of the two stores wrote it."""
    from rosbags.typesys import get_typestore, Stores

    parsed = get_typestore(Stores.ROS2_JAZZY)
    parsed.register(bagio._parsed_fielddefs())
    small, full = bagio.fcw_only_typestore(), bagio.fcw_typestore()
    names = [f'fcw_msgs/msg/{path.stem}' for path in
             sorted(bagio.msg_definition_dir().glob('*.msg'))]
    assert len(names) >= 16 and set(names) <= set(small.fielddefs)
    assert 'geometry_msgs/msg/Pose' in small.fielddefs   # nested in StreamObject
    assert 'rosgraph_msgs/msg/Clock' not in small.fielddefs
    assert 'rosgraph_msgs/msg/Clock' in full.fielddefs
    for name in small.fielddefs:
        assert small.fielddefs[name] == parsed.fielddefs[name] == full.fielddefs[name], name
    for name in names:
        text = parsed.generate_msgdef(name, ros_version=2)
        assert (small.generate_msgdef(name, ros_version=2) == text
                == full.generate_msgdef(name, ros_version=2)), name
        assert small.hash_rihs01(name) == parsed.hash_rihs01(name) == full.hash_rihs01(name)


def test_a_table_not_converted_falls_back_to_rosbags_parser(
        monkeypatch: pytest.MonkeyPatch) -> None:
    """Should a table need what the conversion leaves to rosbags (a bounded string, ...),
    both stores are the Jazzy store with the fcw types parsed from the .msg files."""
    expected = bagio.fcw_typestore().fielddefs['fcw_msgs/msg/Scenario']

    def refuse(tables: object) -> dict:
        raise bagio.NotConvertibleError('fcw_msgs/msg/Scenario.case_id')

    monkeypatch.setattr(bagio, 'rosbags_fielddefs', refuse)
    cached = (bagio.fcw_typestore, bagio.fcw_only_typestore, bagio._converted_fielddefs)
    for store in cached:
        store.cache_clear()
    try:
        full, small = bagio.fcw_typestore(), bagio.fcw_only_typestore()
        assert small is full and 'rosgraph_msgs/msg/Clock' in full.fielddefs
        assert full.fielddefs['fcw_msgs/msg/Scenario'] == expected
    finally:
        for store in cached:
            store.cache_clear()


def test_writer_takes_the_small_store_for_fcw_topics_only(tmp_path: Path) -> None:
    """A bag of the /fcw topics is written from fcw_only_typestore; one with a standard
    topic beside them (the stream engine's /clock) from the Jazzy store."""
    with bagio.BagRecorder(tmp_path / 'fcw'):
        pass
    with open(tmp_path / 'fcw' / 'fcw.mcap', 'rb') as handle:
        schemas = make_reader(handle).get_summary().schemas.values()
    full = bagio.fcw_typestore()
    assert sorted(schema.name for schema in schemas) == sorted(bagio.FCW_TOPICS.values())
    for schema in schemas:   # the definitions the Jazzy store would have written
        assert (schema.data.decode()
                == full.generate_msgdef(schema.name, ros_version=2)[0]), schema.name
    assert bagio._writer_typestore(bagio.FCW_TOPICS.values()) is bagio.fcw_only_typestore()
    assert (bagio._writer_typestore(['rosgraph_msgs/msg/Clock', 'fcw_msgs/msg/Scenario'])
            is bagio.fcw_typestore())


def test_tables_rosbags_renames_are_not_converted() -> None:
    """Fixed arrays, sequences and constants convert as rosbags' parser reads them; a
    bounded string or sequence or a byte field is left to that parser (fcw_typestore's
    fallback), which writes them its own way."""
    from fcw_ros.io.msgs.schema import parse_msg

    for text in ('string<=8 name\n', 'float64[<=3] xs\n', 'byte b\n'):
        with pytest.raises(bagio.NotConvertibleError):
            bagio.rosbags_fielddefs([parse_msg(text, 'x_msgs/msg/Y')])
    text = 'int32[3] a\nstring s\nuint8[] u\nfloat64 LIMIT=1.5\n'
    assert (bagio.rosbags_fielddefs([parse_msg(text, 'x_msgs/msg/Y')])
            == get_types_from_msg(text, 'x_msgs/msg/Y'))


def test_read_scenarios_from_directory_and_bare_mcap(tmp_path: Path) -> None:
    cases = small_cases(5)
    assert bagio.write_scenario_bag(tmp_path / 'scen', cases, source='unit') == 5
    for where in (tmp_path / 'scen', tmp_path / 'scen' / 'scen.mcap'):
        result = bagio.read_scenarios(where)
        assert result.errors == []
        assert [c.case_id for c in result.cases] == [c.case_id for c in cases]
        assert [evaluate_case(c, SMALL_GRID) for c in result.cases] == \
            [evaluate_case(c, SMALL_GRID) for c in cases]
    # a copy of the .mcap file alone (as shipped in bags/) reads the same
    shutil.copy(tmp_path / 'scen' / 'scen.mcap', tmp_path / 'alone.mcap')
    assert len(bagio.read_scenarios(tmp_path / 'alone.mcap').cases) == 5


def test_bad_scenarios_in_a_bag_are_reported_not_fatal(tmp_path: Path) -> None:
    cases = small_cases(3)
    with bagio.BagRecorder(tmp_path / 'b', {bagio.SCENARIO_TOPIC: 'fcw_msgs/msg/Scenario'}) as bag:
        for i, case in enumerate([cases[0], cases[1], cases[0]]):
            msg = case_to_scenario(case, index=i, count=3)
            if i == 1:
                msg.cyclist.yaw = msg.cyclist.yaw[:10]
            bag.write(bagio.SCENARIO_TOPIC, serialize_message(msg), i)
    result = bagio.read_scenarios(tmp_path / 'b')
    assert [c.case_id for c in result.cases] == [cases[0].case_id]
    assert [(e.case_id, e.field) for e in result.errors] == [
        (cases[1].case_id, 'cyclist.track.yaw'), (cases[0].case_id, 'case_id')]


def test_recorder_refuses_misuse(tmp_path: Path) -> None:
    bag = bagio.BagRecorder(tmp_path / 'b', {bagio.SCENARIO_TOPIC: 'fcw_msgs/msg/Scenario'})
    with pytest.raises(FormatError, match='not recorded'):
        bag.write(bagio.OUTCOMES_TOPIC, b'', 0)
    bag.close()
    bag.close()
    with pytest.raises(FormatError, match='closed'):
        bag.write(bagio.SCENARIO_TOPIC, b'', 0)
    with pytest.raises(Exception, match='exists'):
        bagio.BagRecorder(tmp_path / 'b')
    with pytest.raises(FormatError, match='no such bag'):
        list(bagio.iter_bag_messages(tmp_path / 'missing.mcap'))
    (tmp_path / 'garbage.mcap').write_bytes(b'not an mcap file')
    with pytest.raises(FormatError, match='cannot read bag'):
        list(bagio.iter_bag_messages(tmp_path / 'garbage.mcap'))


def test_topics_absent_from_the_bag_give_nothing(tmp_path: Path) -> None:
    bagio.write_scenario_bag(tmp_path / 'scen', small_cases(2))
    for where in (tmp_path / 'scen', tmp_path / 'scen' / 'scen.mcap'):
        assert list(bagio.iter_bag_messages(where, ['/not/there'])) == []
        assert len(list(bagio.iter_bag_messages(where))) == 2
    assert bagio.read_outcomes(tmp_path / 'scen') == []
