# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The schema-driven CDR codec against rclpy's and rosbags' serialisation, over random
field values of every fcw_msgs type (empty arrays and strings, unicode, NaN, inf)."""

from __future__ import annotations

import functools
import importlib
import math
from pathlib import Path
from typing import Any

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import pytest

from fcw_ros.io import msgs
from fcw_ros.io.bag import fcw_typestore
from fcw_ros.io.msgs.cdr import Codec
from fcw_ros.io.msgs.schema import Field, MsgType, PRIMITIVES

rclpy_serialization = pytest.importorskip('rclpy.serialization')

TYPES = [t.name for t in msgs.fcw_message_types()]
STANDARD = ['std_msgs/msg/Header', 'builtin_interfaces/msg/Time', 'geometry_msgs/msg/Pose',
            'geometry_msgs/msg/Point', 'geometry_msgs/msg/Quaternion',
            'geometry_msgs/msg/Vector3']

_INT_RANGES = {'int8': (-2**7, 2**7 - 1), 'uint8': (0, 255), 'byte': (0, 255),
               'char': (0, 255), 'int16': (-2**15, 2**15 - 1), 'uint16': (0, 2**16 - 1),
               'int32': (-2**31, 2**31 - 1), 'uint32': (0, 2**32 - 1),
               'int64': (-2**63, 2**63 - 1), 'uint64': (0, 2**64 - 1)}
_TEXT = st.text(st.characters(codec='utf-8', exclude_characters='\x00'), max_size=12)
_FLOAT = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                   st.sampled_from([0.0, -0.0, math.nan, math.inf, -math.inf, 5e-324]))


def _element(item: Field) -> st.SearchStrategy[Any]:
    if item.nested is not None:
        return _message(item.nested)
    if item.type == 'string':
        return _TEXT
    if item.type == 'bool':
        return st.booleans()
    if item.type == 'float64':
        return _FLOAT
    if item.type == 'float32':
        return st.floats(width=32)
    low, high = _INT_RANGES[item.type]
    return st.integers(low, high)


def _value(item: Field) -> st.SearchStrategy[Any]:
    element = _element(item)
    if item.length is not None:
        return st.lists(element, min_size=item.length, max_size=item.length)
    if item.sequence:
        return st.lists(element, max_size=item.bound if item.bound is not None else 7)
    return element


def _message(msgtype: MsgType) -> st.SearchStrategy[dict[str, Any]]:
    """Random fields of one message: every field, or (half the time) some left out."""
    full = st.fixed_dictionaries({f.name: _value(f) for f in msgtype.fields})
    return st.one_of(full, full.flatmap(lambda d: st.sets(st.sampled_from(sorted(d)))
                                        .map(lambda drop: {k: v for k, v in d.items()
                                                           if k not in drop})))


def _filled(msgtype: MsgType, value: dict[str, Any]) -> dict[str, Any]:
    """``value`` with the table's default for every field it leaves out."""
    out = {}
    for item in msgtype.fields:
        if item.name in value:
            got = value[item.name]
        elif item.nested is not None and not item.is_array:
            got = {}
        else:
            got = item.default
        if item.nested is not None:
            got = ([_filled(item.nested, v or {}) for v in got] if item.is_array
                   else _filled(item.nested, got))
        out[item.name] = got
    return out


def _rclpy_class(name: str) -> Any:
    package, _, short = name.split('/')
    return getattr(importlib.import_module(f'{package}.msg'), short)


def _rclpy(msgtype: MsgType, value: dict[str, Any]) -> Any:
    """The rclpy message of (filled) fields."""
    kwargs = {}
    for item in msgtype.fields:
        got = value[item.name]
        if item.nested is not None:
            got = ([_rclpy(item.nested, v) for v in got] if item.is_array
                   else _rclpy(item.nested, got))
        elif item.is_array:
            got = list(got)
        kwargs[item.name] = got
    return _rclpy_class(msgtype.name)(**kwargs)


def _numpy_dtype(item: Field) -> str:
    return {'bool': 'bool', 'float64': 'f8', 'float32': 'f4'}.get(
        item.type, {1: 'u1', 2: 'u2', 4: 'u4', 8: 'u8'}[PRIMITIVES[item.type][1]].replace(
            'u', 'i' if item.type.startswith('int') else 'u'))


def _rosbags(store: Any, msgtype: MsgType, value: dict[str, Any]) -> Any:
    """The rosbags message of (filled) fields."""
    kwargs = {}
    for item in msgtype.fields:
        got = value[item.name]
        if item.nested is not None:
            got = ([_rosbags(store, item.nested, v) for v in got] if item.is_array
                   else _rosbags(store, item.nested, got))
        elif item.is_array and item.type != 'string':
            got = np.array(got, dtype=_numpy_dtype(item))
        elif item.is_array:
            got = list(got)
        kwargs[item.name] = got
    return store.types[msgtype.name](**kwargs)


def _same(decoded: Any, msgtype: MsgType, value: dict[str, Any], where: str = '') -> None:
    """Every decoded field equals the (filled) value, NaN equal to NaN, types as rclpy's."""
    assert list(decoded.__dict__) == list(msgtype.field_names), where
    for item in msgtype.fields:
        got, want, path = getattr(decoded, item.name), value[item.name], f'{where}.{item.name}'
        if item.nested is not None:
            if item.is_array:
                assert len(got) == len(want), path
                for i, (a, b) in enumerate(zip(got, want, strict=True)):
                    _same(a, item.nested, b, f'{path}[{i}]')
            else:
                _same(got, item.nested, want, path)
        elif item.is_array and item.type != 'string':
            assert isinstance(got, np.ndarray) and got.ndim == 1, path
            np.testing.assert_array_equal(got, np.array(want, dtype=got.dtype), err_msg=path)
            if item.type == 'float64':   # the very same doubles (signed zeros, NaN)
                assert got.astype('<f8').tobytes() == np.array(want, '<f8').tobytes(), path
        elif item.type in ('float64', 'float32') and not item.is_array:
            assert type(got) is float, path
            assert (math.isnan(got) and math.isnan(want)) or (
                got == want and math.copysign(1, got) == math.copysign(1, want)), path
        else:
            assert got == (list(want) if item.is_array else want), path
            assert type(got) is (list if item.is_array else type(want)), path


@pytest.fixture(scope='module')
def store() -> Any:
    return fcw_typestore()


@functools.cache
def _marked_codec(name: str) -> Codec:
    """The codec of ``name`` that writes 0xA5 into padding."""
    return Codec(msgs.message_type(name), pad_byte=0xA5)


def _check(name: str, value: dict[str, Any], store: Any) -> None:
    msgtype = msgs.message_type(name)
    filled = _filled(msgtype, value)
    ours = msgs.encode(name, value)
    assert ours[:4] == b'\x00\x01\x00\x00'
    # rosbags: the same bytes (both write zero padding)
    theirs = _rosbags(store, msgtype, filled)
    assert bytes(store.serialize_cdr(theirs, name)) == ours
    # rclpy: the same bytes except its padding (left uninitialised) and a tail after the
    # message; padding found by writing it with another byte
    ref = _rclpy(msgtype, filled)
    raw = rclpy_serialization.serialize_message(ref)
    marked = _marked_codec(name).encode(value)
    assert len(raw) >= len(ours) and len(marked) == len(ours)
    data_bytes = [i for i in range(len(ours)) if ours[i] == marked[i]]
    assert [raw[i] for i in data_bytes] == [ours[i] for i in data_bytes]
    assert all(ours[i] == 0 for i in range(len(ours)) if i not in set(data_bytes))
    # every reader gets the fields back
    _same(msgs.decode(name, ours), msgtype, filled, 'ours')
    _same(msgs.decode(name, raw), msgtype, filled, 'rclpy')
    _same(msgs.decode(name, marked), msgtype, filled, 'padding')
    big = bytes(store.serialize_cdr(theirs, name, little_endian=False))
    assert big[:2] == b'\x00\x00'
    _same(msgs.decode(name, big), msgtype, filled, 'big-endian')
    _same(msgs.decode(name, rclpy_serialization.serialize_message(
        rclpy_serialization.deserialize_message(ours, type(ref)))), msgtype, filled, 'rclpy')


@pytest.mark.parametrize('name', TYPES + STANDARD)
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.data_too_large])
@given(data=st.data())
def test_codec_matches_rclpy_and_rosbags(name: str, data: st.DataObject, store: Any) -> None:
    _check(name, data.draw(_message(msgs.message_type(name))), store)


@pytest.mark.parametrize('name', TYPES)
def test_defaults_are_those_of_rclpy(name: str, store: Any) -> None:
    """A message with no field given is rclpy's default message, byte for byte."""
    msgtype = msgs.message_type(name)
    _check(name, {}, store)
    decoded = msgs.decode(name, rclpy_serialization.serialize_message(
        _rclpy_class(name)()))
    _same(decoded, msgtype, _filled(msgtype, {}))


def test_quaternion_default_from_its_msg_file() -> None:
    quaternion = msgs.message_type('geometry_msgs/Quaternion')
    assert [(f.name, f.default) for f in quaternion.fields] == [
        ('x', 0.0), ('y', 0.0), ('z', 0.0), ('w', 1.0)]
    pose = msgs.decode('geometry_msgs/Pose', msgs.encode('geometry_msgs/Pose', {}))
    assert pose.orientation.w == 1.0 and pose.position.x == 0.0


def test_field_tables_follow_the_msg_files() -> None:
    scenario = msgs.message_type('Scenario')
    assert scenario.name == 'fcw_msgs/msg/Scenario'
    assert scenario.field_names[:3] == ('header', 'case_id', 'scenario')
    car = scenario.field('car')
    assert car.nested is not None and car.nested.name == 'fcw_msgs/msg/AgentTrack'
    assert car.nested.field('t').sequence and car.nested.field('t').type == 'float64'
    assert scenario.field('occluders').sequence
    for msgtype in msgs.fcw_message_types():   # rclpy's compiled types have the same fields
        assert list(_rclpy_class(msgtype.name).get_fields_and_field_types()) == \
            list(msgtype.field_names), msgtype.name


def test_parser_reads_arrays_bounds_defaults_and_constants() -> None:
    table = msgs.parse_msg(
        '# comment\nuint8 KIND_A=1\nstring NAME="a # b"\nfloat64[3] xyz [1.0, 2, 3]\n'
        'int32[<=4] few\nstring<=8 short "hi" # trailing\nbool flag true\n'
        'std_msgs/Header header\n', 'pkg_msgs/msg/Thing')
    assert table.constants == (('KIND_A', 'uint8', 1), ('NAME', 'string', 'a # b'))
    xyz, few, short, flag, header = table.fields
    assert (xyz.length, xyz.default) == (3, (1.0, 2.0, 3.0))
    assert (few.sequence, few.bound, few.default) == (True, 4, ())
    assert (short.type, short.bound, short.default) == ('string', 8, 'hi')
    assert flag.default is True and header.nested is not None
    codec = Codec(table)
    back = codec.decode(codec.encode({'few': [1, -2]}))
    assert back.xyz.tolist() == [1.0, 2.0, 3.0] and back.few.tolist() == [1, -2]
    assert back.short == 'hi' and back.flag is True
    with pytest.raises(msgs.MessageError, match=r'Thing: field few: .*at most 4'):
        codec.encode({'few': [1] * 5})
    with pytest.raises(msgs.MessageError, match=r'field xyz: .*not 3'):
        codec.encode({'xyz': [1.0]})


@pytest.mark.parametrize('text, what', [
    ('float64', 'expected "TYPE NAME'), ('float64 Bad', 'not a field name'),
    ('no/such/Type x', 'not a message type name'), ('nosuch_msgs/Thing x', 'no .msg'),
    ('bool flag maybe', 'not a bool'), ('float64[] xs 1.0', 'an array default'),
])
def test_parser_names_the_bad_line(text: str, what: str) -> None:
    with pytest.raises(msgs.SchemaError, match=what) as info:
        msgs.parse_msg(f'int32 ok\n{text}\n', 'pkg_msgs/msg/Bad', origin='Bad.msg')
    assert 'Bad.msg:2' in str(info.value) or 'no .msg' in str(info.value)


def test_unknown_and_bad_fields_are_named() -> None:
    with pytest.raises(msgs.MessageError, match=r'Warnings: .*fov: not a field'):
        msgs.encode('Warnings', {'fov': [1.0]})
    with pytest.raises(msgs.MessageError, match=r'Warnings: field case_id: '):
        msgs.encode('Warnings', {'case_id': 3})
    with pytest.raises(msgs.MessageError, match=r'Outcomes: field weight: .*None'):
        msgs.encode('Outcomes', {'weight': None})
    with pytest.raises(msgs.MessageError, match=r'Scenario: field index: '):
        msgs.encode('Scenario', {'index': -1})
    with pytest.raises(msgs.MessageError, match=r'Detections: field series\[1\]\.in_fov: '):
        msgs.encode('Detections', {'series': [{}, {'in_fov': [3, 500]}]})
    with pytest.raises(msgs.MessageError, match=r'StreamObjects: field objects\[0\]: .*bogus'):
        msgs.encode('StreamObjects', {'objects': [{'bogus': 1}]})


def test_truncated_and_garbled_bytes_name_type_and_field() -> None:
    series = {'fov_deg': 50.0, 'visibility': 'centre', 'in_range': [1, 0, 1],
              'in_fov': [1, 1, 1], 'occluded': [0, 0, 0], 'detected': [1, 0, 1]}
    raw = msgs.encode('Detections', {'case_id': 'c1', 't': [-0.02, -0.01, 0.0],
                                     'series': [series, series], 'grid_keys': ['a']})
    named = set()
    for cut in range(len(raw)):
        if cut < 4:
            with pytest.raises(msgs.MessageError, match='Detections: not a CDR'):
                msgs.decode('Detections', raw[:cut])
            continue
        with pytest.raises(msgs.MessageError, match=r'fcw_msgs/msg/Detections: field \S+: the '
                                                    r'message \(\d+ bytes\) is truncated') as info:
            msgs.decode('Detections', raw[:cut])
        named.add(info.value.field)
    every = {f'series[{i}].{name}' for i in (0, 1)
             for name in msgs.message_type('DetectionSeries').field_names}
    # each cut names the field it falls in (fields ending on a cut are read whole)
    assert named >= every - {'series[0].mount_y', 'series[1].mount_y'}
    assert {'header.stamp.sec', 'header.frame_id', 'case_id', 't', 'series',
            'grid_keys'} <= named
    garbled = bytearray(raw)
    garbled[4 + 20:4 + 22] = b'\xff\xfe'   # the case id's text (payload bytes 20, 21)
    with pytest.raises(msgs.MessageError, match=r'field case_id: .*utf-8'):
        msgs.decode('Detections', bytes(garbled))
    huge = bytearray(raw)
    huge[4 + 24:4 + 28] = (2**31).to_bytes(4, 'little')   # the count of t (payload byte 24)
    with pytest.raises(msgs.MessageError, match=r'field t: .*count'):
        msgs.decode('Detections', bytes(huge))


def test_float_arrays_are_views_of_the_bytes() -> None:
    t = np.linspace(-5.0, 0.0, 501)
    raw = msgs.encode('AgentTrack', {'t': t, 'x': t.tolist(), 'y': np.zeros(0)})
    back = msgs.decode('AgentTrack', raw)
    assert back.t.base is not None and not back.t.flags.writeable
    assert back.t.tobytes() == t.tobytes() and back.x.tobytes() == t.tobytes()
    assert back.y.shape == (0,) and back.speed.dtype == np.float64


@pytest.mark.parametrize('name', STANDARD)
def test_embedded_standard_types_match_the_share_directories(name: str) -> None:
    """The fallback definitions give the tables of the installed .msg files."""
    from fcw_ros.io.msgs import schema

    assert name in schema._EMBEDDED
    origin = schema._definition(name)[1]
    assert 'embedded' not in origin, 'this machine has the share directories'
    assert msgs.parse_msg(schema._EMBEDDED[name], name) == msgs.message_type(name)


def test_bool_arrays_are_zero_or_one_whatever_they_come_from() -> None:
    """bool[] from lists of ints, numpy booleans or flags is written as 0 / 1, and a
    non-zero byte other than 1 (another writer's) reads as True."""
    for issued in ([2, 0, 1], [np.True_, np.False_, np.True_], np.array([5, 0, 1]),
                   np.array([True, False, True])):
        raw = msgs.encode('Warnings', {'issued': issued})
        back = msgs.decode('Warnings', raw)
        assert back.issued.dtype == np.bool_ and back.issued.tolist() == [True, False, True]
        assert raw.count(b'\x01\x00\x01') == 1
    raw = bytearray(msgs.encode('Warnings', {'issued': [True, False, True]}))
    raw[raw.index(b'\x01\x00\x01')] = 7
    assert msgs.decode('Warnings', bytes(raw)).issued.tolist() == [True, False, True]


@pytest.mark.parametrize('name', TYPES)
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.data_too_large])
@given(data=st.data())
def test_garbled_bytes_decode_or_name_type_and_field(name: str, data: st.DataObject) -> None:
    """Any damage to a message (bytes overwritten, cut, inserted) decodes to some fields or
    raises a MessageError naming the type and the field, never another exception."""
    raw = bytearray(msgs.encode(name, data.draw(_message(msgs.message_type(name)))))
    for _ in range(data.draw(st.integers(1, 4))):
        what = data.draw(st.sampled_from(['overwrite', 'cut', 'insert']))
        at = data.draw(st.integers(4, max(4, len(raw) - 1)))
        if what == 'overwrite' and at < len(raw):
            raw[at:at + 4] = data.draw(st.binary(min_size=1, max_size=4))
        elif what == 'cut':
            del raw[at:at + data.draw(st.integers(1, 16))]
        else:
            raw[at:at] = data.draw(st.binary(min_size=1, max_size=8))
    try:
        msgs.decode(name, bytes(raw))
    except msgs.MessageError as exc:
        assert str(exc).startswith(f'{name}: ')
        assert exc.field or 'not a CDR' in exc.reason


def test_the_tables_come_from_the_msg_files_of_the_source_tree() -> None:
    """The installed fcw_msgs (whose share directory the tables are read from, so that they
    match rclpy's type support) is built from msg_defs/msg as it is: else `make msgs`."""
    source = Path(__file__).resolve().parents[2] / 'msg_defs' / 'msg'
    installed = msgs.msg_definition_dir()
    names = sorted(p.name for p in source.glob('*.msg'))
    assert names == sorted(p.name for p in installed.glob('*.msg')), 'run make msgs'
    for name in names:
        assert (installed / name).read_text(encoding='utf-8') == \
            (source / name).read_text(encoding='utf-8'), f'{name} changed: run make msgs'



def test_string_columns_seen_before_read_and_write_as_the_first_time(store: Any) -> None:
    """A string[] column is kept once written or read (the tables repeat theirs from message
    to message): a column again, one that begins like it, a longer and a shorter one, each
    gives the bytes of rosbags and reads back as written (also big-endian); the lists of
    two messages are not shared."""
    columns = [['', 'not_detected', ''], ['', 'not_detected', ''], ['', 'not_detected', 'x'],
               ['', 'not_detected'], ['', 'not_detected', '', ''], ['\u00e9', '', 'a\u00e9'],
               ['', 'not_detected', '']]
    decoded = []
    for reason in columns:
        n = len(reason)
        fields = {'case_id': 'C-1', 'fov_deg': [1.0] * n, 'trigger_ttc_s': [2.0] * n,
                  'issued': [True] * n, 'warning_time': [-1.0] * n, 'delay': [0.0] * n,
                  'reason': reason, 'system': ['fcw'] * n}
        _check('fcw_msgs/msg/Warnings', fields, store)   # rosbags' bytes, read back
        decoded.append(msgs.decode('Warnings', msgs.encode('Warnings', fields)))
        assert decoded[-1].reason == reason
    decoded[0].reason.append('changed')   # a message's list is its own
    assert decoded[1].reason == columns[1] and decoded[-1].reason == columns[-1]
