# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The CDR encoders and decoders of the nodes against rclpy's and rosbags' serialisation."""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
import types
from typing import Any

import numpy as np
import pytest

pytest.importorskip('rclpy')
from builtin_interfaces.msg import Time
from rclpy.serialization import deserialize_message, serialize_message

from fcw_msgs import msg as fm
from fcw_ros.core.case import Case, Occluder
from fcw_ros.core.evaluate import evaluate_case_by_stages, OutcomeRecord
from fcw_ros.io import messages as conv
from fcw_ros.io.bag import fcw_typestore
import msg_builders as builders
from nodes_helpers import braking_case, occluded_case, small_cases, SMALL_GRID
from paper_stages import paper_stages

STAMP = (1_797_000_123, 456_789_012)
TIME = Time(sec=STAMP[0], nanosec=STAMP[1])


def _cases() -> list[Case]:
    base = small_cases(3)[0]
    unicode = Case('ünï-çødé-1', base.scenario, 2.5, base.car, base.cyclist,
                   (Occluder('wall-ä', 'building', np.array([[0.0, 0.0], [1.0, 0.0],
                                                             [0.5, 1.0]])),),
                   None, {})
    return [*small_cases(3), occluded_case(), braking_case(), unicode]


def _parts(case: Case) -> dict[str, Any]:
    series, warnings, commands = paper_stages(case, SMALL_GRID)
    return {'series': series, 'warnings': warnings, 'commands': commands,
            'records': evaluate_case_by_stages(case, SMALL_GRID)}


# (message type, rclpy message from the conversion functions, our encoder) per message
BUILDERS: dict[str, tuple[Any, Callable[..., Any], Callable[..., bytes]]] = {
    'Scenario': (
        fm.Scenario,
        lambda c, p: builders.case_to_scenario(c, index=4, count=9, source='src ü', stamp=TIME,
                                           frame_id='world'),
        lambda c, p: conv.encode_scenario(c, index=4, count=9, source='src ü', stamp=STAMP,
                                         frame_id='world')),
    'Detections': (
        fm.Detections,
        lambda c, p: builders.detections_to_msg(c.case_id, c.t, p['series'], range_m=40.0,
                                            mount_x=1.5, mount_y=-0.25, visibility='any_point',
                                            stamp=TIME),
        lambda c, p: conv.encode_detections(c.case_id, c.t, p['series'], range_m=40.0,
                                           mount_x=1.5, mount_y=-0.25, visibility='any_point',
                                           stamp=STAMP)),
    'Warnings': (
        fm.Warnings,
        lambda c, p: builders.warnings_to_msg(c.case_id, p['warnings'], stamp=TIME),
        lambda c, p: conv.encode_warnings(c.case_id, p['warnings'], stamp=STAMP)),
    'BrakeCommands': (
        fm.BrakeCommands,
        lambda c, p: builders.brake_commands_to_msg(c.case_id, p['commands'], stamp=TIME),
        lambda c, p: builders.encode_brake_commands(c.case_id, p['commands'], stamp=STAMP)),
    'Outcomes': (
        fm.Outcomes,
        lambda c, p: builders.outcomes_to_msg(c.case_id, c.scenario, c.weight, p['records'],
                                          stamp=TIME),
        lambda c, p: conv.encode_outcomes(c.case_id, c.scenario, c.weight, p['records'],
                                         stamp=STAMP)),
}


class _WithMu:
    """A case with a friction coefficient (the case field ``mu``), whatever Case holds."""

    def __init__(self, case: Case, mu: float):
        self._case = case
        self.mu = mu

    def __getattr__(self, name: str) -> Any:
        return getattr(self._case, name)


def _model_columns(n: int, keys: tuple[str, ...]) -> dict[str, Any]:
    """Non-default SPEC-models columns for ``n`` entries of grid axes ``keys``."""
    return {'grid_keys': keys,
            'grid_values': [tuple(f'{k[:3]}{i}-ü' for k in keys) for i in range(n)]}


def _model_records(records: list[OutcomeRecord]) -> list[Any]:
    return [types.SimpleNamespace(**{
        **dataclasses.asdict(r), 'probability': 0.125 * (i % 8 + 1),
        'brake_source': 'aeb' if i % 3 == 0 else ('' if r.brake_time_s is None else 'driver'),
        'reaction_model': 'lognormal:0.9,0.4', 'grid_values': (f'{i}', 'estimated')})
        for i, r in enumerate(records)]


def _warning_columns(p: dict[str, Any]) -> dict[str, Any]:
    n = len(p['warnings'])
    return {'reason': ['' if w.warning_time_s is not None else 'no_threat_predicted'
                       for _, w in p['warnings']],
            'system': ['fcw+aeb'] * n, 'aeb_brake_time': [None if i % 2 else -0.5 - 0.01 * i
                                                          for i in range(n)],
            **_model_columns(n, ('sensor.range_m', 'fcw.ttc'))}


def _command_columns(p: dict[str, Any]) -> dict[str, Any]:
    n = len(p['commands'])
    return {'warning_time': [None if i % 4 == 0 else -1.0 - 0.01 * i for i in range(n)],
            'probability': [1.0 / (i + 1) for i in range(n)],
            'brake_source': ['aeb' if c.brake_time_s is not None else '' for _, _, c in
                             p['commands']],
            'reaction_model': ['normal:1.0,0.2'] * n,
            'jerk': [None if i % 2 else 15.0 for i in range(n)],
            'initial_deceleration': [0.5 * (i % 3) for i in range(n)],
            **_model_columns(n, ('sensor.range_m', 'fcw.ttc', 'driver.assist'))}


# the same with every SPEC-models field away from its default
BUILDERS.update({
    'Scenario+models': (
        fm.Scenario,
        lambda c, p: builders.case_to_scenario(
            _WithMu(dataclasses.replace(c, vru_type='pedestrian', kind='conflict'), 0.45),
            stamp=TIME),
        lambda c, p: conv.encode_scenario(
            _WithMu(dataclasses.replace(c, vru_type='pedestrian', kind='conflict'), 0.45),
            stamp=STAMP)),
    'Detections+models': (
        fm.Detections,
        lambda c, p: builders.detections_to_msg(
            c.case_id, c.t, p['series'], range_m=40.0, mount_x=1.5, mount_y=-0.25,
            visibility='fraction:0.5', confirm_frames=3, latency_s=0.1, stamp=TIME,
            **_model_columns(len(p['series']), ('sensor.range_m',))),
        lambda c, p: conv.encode_detections(
            c.case_id, c.t, p['series'], range_m=40.0, mount_x=1.5, mount_y=-0.25,
            visibility='fraction:0.5', confirm_frames=3, latency_s=0.1, stamp=STAMP,
            **_model_columns(len(p['series']), ('sensor.range_m',)))),
    'Warnings+models': (
        fm.Warnings,
        lambda c, p: builders.warnings_to_msg(c.case_id, p['warnings'], stamp=TIME,
                                          **_warning_columns(p)),
        lambda c, p: conv.encode_warnings(c.case_id, p['warnings'], stamp=STAMP,
                                         **_warning_columns(p))),
    'BrakeCommands+models': (
        fm.BrakeCommands,
        lambda c, p: builders.brake_commands_to_msg(c.case_id, p['commands'], stamp=TIME,
                                                **_command_columns(p)),
        lambda c, p: builders.encode_brake_commands(c.case_id, p['commands'], stamp=STAMP,
                                               **_command_columns(p))),
    'Outcomes+models': (
        fm.Outcomes,
        lambda c, p: builders.outcomes_to_msg(c.case_id, c.scenario, c.weight,
                                          _model_records(p['records']),
                                          grid_keys=('brake.jerk_mps3', 'fcw.ttc'), stamp=TIME),
        lambda c, p: conv.encode_outcomes(c.case_id, c.scenario, c.weight,
                                         _model_records(p['records']),
                                         grid_keys=('brake.jerk_mps3', 'fcw.ttc'),
                                         stamp=STAMP)),
})
_DECODERS = {'Scenario': conv.decode_scenario, 'Detections': conv.decode_detections,
            'Warnings': conv.decode_warnings, 'BrakeCommands': conv.decode_brake_commands,
            'Outcomes': conv.decode_outcomes}
DECODERS = {name: _DECODERS[name.split('+')[0]] for name in BUILDERS}
CASES = _cases()


def _same_fields(ours: Any, ref: Any, path: str = '') -> None:
    """Every field of the rclpy message ``ref`` equals the attribute of ``ours``."""
    for name in ref.get_fields_and_field_types():
        mine, theirs = getattr(ours, name), getattr(ref, name)
        where = f'{path}.{name}'
        if hasattr(theirs, 'get_fields_and_field_types'):
            _same_fields(mine, theirs, where)
        elif isinstance(theirs, list) and theirs and hasattr(theirs[0],
                                                             'get_fields_and_field_types'):
            assert len(mine) == len(theirs), where
            for i, (a, b) in enumerate(zip(mine, theirs, strict=True)):
                _same_fields(a, b, f'{where}[{i}]')
        elif isinstance(theirs, (str, bool, int, float)):
            assert mine == theirs and type(mine) is type(theirs), where
        else:
            assert list(np.asarray(mine).tolist()) == list(np.asarray(theirs).tolist()), where
            assert len(mine) == len(theirs), where


@pytest.mark.parametrize('name', list(BUILDERS))
@pytest.mark.parametrize('case', CASES, ids=lambda c: c.case_id)
def test_encoder_gives_the_message_rclpy_builds(name: str, case: Case) -> None:
    msg_type, build, encode = BUILDERS[name]
    parts = _parts(case)
    raw = encode(case, parts)
    assert raw[:4] == b'\x00\x01\x00\x00'
    assert deserialize_message(raw, msg_type) == build(case, parts)


@pytest.mark.parametrize('name', list(BUILDERS))
@pytest.mark.parametrize('case', CASES, ids=lambda c: c.case_id)
def test_decoder_reads_what_rclpy_writes(name: str, case: Case) -> None:
    """rclpy's bytes (its padding is not zeroed) decode to the same fields."""
    _, build, _ = BUILDERS[name]
    ref = build(case, _parts(case))
    _same_fields(DECODERS[name](serialize_message(ref)), ref)


@pytest.mark.parametrize('name', list(BUILDERS))
def test_big_endian_and_rosbags_bytes(name: str) -> None:
    case = CASES[3]
    _, build, encode = BUILDERS[name]
    parts = _parts(case)
    ref = build(case, parts)
    store = fcw_typestore()
    typename = f'fcw_msgs/msg/{name.split("+", maxsplit=1)[0]}'
    ours = encode(case, parts)
    as_rosbags = store.deserialize_cdr(ours, typename)       # a third reader agrees
    big = bytes(store.serialize_cdr(as_rosbags, typename, little_endian=False))
    assert big[:2] == b'\x00\x00'
    _same_fields(DECODERS[name](big), ref)
    _same_fields(DECODERS[name](bytes(store.serialize_cdr(as_rosbags, typename))), ref)


def test_empty_arrays_strings_and_tables() -> None:
    """Empty sequences are not aligned; empty strings are their NUL: as rclpy does it."""
    for msg in (fm.Warnings(), fm.BrakeCommands(), fm.Outcomes(), fm.Detections(),
                fm.Scenario(occluders=[fm.Occluder()])):
        name = type(msg).__name__
        _same_fields(DECODERS[name](serialize_message(msg)), msg)
    raw = conv.encode_outcomes('X', 'CN', 1.0, [], valid=False, error='bad case')
    back = deserialize_message(raw, fm.Outcomes)
    assert (back.case_id, back.valid, back.error, len(back.outcome)) == ('X', False,
                                                                          'bad case', 0)


@pytest.mark.parametrize('name', list(BUILDERS))
def test_truncated_bytes_are_a_value_error(name: str) -> None:
    case = CASES[0]
    raw = BUILDERS[name][2](case, _parts(case))
    for cut in (0, 3, 11, len(raw) // 2, len(raw) - 1):
        with pytest.raises(ValueError):
            DECODERS[name](raw[:cut])


def test_outcome_records_survive_the_round_trip() -> None:
    case = CASES[4]
    records = evaluate_case_by_stages(case, SMALL_GRID)
    assert {r.reason for r in records} - {''}, 'want some no-effect reasons in the sample'
    back = conv.outcomes_from_msg(conv.decode_outcomes(
        conv.encode_outcomes(case.case_id, case.scenario, case.weight, records)))
    assert back == records and all(isinstance(r, OutcomeRecord) for r in back)


def test_model_fields_survive_the_round_trip() -> None:
    """The SPEC-models columns read back: grid rows per entry, the scenario's case fields."""
    case = CASES[4]
    parts = _parts(case)
    commands = conv.decode_brake_commands(builders.encode_brake_commands(
        case.case_id, parts['commands'], **_command_columns(parts)))
    expected = _command_columns(parts)
    assert conv.grid_rows(commands) == expected['grid_values']
    assert list(commands.probability) == expected['probability']
    assert [None if not has else t for has, t in zip(commands.has_warning_time,
                                                     commands.warning_time, strict=True)] == \
        expected['warning_time']
    scenario = conv.encode_scenario(_WithMu(dataclasses.replace(case, vru_type='ptw'), 0.3))
    decoded = conv.decode_scenario(scenario)
    assert (decoded.vru_type, decoded.kind, decoded.has_mu, decoded.mu) == \
        ('ptw', 'crash', True, 0.3)
    assert conv.scenario_to_case(decoded).vru_type == 'ptw'
    with pytest.raises(ValueError, match='grid_values'):
        conv.encode_warnings(case.case_id, parts['warnings'], grid_keys=('a', 'b'),
                            grid_values=[('x',)] * len(parts['warnings']))
