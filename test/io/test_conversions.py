# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Core objects <-> fcw_msgs messages: exact both ways, malformed input named."""

from __future__ import annotations

import array
import math
import struct

import numpy as np
import pytest

pytest.importorskip('rclpy')
from rclpy.serialization import deserialize_message, serialize_message

from fcw_msgs import msg as fm
from fcw_ros.core.errors import CaseError
from fcw_ros.core.evaluate import evaluate_case
from fcw_ros.core.sensor import detect_many
from fcw_ros.io import messages as conv
import msg_builders as builders
from nodes_helpers import occluded_case, small_cases, SMALL_GRID, with_occluder
from paper_stages import paper_stages


def _same_case(a, b) -> None:
    assert (a.case_id, a.scenario, a.weight, a.original_brake_time) == \
        (b.case_id, b.scenario, b.weight, b.original_brake_time)
    for agent_a, agent_b in ((a.car, b.car), (a.cyclist, b.cyclist)):
        assert (agent_a.length, agent_a.width) == (agent_b.length, agent_b.width)
        for name in ('t', 'x', 'y', 'yaw', 'speed'):
            np.testing.assert_array_equal(getattr(agent_a.track, name),
                                          getattr(agent_b.track, name))
    assert [(o.id, o.kind) for o in a.occluders] == [(o.id, o.kind) for o in b.occluders]
    for oa, ob in zip(a.occluders, b.occluders, strict=True):
        np.testing.assert_array_equal(oa.polygon, ob.polygon)


def test_case_survives_scenario_and_cdr_exactly() -> None:
    case = with_occluder(occluded_case())
    msg = builders.case_to_scenario(case, index=4, count=9, source='unit', frame_id='world')
    assert isinstance(msg.car.x, array.array)
    back = deserialize_message(serialize_message(msg), fm.Scenario)
    assert (back.index, back.count, back.source, back.header.frame_id) == (4, 9, 'unit', 'world')
    assert back.has_original_brake == (case.original_brake_time is not None)
    _same_case(conv.scenario_to_case(back), case)
    # the records of the decoded case are those of the original, bit for bit
    assert evaluate_case(conv.scenario_to_case(back), SMALL_GRID) == \
        evaluate_case(case, SMALL_GRID)


def test_no_original_brake_and_unknown_scenario() -> None:
    case = small_cases()[0]
    msg = builders.case_to_scenario(case)
    msg.has_original_brake = False
    msg.original_brake_time = -0.5
    msg.scenario = ''
    decoded = conv.scenario_to_case(msg)
    assert decoded.original_brake_time is None
    assert decoded.scenario == 'UNKNOWN'


def _malformed(kind: str) -> fm.Scenario:
    msg = builders.case_to_scenario(small_cases()[1])
    if kind == 'length':
        msg.car.x = msg.car.x[:-3]
    elif kind == 'nan':
        values = msg.cyclist.speed
        values[7] = math.nan
        msg.cyclist.speed = values
    elif kind == 'empty':
        for name in ('t', 'x', 'y', 'yaw', 'speed'):
            setattr(msg.car, name, array.array('d'))
    elif kind == 'occluder':
        msg.occluders = [fm.Occluder(id='o', kind='building', x=[0.0, 1.0, 1.0], y=[0.0, 1.0])]
    return msg


@pytest.mark.parametrize(('kind', 'field'), [
    ('length', 'car.track.x'), ('nan', 'cyclist.track.speed'), ('empty', 'car.track.t'),
    ('occluder', 'occluders[0].y')])
def test_malformed_scenario_names_case_and_field(kind: str, field: str) -> None:
    msg = _malformed(kind)
    with pytest.raises(CaseError) as info:
        conv.scenario_to_case(msg, source='/fcw/scenario')
    assert info.value.case_id == msg.case_id
    assert info.value.field == field
    assert msg.case_id in str(info.value) and field in str(info.value)


def test_decoder_memoises_by_content_and_keeps_errors() -> None:
    decoder = conv.ScenarioDecoder(capacity=2)
    good = serialize_message(builders.case_to_scenario(small_cases()[2]))
    first = decoder.decode(bytes(bytearray(good)))
    again = decoder.decode(bytes(bytearray(good)))
    assert again is first and (decoder.hits, decoder.misses) == (1, 1)
    assert first.case is not None and first.error is None
    bad = decoder.decode(serialize_message(_malformed('length')))
    assert bad.case is None and bad.error is not None and bad.error.field == 'car.track.x'
    decoder.decode(serialize_message(builders.case_to_scenario(small_cases()[3])))
    # capacity 2: the first entry was evicted
    assert decoder.decode(good) is not first


def test_decoder_tells_apart_scenarios_that_begin_alike() -> None:
    """Same header, id and length, other numbers further on: two entries, never confused."""
    decoder = conv.ScenarioDecoder(capacity=4)
    case = small_cases()[1]
    raw_a = serialize_message(builders.case_to_scenario(case))
    last_x = struct.pack('<d', case.cyclist.track.x[-1])
    where = raw_a.rfind(last_x)    # the cyclist's last x, far beyond the key bytes
    assert where > decoder.KEY_BYTES
    raw_b = raw_a[:where] + struct.pack('<d', case.cyclist.track.x[-1] + 0.25) + \
        raw_a[where + 8:]
    decoded_a, decoded_b = decoder.decode(raw_a), decoder.decode(raw_b)
    assert decoded_a is not decoded_b and (decoder.hits, decoder.misses) == (0, 2)
    assert np.array_equal(decoded_a.case.cyclist.track.x, case.cyclist.track.x)
    assert decoded_b.case.cyclist.track.x[-1] == case.cyclist.track.x[-1] + 0.25
    assert np.array_equal(decoded_b.case.cyclist.track.x[:-1], case.cyclist.track.x[:-1])
    assert decoder.decode(bytes(bytearray(raw_b))) is decoded_b
    assert decoder.decode(raw_a) is decoded_a and decoder.hits == 2


@pytest.mark.parametrize('frame_id', ['', 'm', 'ma', 'map', 'mapx', 'a_longer_frame'])
def test_peek_case_id_matches_full_decoding(frame_id: str) -> None:
    for msg in (fm.Scenario(case_id='CN-0001'), fm.Detections(case_id='x'),
                fm.Warnings(case_id='ünïcode-7'), fm.BrakeCommands(case_id='TR-12'),
                fm.Outcomes(case_id='L-3', scenario='L', weight=2.0)):
        msg.header.frame_id = frame_id
        raw = serialize_message(msg)
        assert conv.peek_case_id(raw) == deserialize_message(raw, type(msg)).case_id
    with pytest.raises(ValueError):
        conv.peek_case_id(b'\x00\x01\x00\x00')


def test_detections_round_trip_and_fcw_view() -> None:
    case = with_occluder(occluded_case())
    series = detect_many(case, (30.0, 70.0), range_m=40.0, mount_x=1.5, mount_y=-0.2,
                         visibility='any_point')
    msg = builders.detections_to_msg(case.case_id, case.t, series, range_m=40.0, mount_x=1.5,
                                 mount_y=-0.2, visibility='any_point')
    back = deserialize_message(serialize_message(msg), fm.Detections)
    assert [(s.range_m, s.mount_x, s.mount_y, s.visibility) for s in back.series] == \
        [(40.0, 1.5, -0.2, 'any_point')] * 2
    t, decoded = conv.detections_from_msg(back)
    np.testing.assert_array_equal(t, case.t)
    for want, got, ser in zip(series, decoded, back.series, strict=True):
        assert got.fov_deg == want.fov_deg
        for name in ('in_range', 'in_fov', 'occluded', 'detected'):
            assert getattr(got, name).dtype == np.bool_
            np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
        hits = np.flatnonzero(want.detected)
        assert ser.ever_detected == bool(hits.size)
        if hits.size:
            assert ser.first_detection_time == case.t[hits[0]]
    assert any(s.occluded.any() for s in series), 'the test case should be occluded sometimes'
    _, view = conv.detected_from_msg(back)
    for (fov, detected), want in zip(view, series, strict=True):
        assert fov == want.fov_deg
        np.testing.assert_array_equal(detected, want.detected)


def test_detection_series_of_wrong_length_is_refused() -> None:
    case = small_cases()[0]
    msg = builders.detections_to_msg(case.case_id, case.t, detect_many(case, (50.0,)),
                                     range_m=50.0, mount_x=0.0, mount_y=0.0,
                                     visibility='centre')
    msg.series[0].detected = msg.series[0].detected[:-1]
    with pytest.raises(CaseError, match=r'series\[0\]\.detected'):
        conv.detected_from_msg(msg)


def _stages(case):
    _, warnings, commands = paper_stages(case, SMALL_GRID)
    return warnings, commands


def test_warnings_and_brake_commands_round_trip() -> None:
    for case in small_cases():
        warnings, commands = _stages(case)
        wmsg = deserialize_message(serialize_message(
            builders.warnings_to_msg(case.case_id, warnings)), fm.Warnings)
        assert conv.warnings_from_msg(wmsg) == warnings
        cmsg = deserialize_message(serialize_message(
            builders.brake_commands_to_msg(case.case_id, commands)), fm.BrakeCommands)
        assert conv.brake_commands_from_msg(cmsg) == commands
        assert list(cmsg.applies) == [c.applies for _, _, c in commands]


def test_outcomes_round_trip() -> None:
    for case in small_cases():
        records = evaluate_case(case, SMALL_GRID)
        msg = builders.outcomes_to_msg(case.case_id, case.scenario, case.weight, records)
        back = deserialize_message(serialize_message(msg), fm.Outcomes)
        assert back.valid and back.error == ''
        assert conv.outcomes_from_msg(back) == records
    invalid = builders.outcomes_to_msg('bad', 'CN', 1.0, [], valid=False, error='why')
    assert conv.outcomes_from_msg(invalid) == [] and not invalid.valid


def test_tables_with_ragged_columns_are_refused() -> None:
    case = small_cases()[0]
    warnings, commands = _stages(case)
    wmsg = builders.warnings_to_msg(case.case_id, warnings)
    wmsg.delay = wmsg.delay[:-1]
    with pytest.raises(CaseError, match=r'warnings\.delay'):
        conv.warnings_from_msg(wmsg)
    cmsg = builders.brake_commands_to_msg(case.case_id, commands)
    cmsg.reason = cmsg.reason[:-2]
    with pytest.raises(CaseError, match=r'commands\.reason'):
        conv.brake_commands_from_msg(cmsg)


def test_outcomes_of_columns_are_those_of_records_byte_for_byte() -> None:
    """The evaluator hands its records as columns (core.columns.OutcomeColumns): the
    Outcomes message encoded from them is the one encoded from the same records one by one,
    also with grid values, AEB brakes and reaction bins (SPEC-models)."""
    from fcw_ros.core.columns import OutcomeColumns

    grid = SMALL_GRID.with_keys(axes=(('system', ('fcw', 'fcw+aeb')),
                                      ('driver.reaction', ('fixed', 'lognormal:0.92,0.28'))))
    seen = set()
    for case in small_cases():
        for g in (SMALL_GRID, grid):
            records = evaluate_case(case, g)
            keys = g.axis_keys
            columns = OutcomeColumns.from_records(records)
            assert isinstance(columns, OutcomeColumns) and not isinstance(records,
                                                                          OutcomeColumns)
            by_rows = conv.encode_outcomes(case.case_id, case.scenario, case.weight, records,
                                           grid_keys=keys, stamp=(3, 4))
            by_columns = conv.encode_outcomes(case.case_id, case.scenario, case.weight,
                                              columns, grid_keys=keys, stamp=(3, 4))
            assert by_columns == by_rows
            assert conv.outcomes_from_msg(conv.decode_outcomes(by_columns)) == records
            seen.update((r.brake_source, r.reaction_model, r.brake_time_s is None)
                        for r in records)
    assert {('aeb', 'fixed', False), ('driver', 'fixed', False), ('', 'fixed', True)} <= seen
    assert any(model != 'fixed' for _, model, _ in seen)


def test_remembered_scenario_is_the_decoded_one_without_validating_again() -> None:
    """ScenarioDecoder.remember (the sweep's case_player, for the nodes of its process):
    decoding those very bytes is then a hit that gives the fields and a case equal, field
    for field, to what decoding and validating them gives; other bytes are decoded as
    before, and bytes that are not the case's are refused."""
    import dataclasses

    from fcw_ros.data.population import generate_population

    cases = [with_occluder(occluded_case()), *small_cases(),
             *generate_population(40, seed=5)]
    cases.append(dataclasses.replace(cases[-1], mu=0.6, vru_type='pedestrian',
                                     meta={'kept': 'only here'}))
    for source in ('', 'unit.jsonl'):
        decoder = conv.ScenarioDecoder(capacity=len(cases))
        for index, case in enumerate(cases):
            raw = conv.encode_scenario(case, index=index, count=len(cases), source=source)
            kept = decoder.remember(raw, case)
            found = decoder.decode(bytes(bytearray(raw)))
            assert found is kept and found.error is None
            fresh = conv.ScenarioDecoder().decode(raw)   # decoded and validated
            _same_case(found.case, fresh.case)
            assert (found.case.meta, found.case.vru_type, found.case.kind, found.case.mu) == (
                fresh.case.meta, fresh.case.vru_type, fresh.case.kind, fresh.case.mu)
            assert vars(found.msg).keys() == vars(fresh.msg).keys()
            assert (found.msg.index, found.msg.count, found.msg.source) == (
                index, len(cases), source)
        assert (decoder.hits, decoder.misses) == (len(cases), 0)
    other = conv.encode_scenario(cases[1])
    with pytest.raises(ValueError, match='not that of case'):
        decoder.remember(other, cases[0])
    assert decoder.decode(serialize_message(_malformed('length'))).error is not None
