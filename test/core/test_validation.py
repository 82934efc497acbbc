# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""One test per validation rule of SPEC.md section 1: the error names the case and the field."""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path
from typing import Any

import pytest

from fcw_ros.core.case import case_from_dict, CYCLIST_LENGTH, CYCLIST_WIDTH
from fcw_ros.core.errors import CaseError, FormatError
from fcw_ros.io.cases import error_record, load_cases

CASE_ID = 'VAL-0001'
SOURCE = 'cases.jsonl:7'


def _track(x0: float, speed: float, n: int = 101) -> dict[str, list[float]]:
    t = [(k - (n - 1)) * 0.01 for k in range(n)]
    return {'t': t, 'x': [x0 + speed * ti for ti in t], 'y': [0.0] * n, 'yaw': [0.0] * n,
            'speed': [speed] * n}


def raw_case(case_id: str = CASE_ID) -> dict[str, Any]:
    """A valid longitudinal case: the car front touches the cyclist's back at t = 0."""
    return {
        'format': 'fcw-case/1', 'case_id': case_id, 'scenario': 'L', 'weight': 1.0,
        'original_brake_time': None,
        'car': {'length': 4.4, 'width': 1.8, 'track': _track(-3.15, 10.0)},
        'cyclist': {'length': 1.9, 'width': 0.5, 'track': _track(0.0, 4.0)},
        'occluders': [{'id': 'parked-1', 'kind': 'parked_car',
                       'polygon': [[-20.0, 2.0], [-15.5, 2.0], [-15.5, 3.8], [-20.0, 3.8]]}],
    }


def _set(raw: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    out = copy.deepcopy(raw)
    *parents, last = path.split('.')
    node: Any = out
    for key in parents:
        node = node[int(key)] if isinstance(node, list) else node[key]
    if value is _DELETE:
        del node[last]
    elif isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return out


_DELETE = object()


def _rejects(raw: dict[str, Any], field: str, match: str, *, case_id: str = CASE_ID
             ) -> CaseError:
    with pytest.raises(CaseError, match=match) as info:
        case_from_dict(raw, source=SOURCE)
    error = info.value
    assert error.field == field
    assert error.case_id == case_id
    assert error.source == SOURCE
    text = str(error)
    assert repr(error.case_id) in text and repr(field) in text and SOURCE in text
    return error


def test_valid_case_is_accepted() -> None:
    case = case_from_dict(raw_case())
    assert case.case_id == CASE_ID
    assert case.n_samples == 101
    assert case.t[-1] == 0.0


@pytest.mark.parametrize('agent', ['car', 'cyclist'])
@pytest.mark.parametrize('key', ['x', 'y', 'yaw', 'speed'])
def test_arrays_differ_in_length(agent: str, key: str) -> None:
    raw = raw_case()
    values = raw[agent]['track'][key]
    raw = _set(raw, f'{agent}.track.{key}', values[:-1])
    _rejects(raw, f'{agent}.track.{key}', r'length 100 differs from t \(101\)')


@pytest.mark.parametrize('agent,key', [('car', 'x'), ('cyclist', 'y'), ('car', 'yaw'),
                                       ('cyclist', 'speed'), ('car', 't')])
def test_nan_in_track(agent: str, key: str) -> None:
    raw = raw_case()
    raw[agent]['track'][key][40] = math.nan
    error = _rejects(raw, f'{agent}.track.{key}', 'NaN or inf')
    assert 'index 40' in error.reason


@pytest.mark.parametrize('value', [math.inf, -math.inf])
def test_inf_in_track(value: float) -> None:
    raw = raw_case()
    raw['car']['track']['speed'][3] = value
    _rejects(raw, 'car.track.speed', 'NaN or inf')


@pytest.mark.parametrize('agent', ['car', 'cyclist'])
def test_t_not_strictly_increasing_repeated(agent: str) -> None:
    raw = raw_case()
    t = raw[agent]['track']['t']
    t[50] = t[49]
    error = _rejects(raw, f'{agent}.track.t', 'not strictly increasing')
    assert 'index 50' in error.reason


def test_t_decreasing() -> None:
    raw = raw_case()
    raw['cyclist']['track']['t'].reverse()
    _rejects(raw, 'cyclist.track.t', 'not strictly increasing')


@pytest.mark.parametrize('path,value', [('car.length', 0.0), ('car.length', -4.4),
                                        ('car.width', 0), ('cyclist.length', -1.0),
                                        ('cyclist.width', 0.0)])
def test_dimension_not_positive(path: str, value: float) -> None:
    _rejects(_set(raw_case(), path, value), path, 'must be > 0')


@pytest.mark.parametrize('path,value', [('car.length', 'long'), ('cyclist.width', True),
                                        ('car.width', math.nan), ('car.length', [4.4])])
def test_dimension_not_a_finite_number(path: str, value: Any) -> None:
    _rejects(_set(raw_case(), path, value), path, 'number|finite')


@pytest.mark.parametrize('agent', ['car', 'cyclist'])
def test_negative_speed(agent: str) -> None:
    raw = raw_case()
    raw[agent]['track']['speed'][10] = -0.1
    error = _rejects(raw, f'{agent}.track.speed', 'negative speed')
    assert 'index 10' in error.reason


def test_zero_speed_is_allowed() -> None:
    raw = raw_case()
    raw['cyclist']['track']['speed'] = [0.0] * 101
    assert case_from_dict(raw).cyclist.track.speed.max() == 0.0


@pytest.mark.parametrize('agent', ['car', 'cyclist'])
def test_track_not_reaching_zero(agent: str) -> None:
    raw = raw_case()
    track = raw[agent]['track']
    for key in track:
        track[key] = track[key][:-20]          # ends at t = -0.2 s
    error = _rejects(raw, f'{agent}.track.t', 'does not reach t = 0')
    assert '-0.2' in error.reason


def test_track_without_pre_crash_samples() -> None:
    raw = raw_case()
    raw['car']['track'] = {'t': [0.0, 0.5], 'x': [0.0, 1.0], 'y': [0.0, 0.0],
                           'yaw': [0.0, 0.0], 'speed': [2.0, 2.0]}
    _rejects(raw, 'car.track.t', 'no pre-crash samples')


@pytest.mark.parametrize('points', [[], [[0.0, 0.0]], [[0.0, 0.0], [1.0, 0.0]],
                                    [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]]])
def test_polygon_fewer_than_three_points(points: list[list[float]]) -> None:
    raw = _set(raw_case(), 'occluders.0.polygon', points)
    _rejects(raw, 'occluders[0].polygon', 'needs at least 3 points|list of')


def test_polygon_self_intersecting() -> None:
    bow_tie = [[0.0, 0.0], [2.0, 2.0], [2.0, 0.0], [0.0, 2.0]]
    raw = _set(raw_case(), 'occluders.0.polygon', bow_tie)
    error = _rejects(raw, 'occluders[0].polygon', 'not a valid polygon')
    assert 'Self-intersection' in error.reason


def test_polygon_degenerate_collinear() -> None:
    raw = _set(raw_case(), 'occluders.0.polygon', [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    _rejects(raw, 'occluders[0].polygon', 'not a valid polygon')


def test_second_occluder_is_named_by_index() -> None:
    raw = raw_case()
    raw['occluders'].append({'id': 'wall', 'kind': 'building', 'polygon': [[0, 0], [1, 1]]})
    _rejects(raw, 'occluders[1].polygon', 'at least 3 points')


@pytest.mark.parametrize('polygon', ['square', None, [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0],
                                                      [1.0, 1.0, 1.0]],
                                     [[0.0, 0.0], [1.0, math.nan], [1.0, 1.0]]])
def test_polygon_not_points(polygon: Any) -> None:
    raw = _set(raw_case(), 'occluders.0.polygon', polygon)
    _rejects(raw, 'occluders[0].polygon', 'points|NaN')


@pytest.mark.parametrize('scenario', ['XX', 'cn', 'ALL', 3, ''])
def test_unknown_scenario(scenario: Any) -> None:
    _rejects(_set(raw_case(), 'scenario', scenario), 'scenario', 'unknown scenario')


@pytest.mark.parametrize('scenario', [None, 'UNKNOWN', 'OTHER', 'CN', 'CF', 'L', 'TL', 'TR'])
def test_known_scenarios(scenario: str | None) -> None:
    assert case_from_dict(_set(raw_case(), 'scenario', scenario)).scenario == (
        scenario or 'UNKNOWN')


@pytest.mark.parametrize('path,field', [
    ('car', 'car'), ('cyclist', 'cyclist'), ('car.length', 'car.length'),
    ('car.width', 'car.width'), ('car.track', 'car.track'), ('cyclist.track', 'cyclist.track'),
    ('car.track.t', 'car.track.t'), ('car.track.yaw', 'car.track.yaw'),
    ('cyclist.track.speed', 'cyclist.track.speed'), ('cyclist.track.x', 'cyclist.track.x'),
])
def test_missing_field(path: str, field: str) -> None:
    _rejects(_set(raw_case(), path, _DELETE), field, 'missing|expected an object')


@pytest.mark.parametrize('value', [_DELETE, None, 17, ''])
def test_missing_or_bad_case_id(value: Any) -> None:
    raw = _set(raw_case(), 'case_id', value)
    _rejects(raw, 'case_id', 'missing or not a non-empty string', case_id='?')


def test_missing_cyclist_size_takes_the_default() -> None:
    raw = _set(_set(raw_case(), 'cyclist.length', _DELETE), 'cyclist.width', _DELETE)
    case = case_from_dict(raw)
    assert (case.cyclist.length, case.cyclist.width) == (CYCLIST_LENGTH, CYCLIST_WIDTH)


def test_missing_optional_fields_take_defaults() -> None:
    raw = raw_case()
    for key in ('format', 'scenario', 'weight', 'original_brake_time', 'occluders'):
        del raw[key]
    case = case_from_dict(raw)
    assert (case.scenario, case.weight, case.original_brake_time, case.occluders) == (
        'UNKNOWN', 1.0, None, ())


@pytest.mark.parametrize('weight,match', [
    (0.0, 'must be > 0'), (-1.0, 'must be > 0'), ('1.0', 'expected a number'),
    (True, 'expected a number'), (math.nan, 'finite'), (math.inf, 'finite'),
    (None, 'expected a number'),
])
def test_bad_weight(weight: Any, match: str) -> None:
    _rejects(_set(raw_case(), 'weight', weight), 'weight', match)


@pytest.mark.parametrize('path,field', [('weight', 'weight'), ('car.length', 'car.length'),
                                        ('original_brake_time', 'original_brake_time')])
def test_integer_beyond_float_range(path: str, field: str) -> None:
    _rejects(_set(raw_case(), path, 10 ** 400), field, 'finite')


def test_integer_beyond_float_range_in_arrays() -> None:
    raw = raw_case()
    raw['car']['track']['x'][3] = 10 ** 400
    _rejects(raw, 'car.track.x', 'array of numbers')
    raw = _set(raw_case(), 'occluders.0.polygon', [[0, 0], [10 ** 400, 0], [1, 1]])
    _rejects(raw, 'occluders[0].polygon', 'points')


def test_bad_original_brake_time() -> None:
    _rejects(_set(raw_case(), 'original_brake_time', 'early'), 'original_brake_time',
             'expected a number')


def test_wrong_format_tag() -> None:
    _rejects(_set(raw_case(), 'format', 'fcw-case/2'), 'format', 'fcw-case/1')


def test_non_numeric_track_values() -> None:
    raw = raw_case()
    raw['car']['track']['x'][5] = 'a'
    _rejects(raw, 'car.track.x', 'array of numbers')


def test_track_not_an_array() -> None:
    _rejects(_set(raw_case(), 'cyclist.track.yaw', 0.0), 'cyclist.track.yaw', 'expected an array')


def test_not_an_object() -> None:
    with pytest.raises(CaseError, match='expected a JSON object') as info:
        case_from_dict([1, 2, 3], source=SOURCE)
    assert (info.value.case_id, info.value.field) == ('?', '(case)')


def test_file_with_good_and_bad_lines(tmp_path: Path) -> None:
    bad_speed = raw_case('BAD-SPEED')
    bad_speed['car']['track']['speed'][0] = -1.0
    bad_polygon = _set(raw_case('BAD-POLY'), 'occluders.0.polygon',
                       [[0, 0], [2, 2], [2, 0], [0, 2]])
    lines = [
        json.dumps(raw_case('GOOD-1')),                         # 1
        json.dumps(bad_speed),                                   # 2
        '',                                                      # 3 (blank, skipped)
        json.dumps(raw_case('GOOD-2'))[:-40],                    # 4 cut: invalid JSON
        json.dumps(bad_polygon),                                 # 5
        json.dumps(_set(raw_case('BAD-SCEN'), 'scenario', 'Q')),  # 6
        json.dumps(raw_case('GOOD-3')),                          # 7
        json.dumps(raw_case('GOOD-1')),                          # 8 duplicate id
        '"just a string"',                                       # 9
    ]
    path = tmp_path / 'mixed.jsonl'
    path.write_text('\n'.join(lines) + '\n')
    result = load_cases(path)
    assert [c.case_id for c in result.cases] == ['GOOD-1', 'GOOD-3']
    records = [error_record(e) for e in result.errors]
    assert [(r.line, r.case_id, r.field) for r in records] == [
        (2, 'BAD-SPEED', 'car.track.speed'),
        (4, 'GOOD-2', ''),
        (5, 'BAD-POLY', 'occluders[0].polygon'),
        (6, 'BAD-SCEN', 'scenario'),
        (8, 'GOOD-1', 'case_id'),
        (9, '?', '(case)'),
    ]
    assert all(r.source == f'{path}:{r.line}' for r in records)
    assert isinstance(result.errors[1], FormatError)
    assert 'invalid JSON' in str(result.errors[1])
    assert 'first on line 1' in records[4].reason
    assert not result.ok
