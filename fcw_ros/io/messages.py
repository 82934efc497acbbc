# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Conversion between the core's objects and the ``fcw_msgs`` messages.

Nothing here computes anything: every function moves numbers between a core dataclass
(:class:`~fcw_ros.core.case.Case`, :class:`~fcw_ros.core.sensor.Detections`, ...) and the
fields of a message, exactly (float64 fields carry the same doubles both ways). The fields
and their layout are those of ``msg_defs/msg/*.msg`` (:mod:`fcw_ros.io.msgs`), so each
message is written here once, by name:

- a producer per message (``scenario_fields``, ``detections_fields``, ...) gives its fields
  as a dict (a field it leaves out takes the .msg default), and ``encode_*`` serialises them
  with the codec of :mod:`fcw_ros.io.msgs` (the CDR bytes the nodes publish);
- ``decode_*`` reads serialised bytes back into fields (arrays as numpy views);
- the readers (``scenario_to_case``, ``*_from_msg``) turn fields into core objects. They
  accept those fields, the rclpy message classes (float arrays are ``array.array('d')``,
  bool arrays lists) and the dataclasses that ``rosbags`` deserialises from a bag, so the
  same code decodes a live topic and a recording.

Adding a field means adding it to its .msg file and to the one producer here (``make msgs``
then rebuilds fcw_msgs, whose installed .msg files the field tables are read from).
"""

from __future__ import annotations

import array
from collections import OrderedDict
from collections.abc import Callable, Sequence
import dataclasses
import functools
import threading
from typing import Any, ParamSpec

import numpy as np
from numpy.typing import NDArray

from fcw_ros.core.case import Case, case_from_dict
from fcw_ros.core.columns import OutcomeColumns
from fcw_ros.core.driver import BrakeCommand
from fcw_ros.core.errors import CaseError
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.fcw import Warning
from fcw_ros.core.outcome import CaseKinematics
from fcw_ros.core.sensor import Detections
from fcw_ros.io.msgs import Codec, codec, Fields, message_type, MsgType

__all__ = [
    'Combination',
    'DecodedScenario',
    'SHARED_SCENARIO_DECODER',
    'ScenarioDecoder',
    'Stamp',
    'brake_command_columns_fields',
    'brake_commands_from_msg',
    'decode_brake_commands',
    'decode_detections',
    'decode_outcomes',
    'decode_scenario',
    'decode_warnings',
    'detected_from_msg',
    'detections_fields',
    'detections_from_msg',
    'encode_brake_command_columns',
    'encode_detections',
    'encode_outcomes',
    'encode_scenario',
    'encode_warnings',
    'flag_array',
    'float_array',
    'grid_rows',
    'outcomes_fields',
    'outcomes_from_msg',
    'peek_case_id',
    'python_values',
    'scenario_fields',
    'scenario_to_case',
    'warnings_fields',
    'warnings_from_msg',
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]
Combination = tuple[float, float, float]
"""``(fov_deg, trigger_ttc_s, reaction_s)``"""
Stamp = tuple[int, int]
"""``(sec, nanosec)`` of a ``builtin_interfaces/Time``."""
P = ParamSpec('P')


# --------------------------------------------------------------------------- fields

def float_array(field: Any) -> FloatArray:
    """A float64[] message field as a numpy array (no copy for numpy and ``array.array``)."""
    if isinstance(field, array.array) and field.typecode == 'd':
        return np.frombuffer(field, dtype=np.float64)
    return np.asarray(field, dtype=np.float64)


def flag_array(field: Any) -> BoolArray:
    """A uint8[] (0 / non-zero) or bool[] message field as a numpy bool array."""
    if isinstance(field, (array.array, bytes, bytearray)):
        return np.frombuffer(field, dtype=np.uint8) != 0
    return np.asarray(field) != 0


def python_values(field: Any) -> list[Any]:
    """A column of a table message as a list of Python values (one call for numpy arrays
    and ``array.array``)."""
    return field.tolist() if hasattr(field, 'tolist') else list(field)


def _header(stamp: Any, frame_id: str) -> dict[str, Any]:
    """A ``std_msgs/Header``; ``stamp`` is ``(sec, nanosec)``, a ``Time`` or None (zero)."""
    if stamp is None:
        sec, nanosec = 0, 0
    elif isinstance(stamp, tuple):
        sec, nanosec = stamp
    else:
        sec, nanosec = stamp.sec, stamp.nanosec
    return {'stamp': {'sec': int(sec), 'nanosec': int(nanosec)}, 'frame_id': frame_id}


def _given(values: Sequence[Any] | None, n: int, default: Any, name: str) -> list[Any]:
    """An optional column of a table message: ``values`` (length ``n``) or ``n`` defaults."""
    if values is None:
        return [default] * n
    if len(values) != n:
        raise ValueError(f'column {name}: {len(values)} values for {n} entries')
    return list(values)


def _flat_rows(grid_keys: Sequence[str], rows: Sequence[Sequence[str]] | None,
               n: int) -> list[str]:
    """The row-major ``grid_values`` column of ``n`` entries (each ``len(grid_keys)`` texts)."""
    if rows is None:
        if grid_keys:
            raise ValueError('grid_keys given without grid_values')
        return []
    if len(rows) != n:
        raise ValueError(f'column grid_values: {len(rows)} rows for {n} entries')
    width = len(grid_keys)
    flat: list[str] = []
    for row in rows:
        if len(row) != width:
            raise ValueError(f'grid_values row {list(row)} does not match grid_keys '
                             f'{list(grid_keys)}')
        flat.extend(str(value) for value in row)
    return flat


def _optional(values: Sequence[float | None]) -> tuple[list[bool], list[float]]:
    """The ``has_*`` flags and values (0 where None) of an optional column."""
    return [v is not None for v in values], [0.0 if v is None else float(v) for v in values]


def _columns(msg: Any, names: Sequence[str], what: str) -> int:
    """The common length of the column fields ``names`` of a table message.

    :raises CaseError: naming the first column whose length differs
    """
    n = len(getattr(msg, names[0]))
    for name in names[1:]:
        m = len(getattr(msg, name))
        if m != n:
            raise CaseError(str(msg.case_id) or '?', f'{what}.{name}',
                            f'length {m} differs from {names[0]} ({n})')
    return n


def _field(msg: Any, name: str) -> Any:
    """A column of a message, or ``()`` when the message type predates it."""
    value = getattr(msg, name, None)
    return () if value is None else value


# --------------------------------------------------------------------------- scenario

def scenario_fields(case: Case, *, index: int = 0, count: int = 1, source: str = '',
                    frame_id: str = 'map', stamp: Any = None) -> dict[str, Any]:
    """The fields of the ``fcw_msgs/Scenario`` of one case.

    :param case: the case
    :param index: position of the case in the run (0-based)
    :param count: number of cases the publisher will send in this run
    :param source: where the case comes from (a file name or a data set label)
    :param frame_id: world frame of the poses
    :param stamp: header time (``(sec, nanosec)`` or a ``Time``), or None for zero
    """
    brake = case.original_brake_time
    mu = case.mu
    return {
        'header': _header(stamp, frame_id), 'case_id': case.case_id,
        'scenario': case.scenario, 'weight': float(case.weight),
        'has_original_brake': brake is not None,
        'original_brake_time': 0.0 if brake is None else float(brake),
        'car': _agent_fields(case.car), 'cyclist': _agent_fields(case.cyclist),
        'occluders': [{'id': occ.id, 'kind': occ.kind, 'x': occ.polygon[:, 0],
                       'y': occ.polygon[:, 1]} for occ in case.occluders],
        'source': source, 'index': int(index), 'count': int(count),
        'vru_type': str(case.vru_type), 'kind': str(case.kind),
        'has_mu': mu is not None, 'mu': 0.0 if mu is None else float(mu),
    }


def _agent_fields(agent: Any) -> dict[str, Any]:
    track = agent.track
    return {'length': float(agent.length), 'width': float(agent.width), 't': track.t,
            'x': track.x, 'y': track.y, 'yaw': track.yaw, 'speed': track.speed}


def _track_dict(agent: Any) -> dict[str, FloatArray]:
    return {name: float_array(getattr(agent, name)) for name in ('t', 'x', 'y', 'yaw', 'speed')}


def scenario_to_case(msg: Any, *, source: str | None = None) -> Case:
    """Validate a ``Scenario`` message and build its :class:`Case` (SPEC.md section 1).

    The validation is the core's (:func:`~fcw_ros.core.case.case_from_dict`), so a
    malformed message (arrays of different lengths, NaN, empty tracks, a bad polygon)
    raises the same error a bad case file would. A non-empty ``source`` goes to
    ``case.meta['source']``.

    :param msg: an ``fcw_msgs/Scenario`` (rclpy or rosbags class)
    :param source: where it comes from, for error messages (e.g. a topic or bag name)
    :raises CaseError: naming the case and the offending field
    """
    case_id = str(msg.case_id) if msg.case_id else '?'
    occluders = []
    for i, occ in enumerate(msg.occluders):
        xs, ys = float_array(occ.x), float_array(occ.y)
        if xs.shape != ys.shape:
            raise CaseError(case_id, f'occluders[{i}].y',
                            f'length {ys.shape[0]} differs from x ({xs.shape[0]})', source=source)
        occluders.append({'id': str(occ.id), 'kind': str(occ.kind),
                          'polygon': np.column_stack([xs, ys])})
    raw: dict[str, Any] = {
        'case_id': str(msg.case_id),
        'scenario': str(msg.scenario) or 'UNKNOWN',
        'weight': float(msg.weight),
        'original_brake_time': float(msg.original_brake_time) if msg.has_original_brake else None,
        'car': {'length': float(msg.car.length), 'width': float(msg.car.width),
                'track': _track_dict(msg.car)},
        'cyclist': {'length': float(msg.cyclist.length), 'width': float(msg.cyclist.width),
                    'track': _track_dict(msg.cyclist)},
        'occluders': occluders,
    }
    if msg.source:
        raw['meta'] = {'source': str(msg.source)}
    # fields added after the first recordings: absent from older bags, default there
    vru_type = str(getattr(msg, 'vru_type', '') or 'cyclist')
    if vru_type != 'cyclist':
        raw['vru'] = {'type': vru_type}
    kind = str(getattr(msg, 'kind', '') or 'crash')
    if kind != 'crash':
        raw['kind'] = kind
    if getattr(msg, 'has_mu', False):
        raw['mu'] = float(msg.mu)
    return case_from_dict(raw, source=source)


class DecodedScenario:
    """A serialised scenario decoded once: its fields (``msg``, from
    :func:`decode_scenario`; None when the bytes are not a Scenario at all),
    and its case or why it has none.

    It also holds what is derived from the case alone and needed by more than one
    evaluation (:meth:`kinematics`), built on first use and then shared by every node of the
    process that receives the same scenario. Everything here is read-only.
    """

    __slots__ = ('msg', 'case', 'error', '_kinematics')

    def __init__(self, msg: Any, case: Case | None, error: CaseError | None):
        self.msg = msg
        self.case = case
        self.error = error
        self._kinematics: CaseKinematics | None = None

    def kinematics(self) -> CaseKinematics:
        """The case's :class:`~fcw_ros.core.outcome.CaseKinematics` (car path, cyclist motion),
        built once; a pure function of the case, so sharing it changes no result.

        :raises ValueError: for a malformed scenario (no case)
        """
        if self.case is None:
            raise ValueError('a malformed scenario has no kinematics')
        if self._kinematics is None:
            self._kinematics = CaseKinematics.of(self.case)
        return self._kinematics


class ScenarioDecoder:
    """Serialised ``Scenario`` (CDR bytes) -> its fields and validated :class:`Case`, memoised.

    Decoding (deserialisation plus the core's validation) is a pure function of the bytes,
    so the result is kept for the last ``capacity`` distinct messages: when several nodes in
    one process (sensor, driver_model, evaluator) receive the same scenario, it is decoded
    and validated once. A hit needs the very same bytes: entries are found by the length and
    the first :data:`KEY_BYTES` bytes (header stamp and case id; hashing the whole 40 kB of a
    case three times would cost more than decoding it once), then compared in full. Nodes
    must treat the returned message and case as read-only.

    :param capacity: number of decoded scenarios kept
    """

    KEY_BYTES = 256

    def __init__(self, capacity: int = 256):
        self.capacity = int(capacity)
        self._memo: OrderedDict[tuple[int, bytes], list[tuple[bytes, DecodedScenario]]] = \
            OrderedDict()
        self._size = 0
        self._lock = threading.Lock()
        self.hits = 0
        self.misses = 0

    def decode(self, raw: bytes, *, source: str | None = None) -> DecodedScenario:
        """The decoded scenario of ``raw`` (``error`` set when it is malformed).

        :param raw: the CDR bytes of an ``fcw_msgs/Scenario``
        :param source: where it comes from, for error messages
        """
        data = bytes(raw)
        key = (len(data), data[:self.KEY_BYTES])
        with self._lock:
            bucket = self._memo.get(key)
            if bucket is not None:
                for seen, found in bucket:
                    if seen == data:
                        self._memo.move_to_end(key)
                        self.hits += 1
                        return found
        try:
            msg = decode_scenario(data)
        except ValueError as exc:
            try:
                case_id = peek_case_id(data)
            except ValueError:
                case_id = '?'
            decoded = DecodedScenario(None, None, CaseError(
                case_id, '(message)', f'not a Scenario message ({exc})', source=source))
        else:
            try:
                decoded = DecodedScenario(msg, scenario_to_case(msg, source=source), None)
            except CaseError as exc:
                decoded = DecodedScenario(msg, None, exc)
        with self._lock:
            self.misses += 1
        self._keep(key, data, decoded)
        return decoded

    def remember(self, raw: bytes, case: Case) -> DecodedScenario:
        """Keep ``raw``, the scenario a publisher of this process serialised itself from the
        validated ``case`` (:func:`encode_scenario`), as decoded: the nodes of the process that
        receive these very bytes then get its fields and ``case`` without validating the case
        again (the sweep's case_player does this; a node in another process decodes and
        validates every message it receives, so a malformed one is still refused there).

        The case kept is ``case`` with the ``meta`` that :func:`scenario_to_case` gives (the
        message's ``source``), the rest being what the message carries of it, float for
        float; the fields are decoded from ``raw``.

        :param raw: the CDR bytes of ``encode_scenario(case, ...)``
        :param case: the validated case they were serialised from
        :raises ValueError: when ``raw`` is not the scenario of ``case``
        """
        data = bytes(raw)
        msg = decode_scenario(data)
        if str(msg.case_id) != case.case_id:
            raise ValueError(f'the scenario of {str(msg.case_id)!r} is not that of case '
                             f'{case.case_id!r}')
        meta = {'source': str(msg.source)} if msg.source else {}
        decoded = DecodedScenario(msg, dataclasses.replace(case, meta=meta), None)
        self._keep((len(data), data[:self.KEY_BYTES]), data, decoded)
        return decoded

    def _keep(self, key: tuple[int, bytes], data: bytes, decoded: DecodedScenario) -> None:
        with self._lock:
            self._memo.setdefault(key, []).append((data, decoded))
            self._memo.move_to_end(key)
            self._size += 1
            while self._size > self.capacity:
                _, evicted = self._memo.popitem(last=False)
                self._size -= len(evicted)


SHARED_SCENARIO_DECODER = ScenarioDecoder()
"""The decoder the nodes of one process share."""


@functools.cache
def _leading_fields() -> Codec:
    """The codec of the fields every fcw_msgs message starts with: header, case_id."""
    header, case_id = message_type('Scenario').fields[:2]
    return Codec(MsgType('fcw_msgs header and case_id', (header, case_id)))


def peek_case_id(raw: bytes) -> str:
    """The ``case_id`` of a serialised fcw message without decoding the rest.

    Every fcw_msgs top-level message starts with ``std_msgs/Header header`` then
    ``string case_id``; this reads just those fields of the CDR (little- or big-endian).

    :param raw: CDR bytes of a Scenario, Detections, Warnings, BrakeCommands or Outcomes
    :raises MessageError: (a ValueError) on bytes too short to hold them
    """
    case_id: str = _leading_fields().decode(raw).case_id
    return case_id


# --------------------------------------------------------------------------- detections

_SERIES_FIELDS = ('in_range', 'in_fov', 'occluded', 'detected')


def _per_series(value: Any, n: int, name: str) -> list[Any]:
    """A sensor setting of Detections: one value for every series, or one each."""
    if isinstance(value, (list, tuple)):
        if len(value) != n:
            raise ValueError(f'{name}: {len(value)} values for {n} series')
        return list(value)
    return [value] * n


def detections_fields(case_id: str, t: Any, detections: Sequence[Detections], *,
                      range_m: float | Sequence[float], mount_x: float | Sequence[float],
                      mount_y: float | Sequence[float], visibility: str | Sequence[str],
                      confirm_frames: int | Sequence[int] = 1,
                      latency_s: float | Sequence[float] = 0.0,
                      grid_keys: Sequence[str] = (),
                      grid_values: Sequence[Sequence[str]] | None = None,
                      stamp: Any = None, frame_id: str = 'map') -> dict[str, Any]:
    """The fields of the ``fcw_msgs/Detections`` of one case: one series per FOV.

    :param case_id: the case
    :param t: the case time grid (s)
    :param detections: from :func:`fcw_ros.core.sensor.detect_many`, in FOV order
    :param range_m: sensor range used (m)
    :param mount_x: sensor forward offset used (m)
    :param mount_y: sensor left offset used (m)
    :param visibility: ``'centre'``, ``'any_point'`` or ``'fraction:Q'``
    :param confirm_frames: confirmation frames already applied to ``detected``
    :param latency_s: sensor latency (s)
    :param grid_keys: names of the grid axes the series carry
    :param grid_values: one row of ``len(grid_keys)`` texts per series
    :param stamp: header time, or None
    :param frame_id: header frame

    The sensor settings (``range_m`` ... ``latency_s``) are one value for every series or a
    sequence of one per series (series of several settings, SPEC-models grid axes).
    """
    t = np.asarray(t, dtype=np.float64)
    n = len(detections)
    flat = _flat_rows(grid_keys, grid_values, n) if grid_keys else []
    width = len(grid_keys)
    settings = zip(*(_per_series(value, n, name) for value, name in (
        (range_m, 'range_m'), (mount_x, 'mount_x'), (mount_y, 'mount_y'),
        (visibility, 'visibility'), (confirm_frames, 'confirm_frames'),
        (latency_s, 'latency_s'))), strict=True)
    series = []
    for i, (det, setting) in enumerate(zip(detections, settings, strict=True)):
        first = int(np.argmax(det.detected)) if det.detected.shape[0] else 0
        seen = bool(det.detected.shape[0]) and bool(det.detected[first])
        series.append({
            'fov_deg': float(det.fov_deg), 'range_m': float(setting[0]),
            'mount_x': float(setting[1]), 'mount_y': float(setting[2]),
            'visibility': setting[3], 'in_range': det.in_range, 'in_fov': det.in_fov,
            'occluded': det.occluded, 'detected': det.detected,
            'ever_detected': seen, 'first_detection_time': float(t[first]) if seen else 0.0,
            'confirm_frames': int(setting[4]), 'latency_s': float(setting[5]),
            'grid_values': flat[i * width:(i + 1) * width]})
    return {'header': _header(stamp, frame_id), 'case_id': case_id, 't': t,
            'series': series, 'grid_keys': list(grid_keys)}


def _series_array(msg: Any, i: int, ser: Any, name: str, n: int) -> BoolArray:
    values = flag_array(getattr(ser, name))
    if values.shape != (n,):
        raise CaseError(str(msg.case_id) or '?', f'series[{i}].{name}',
                        f'length {values.shape[0]} differs from t ({n})')
    return values


def detections_from_msg(msg: Any) -> tuple[FloatArray, list[Detections]]:
    """The time grid and the per-FOV :class:`Detections` of a ``Detections`` message.

    :raises CaseError: when a series does not match the time grid
    """
    t = float_array(msg.t)
    n = t.shape[0]
    return t, [Detections(float(ser.fov_deg),
                          **{name: _series_array(msg, i, ser, name, n) for name in _SERIES_FIELDS})
               for i, ser in enumerate(msg.series)]


def detected_from_msg(msg: Any) -> tuple[FloatArray, list[tuple[float, BoolArray]]]:
    """The time grid and ``(fov_deg, detected)`` per series: what the FCW needs, only.

    :raises CaseError: when a series does not match the time grid
    """
    t = float_array(msg.t)
    n = t.shape[0]
    return t, [(float(ser.fov_deg), _series_array(msg, i, ser, 'detected', n))
               for i, ser in enumerate(msg.series)]


# --------------------------------------------------------------------------- grid axes

def grid_rows(msg: Any, n: int | None = None) -> list[tuple[str, ...]]:
    """The grid axis values of each entry of a table message (``grid_keys`` /
    ``grid_values``), one tuple per entry; empty tuples without axes (and for messages
    recorded before these fields existed).

    :param msg: a Warnings, BrakeCommands or Outcomes message
    :param n: the number of entries (default: the length of ``fov_deg``)
    :raises CaseError: when ``grid_values`` does not hold ``len(grid_keys)`` texts per entry
    """
    entries = len(msg.fov_deg) if n is None else n
    keys = [str(k) for k in _field(msg, 'grid_keys')]
    values = [str(v) for v in _field(msg, 'grid_values')]
    if not keys:
        if values:
            raise CaseError(str(msg.case_id) or '?', 'grid_values', 'values without grid_keys')
        return [()] * entries
    width = len(keys)
    if len(values) != width * entries:
        raise CaseError(str(msg.case_id) or '?', 'grid_values',
                        f'{len(values)} values for {entries} entries of {width} keys')
    return [tuple(values[i * width:(i + 1) * width]) for i in range(entries)]


# --------------------------------------------------------------------------- warnings

_WARNING_COLUMNS = ('fov_deg', 'trigger_ttc_s', 'issued', 'warning_time', 'delay')


def warnings_fields(case_id: str, warnings: Sequence[tuple[float, Warning]], *,
                    reason: Sequence[str] | None = None, system: Sequence[str] | None = None,
                    aeb_brake_time: Sequence[float | None] | None = None,
                    grid_keys: Sequence[str] = (),
                    grid_values: Sequence[Sequence[str]] | None = None,
                    stamp: Any = None, frame_id: str = 'map') -> dict[str, Any]:
    """The fields of the ``fcw_msgs/Warnings`` table of one case.

    :param case_id: the case
    :param warnings: ``(fov_deg, warning)`` pairs in grid order (FOV outer, trigger inner)
    :param reason: per entry, why there is no warning (default ``'not_detected'`` there)
    :param system: per entry, ``'fcw'`` (default), ``'aeb'`` or ``'fcw+aeb'``
    :param aeb_brake_time: per entry, the AEB onset (s) or None (default: no AEB braking)
    :param grid_keys: names of the grid axes the entries carry
    :param grid_values: one row of ``len(grid_keys)`` texts per entry
    :param stamp: header time, or None
    :param frame_id: header frame
    """
    n = len(warnings)
    issued, warning_time = _optional([w.warning_time_s for _, w in warnings])
    aeb_brakes, aeb_time = _optional(_given(aeb_brake_time, n, None, 'aeb_brake_time'))
    return {
        'header': _header(stamp, frame_id), 'case_id': case_id,
        'fov_deg': [float(fov) for fov, _ in warnings],
        'trigger_ttc_s': [float(w.trigger_ttc_s) for _, w in warnings],
        'issued': issued, 'warning_time': warning_time,
        'delay': _optional([w.delay_s for _, w in warnings])[1],
        'reason': (_given(reason, n, '', 'reason') if reason is not None else
                   ['' if done else 'not_detected' for done in issued]),
        'system': _given(system, n, 'fcw', 'system'),
        'aeb_brakes': aeb_brakes, 'aeb_brake_time': aeb_time,
        'grid_keys': list(grid_keys), 'grid_values': _flat_rows(grid_keys, grid_values, n),
    }


def warnings_from_msg(msg: Any) -> list[tuple[float, Warning]]:
    """``(fov_deg, warning)`` pairs of a ``Warnings`` message, in message order.

    :raises CaseError: when the columns differ in length
    """
    _columns(msg, _WARNING_COLUMNS, 'warnings')
    return [(float(fov), Warning(float(trigger), float(t_w) if issued else None,
                                 float(delay) if issued else None))
            for fov, trigger, issued, t_w, delay in zip(
                *(python_values(getattr(msg, name)) for name in _WARNING_COLUMNS), strict=True)]


# --------------------------------------------------------------------------- brake commands

_BRAKE_COLUMNS = ('fov_deg', 'trigger_ttc_s', 'reaction_s', 'has_brake_time', 'brake_time',
                  'deceleration', 'applies', 'reason')


def brake_command_columns_fields(
        case_id: str, *, fov_deg: Sequence[float], trigger_ttc_s: Sequence[float],
        reaction_s: Sequence[float], brake_time: Sequence[float | None],
        deceleration: Sequence[float], reason: Sequence[str],
        warning_time: Sequence[float | None] | None = None,
        probability: Sequence[float] | None = None,
        brake_source: Sequence[str] | None = None,
        reaction_model: Sequence[str] | None = None,
        jerk: Sequence[float | None] | None = None,
        initial_deceleration: Sequence[float] | None = None,
        grid_keys: Sequence[str] = (), grid_values: Sequence[Sequence[str]] | None = None,
        stamp: Any = None, frame_id: str = 'map') -> dict[str, Any]:
    """The fields of the ``fcw_msgs/BrakeCommands`` table of one case, one column per
    command field (the entries' FOV, trigger, reaction time, brake onset or None,
    deceleration and reason, in grid order): the driver_model node builds its table column
    by column.

    :param case_id: the case
    :param warning_time: per entry, the warning time (s) or None; not given: both warning
        columns empty (the evaluator then takes the times of the Warnings)
    :param probability: per entry (default 1)
    :param brake_source: per entry (default ``'driver'`` where there is a brake time)
    :param reaction_model: per entry (default ``'fixed'``)
    :param jerk: per entry, None for ideal braking or the ramp's jerk (m/s^3)
    :param initial_deceleration: per entry (m/s^2, default 0)
    :param grid_keys: names of the grid axes the entries carry
    :param grid_values: one row of ``len(grid_keys)`` texts per entry
    :param stamp: header time, or None
    :param frame_id: header frame

    :raises ValueError: when a column's length differs from ``fov_deg``'s
    """
    n = len(fov_deg)
    for name, column in (('trigger_ttc_s', trigger_ttc_s), ('reaction_s', reaction_s),
                         ('brake_time', brake_time), ('deceleration', deceleration),
                         ('reason', reason)):
        if len(column) != n:
            raise ValueError(f'column {name}: {len(column)} values for {n} entries')
    has_brake, brake_times = _optional(brake_time)
    has_warning, warned = _optional([] if warning_time is None else
                                    _given(warning_time, n, None, 'warning_time'))
    ramp, jerks = _optional(_given(jerk, n, None, 'jerk'))
    return {
        'header': _header(stamp, frame_id), 'case_id': case_id,
        'fov_deg': [float(fov) for fov in fov_deg],
        'trigger_ttc_s': [float(trigger) for trigger in trigger_ttc_s],
        'reaction_s': [float(r) for r in reaction_s],
        'has_brake_time': has_brake, 'brake_time': brake_times,
        'deceleration': [float(a) for a in deceleration],
        'applies': [why == '' for why in reason],
        'reason': list(reason),
        'has_warning_time': has_warning, 'warning_time': warned,
        'probability': [float(p) for p in _given(probability, n, 1.0, 'probability')],
        'brake_source': (_given(brake_source, n, '', 'brake_source')
                         if brake_source is not None else
                         ['driver' if has else '' for has in has_brake]),
        'reaction_model': _given(reaction_model, n, 'fixed', 'reaction_model'),
        'ramp': ramp, 'jerk': jerks,
        'initial_deceleration': [float(a) for a in _given(initial_deceleration, n, 0.0,
                                                          'initial_deceleration')],
        'grid_keys': list(grid_keys), 'grid_values': _flat_rows(grid_keys, grid_values, n),
    }


def brake_commands_from_msg(msg: Any) -> list[tuple[float, float, BrakeCommand]]:
    """``(fov_deg, trigger_ttc_s, command)`` of a ``BrakeCommands`` message, in order.

    :raises CaseError: when the columns differ in length
    """
    _columns(msg, _BRAKE_COLUMNS, 'commands')
    return [(float(fov), float(trigger),
             BrakeCommand(float(reaction), float(onset) if has else None, float(decel),
                          str(reason)))
            for fov, trigger, reaction, has, onset, decel, reason in zip(
                *(python_values(getattr(msg, name)) for name in _BRAKE_COLUMNS
                  if name != 'applies'), strict=True)]


# --------------------------------------------------------------------------- outcomes

_OUTCOME_COLUMNS = ('fov_deg', 'trigger_ttc_s', 'reaction_s', 'outcome', 'reason',
                    'has_warning_time', 'warning_time', 'has_brake_time', 'brake_time',
                    'original_impact_speed', 'impact_speed', 'speed_reduction')


def outcomes_fields(case_id: str, scenario: str, weight: float,
                    records: Sequence[OutcomeRecord], *, valid: bool = True, error: str = '',
                    grid_keys: Sequence[str] = (),
                    stamp: Any = None, frame_id: str = 'map') -> dict[str, Any]:
    """The fields of the ``fcw_msgs/Outcomes`` table of one case.

    :param case_id: the case
    :param scenario: its scenario class
    :param weight: its weight
    :param records: its outcome records in grid order (none for an invalid case)
    :param valid: False when the case could not be simulated
    :param error: why not (empty when valid)
    :param grid_keys: names of the grid axes; each record's ``grid_values`` holds their values
    :param stamp: header time, or None
    :param frame_id: header frame

    The SPEC-models columns come from the records where they have them (``probability``,
    ``brake_source``, ``reaction_model``, ``grid_values``), else their defaults (1,
    ``'driver'`` where there is a brake time, ``'fixed'``, none).
    """
    if isinstance(records, OutcomeColumns):
        return _outcome_columns_fields(case_id, scenario, weight, records, valid=valid,
                                       error=error, grid_keys=grid_keys, stamp=stamp,
                                       frame_id=frame_id)
    has_warning, warning_time = _optional([r.warning_time_s for r in records])
    has_brake, brake_time = _optional([r.brake_time_s for r in records])
    return {
        'header': _header(stamp, frame_id), 'case_id': case_id, 'scenario': scenario,
        'weight': float(weight), 'valid': bool(valid), 'error': error,
        'fov_deg': [float(r.fov_deg) for r in records],
        'trigger_ttc_s': [float(r.trigger_ttc_s) for r in records],
        'reaction_s': [float(r.reaction_s) for r in records],
        'outcome': [r.outcome for r in records], 'reason': [r.reason for r in records],
        'has_warning_time': has_warning, 'warning_time': warning_time,
        'has_brake_time': has_brake, 'brake_time': brake_time,
        'original_impact_speed': [float(r.original_impact_speed_mps) for r in records],
        'impact_speed': [float(r.impact_speed_mps) for r in records],
        'speed_reduction': [float(r.speed_reduction_mps) for r in records],
        'probability': [float(getattr(r, 'probability', 1.0)) for r in records],
        'brake_source': [getattr(r, 'brake_source', '') or ('driver' if has else '')
                         for r, has in zip(records, has_brake, strict=True)],
        'reaction_model': [str(getattr(r, 'reaction_model', 'fixed')) for r in records],
        'grid_keys': list(grid_keys),
        'grid_values': (_flat_rows(grid_keys, [tuple(getattr(r, 'grid_values', ()))
                                               for r in records], len(records))
                        if grid_keys else []),
    }


_RECORD_FIELDS = frozenset(f.name for f in dataclasses.fields(OutcomeRecord))


def _outcome_columns_fields(case_id: str, scenario: str, weight: float,
                            records: OutcomeColumns, *, valid: bool, error: str,
                            grid_keys: Sequence[str], stamp: Any, frame_id: str
                            ) -> dict[str, Any]:
    """:func:`outcomes_fields` of records held as columns, read column by column (the same
    fields: the float columns as they are, a missing time as ``has_*`` false and 0)."""
    floats, texts = records.floats, records.texts
    warning, brake = floats['warning_time_s'], floats['brake_time_s']
    has_warning, has_brake = ~np.isnan(warning), ~np.isnan(brake)
    return {
        'header': _header(stamp, frame_id), 'case_id': case_id, 'scenario': scenario,
        'weight': float(weight), 'valid': bool(valid), 'error': error,
        'fov_deg': floats['fov_deg'], 'trigger_ttc_s': floats['trigger_ttc_s'],
        'reaction_s': floats['reaction_s'],
        'outcome': texts['outcome'].items(), 'reason': texts['reason'].items(),
        'has_warning_time': has_warning, 'warning_time': np.where(has_warning, warning, 0.0),
        'has_brake_time': has_brake, 'brake_time': np.where(has_brake, brake, 0.0),
        'original_impact_speed': floats['original_impact_speed_mps'],
        'impact_speed': floats['impact_speed_mps'],
        'speed_reduction': floats['speed_reduction_mps'],
        'probability': floats['probability'],
        # a record's brake_source is 'driver' wherever it has a brake time and no other
        'brake_source': texts['brake_source'].items(),
        'reaction_model': [str(m) for m in texts['reaction_model'].items()],
        'grid_keys': list(grid_keys),
        'grid_values': (_flat_rows(grid_keys, texts['grid_values'].items(), len(records))
                        if grid_keys else []),
    }




def _extra_columns(msg: Any, n: int) -> list[dict[str, Any]]:
    """Per row, the SPEC-models fields of an ``Outcomes`` message that the core's
    :class:`~fcw_ros.core.evaluate.OutcomeRecord` has (``probability``, ``brake_source``,
    ``grid_values``, ``reaction_model``); none for a message recorded before they existed.
    """
    wanted = [name for name in ('probability', 'brake_source', 'reaction_model')
              if name in _RECORD_FIELDS and len(_field(msg, name)) == n]
    rows: list[dict[str, Any]] = [{} for _ in range(n)]
    for name in wanted:
        convert = float if name == 'probability' else str
        for row, value in zip(rows, python_values(getattr(msg, name)), strict=True):
            row[name] = convert(value)
    if 'grid_values' in _RECORD_FIELDS and len(_field(msg, 'grid_keys')):
        for row, values in zip(rows, grid_rows(msg, n), strict=True):
            row['grid_values'] = values
    return rows


def outcomes_from_msg(msg: Any) -> list[OutcomeRecord]:
    """The outcome records of an ``Outcomes`` message (empty for an invalid case).

    :raises CaseError: when the columns differ in length
    """
    n = _columns(msg, _OUTCOME_COLUMNS, 'outcomes')
    case_id, scenario, weight = str(msg.case_id), str(msg.scenario), float(msg.weight)
    extras = _extra_columns(msg, n)
    return [OutcomeRecord(
        case_id=case_id, scenario=scenario, weight=weight, fov_deg=float(fov),
        trigger_ttc_s=float(trigger), reaction_s=float(reaction), outcome=str(outcome),
        reason=str(reason), warning_time_s=float(t_w) if has_w else None,
        brake_time_s=float(t_b) if has_b else None, original_impact_speed_mps=float(v_orig),
        impact_speed_mps=float(v_imp), speed_reduction_mps=float(dv), **extra,
    ) for (fov, trigger, reaction, outcome, reason, has_w, t_w, has_b, t_b, v_orig, v_imp, dv),
        extra in zip(zip(*(python_values(getattr(msg, name)) for name in _OUTCOME_COLUMNS),
                         strict=True), extras, strict=True)]


# --------------------------------------------------------------------------- CDR bytes

def _serialised(type_name: str, producer: Callable[P, dict[str, Any]]) -> Callable[P, bytes]:
    """The function that serialises what ``producer`` gives, with its parameters."""
    def encode(*args: P.args, **kwargs: P.kwargs) -> bytes:
        return codec(type_name).encode(producer(*args, **kwargs))

    encode.__name__ = f'encode_{producer.__name__.removesuffix("_fields")}'
    encode.__doc__ = (f'The serialised ``fcw_msgs/{type_name}`` (CDR bytes) of '
                      f':func:`{producer.__name__}`.')
    return encode


encode_scenario = _serialised('Scenario', scenario_fields)
encode_detections = _serialised('Detections', detections_fields)
encode_warnings = _serialised('Warnings', warnings_fields)
encode_brake_command_columns = _serialised('BrakeCommands', brake_command_columns_fields)
encode_outcomes = _serialised('Outcomes', outcomes_fields)


def decode_scenario(data: bytes) -> Fields:
    """The fields of a serialised ``fcw_msgs/Scenario`` (arrays as numpy views).

    :raises MessageError: naming the field where the bytes end or are garbled
    """
    return codec('Scenario').decode(data)


def decode_detections(data: bytes) -> Fields:
    """The fields of a serialised ``fcw_msgs/Detections`` (flag arrays as ``uint8``)."""
    return codec('Detections').decode(data)


def decode_warnings(data: bytes) -> Fields:
    """The fields of a serialised ``fcw_msgs/Warnings``."""
    return codec('Warnings').decode(data)


def decode_brake_commands(data: bytes) -> Fields:
    """The fields of a serialised ``fcw_msgs/BrakeCommands``."""
    return codec('BrakeCommands').decode(data)


def decode_outcomes(data: bytes) -> Fields:
    """The fields of a serialised ``fcw_msgs/Outcomes``."""
    return codec('Outcomes').decode(data)
