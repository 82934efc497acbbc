# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""rclpy messages of the core's objects, built field by field by hand: for the tests that
publish typed messages, and as a second writer of every field beside the producers of
:mod:`fcw_ros.io.messages` (test_cdr checks that both give the same message)."""

from __future__ import annotations

import array
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fcw_msgs import msg as fcw_msg
from fcw_ros.core.case import Case
from fcw_ros.core.driver import BrakeCommand
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.fcw import Warning
from fcw_ros.core.sensor import Detections
from fcw_ros.io.messages import encode_brake_command_columns

FloatArray = NDArray[np.float64]


def to_float_field(values: Any) -> array.array:
    """A float64[] message field from a numpy array (or any sequence of numbers).

    :param values: 1-D numbers
    :returns: ``array.array('d')`` holding exactly the same doubles
    """
    arr = np.ascontiguousarray(values, dtype=np.float64)
    return array.array('d', arr.tobytes())


def to_flag_field(values: Any) -> array.array:
    """A uint8[] message field (1 / 0) from booleans."""
    arr = np.ascontiguousarray(values, dtype=bool)
    return array.array('B', arr.view(np.uint8).tobytes())


def _stamp(header: Any, stamp: Any) -> None:
    if stamp is not None:
        header.stamp = stamp


def case_to_scenario(case: Case, *, index: int = 0, count: int = 1, source: str = '',
                     frame_id: str = 'map', stamp: Any = None) -> fcw_msg.Scenario:
    """The ``fcw_msgs/Scenario`` of one case
    (the fields of :func:`~fcw_ros.io.messages.scenario_fields`)."""
    msg = fcw_msg.Scenario()
    msg.header.frame_id = frame_id
    _stamp(msg.header, stamp)
    msg.case_id = case.case_id
    msg.scenario = case.scenario
    msg.weight = float(case.weight)
    msg.has_original_brake = case.original_brake_time is not None
    msg.original_brake_time = (float(case.original_brake_time)
                               if case.original_brake_time is not None else 0.0)
    for agent, out in ((case.car, msg.car), (case.cyclist, msg.cyclist)):
        out.length = float(agent.length)
        out.width = float(agent.width)
        track = agent.track
        out.t = to_float_field(track.t)
        out.x = to_float_field(track.x)
        out.y = to_float_field(track.y)
        out.yaw = to_float_field(track.yaw)
        out.speed = to_float_field(track.speed)
    occluders = []
    for occluder in case.occluders:
        occ = fcw_msg.Occluder()
        occ.id = occluder.id
        occ.kind = occluder.kind
        occ.x = to_float_field(occluder.polygon[:, 0])
        occ.y = to_float_field(occluder.polygon[:, 1])
        occluders.append(occ)
    msg.occluders = occluders
    msg.source = source
    msg.index = int(index)
    msg.count = int(count)
    msg.vru_type = str(getattr(case, 'vru_type', 'cyclist'))
    msg.kind = str(getattr(case, 'kind', 'crash'))
    mu = getattr(case, 'mu', None)
    msg.has_mu = mu is not None
    msg.mu = 0.0 if mu is None else float(mu)
    return msg


def detections_to_msg(case_id: str, t: FloatArray, detections: Sequence[Detections], *,
                      range_m: float, mount_x: float, mount_y: float, visibility: str,
                      confirm_frames: int = 1, latency_s: float = 0.0,
                      grid_keys: Sequence[str] = (),
                      grid_values: Sequence[Sequence[str]] | None = None,
                      stamp: Any = None, frame_id: str = 'map') -> fcw_msg.Detections:
    """The ``fcw_msgs/Detections`` of one case
    (the fields of :func:`~fcw_ros.io.messages.detections_fields`)."""
    rows = list(grid_values) if grid_values is not None else [()] * len(detections)
    msg = fcw_msg.Detections()
    msg.header.frame_id = frame_id
    _stamp(msg.header, stamp)
    msg.case_id = case_id
    msg.t = to_float_field(t)
    msg.grid_keys = list(grid_keys)
    series = []
    for det, row in zip(detections, rows, strict=True):
        ser = fcw_msg.DetectionSeries()
        ser.fov_deg = float(det.fov_deg)
        ser.range_m = float(range_m)
        ser.mount_x = float(mount_x)
        ser.mount_y = float(mount_y)
        ser.visibility = visibility
        ser.in_range = to_flag_field(det.in_range)
        ser.in_fov = to_flag_field(det.in_fov)
        ser.occluded = to_flag_field(det.occluded)
        ser.detected = to_flag_field(det.detected)
        hits = np.flatnonzero(det.detected)
        ser.ever_detected = bool(hits.size)
        ser.first_detection_time = float(t[hits[0]]) if hits.size else 0.0
        ser.confirm_frames = int(confirm_frames)
        ser.latency_s = float(latency_s)
        ser.grid_values = [str(v) for v in row]
        series.append(ser)
    msg.series = series
    return msg


def warnings_to_msg(case_id: str, warnings: Sequence[tuple[float, Warning]], *,
                    reason: Sequence[str] | None = None, system: Sequence[str] | None = None,
                    aeb_brake_time: Sequence[float | None] | None = None,
                    grid_keys: Sequence[str] = (),
                    grid_values: Sequence[Sequence[str]] | None = None,
                    stamp: Any = None, frame_id: str = 'map') -> fcw_msg.Warnings:
    """The ``fcw_msgs/Warnings`` table of one case
    (the fields of :func:`~fcw_ros.io.messages.warnings_fields`)."""
    n = len(warnings)
    aeb = list(aeb_brake_time) if aeb_brake_time is not None else [None] * n
    msg = fcw_msg.Warnings()
    msg.header.frame_id = frame_id
    _stamp(msg.header, stamp)
    msg.case_id = case_id
    msg.fov_deg = array.array('d', [float(fov) for fov, _ in warnings])
    msg.trigger_ttc_s = array.array('d', [float(w.trigger_ttc_s) for _, w in warnings])
    msg.issued = [w.warning_time_s is not None for _, w in warnings]
    msg.warning_time = array.array('d', [0.0 if w.warning_time_s is None else w.warning_time_s
                                         for _, w in warnings])
    msg.delay = array.array('d', [0.0 if w.delay_s is None else w.delay_s for _, w in warnings])
    msg.reason = (list(reason) if reason is not None else
                  ['' if w.warning_time_s is not None else 'not_detected' for _, w in warnings])
    msg.system = list(system) if system is not None else ['fcw'] * n
    msg.aeb_brakes = [t_a is not None for t_a in aeb]
    msg.aeb_brake_time = array.array('d', [0.0 if t_a is None else float(t_a) for t_a in aeb])
    msg.grid_keys = list(grid_keys)
    msg.grid_values = _flat_rows(grid_keys, grid_values, n)
    return msg


def _flat_rows(grid_keys: Sequence[str], rows: Sequence[Sequence[str]] | None,
               n: int) -> list[str]:
    """The row-major ``grid_values`` column of ``n`` entries."""
    if rows is None:
        return []
    if len(rows) != n or any(len(row) != len(grid_keys) for row in rows):
        raise ValueError(f'grid_values: expected {n} rows of {len(grid_keys)} texts')
    return [str(value) for row in rows for value in row]


def encode_brake_commands(case_id: str,
                          commands: Sequence[tuple[float, float, BrakeCommand]],
                          **columns: Any) -> bytes:
    """The serialised ``fcw_msgs/BrakeCommands`` of ``(fov_deg, trigger_ttc_s, command)``
    entries, by the package's codec
    (:func:`~fcw_ros.io.messages.encode_brake_command_columns`, the columns the
    driver_model node builds); ``columns``: its optional columns (warning_time, ...)."""
    return encode_brake_command_columns(
        case_id, fov_deg=[fov for fov, _, _ in commands],
        trigger_ttc_s=[trigger for _, trigger, _ in commands],
        reaction_s=[c.reaction_s for _, _, c in commands],
        brake_time=[c.brake_time_s for _, _, c in commands],
        deceleration=[c.decel_mps2 for _, _, c in commands],
        reason=[c.reason for _, _, c in commands], **columns)


def brake_commands_to_msg(case_id: str,
                          commands: Sequence[tuple[float, float, BrakeCommand]], *,
                          warning_time: Sequence[float | None] | None = None,
                          probability: Sequence[float] | None = None,
                          brake_source: Sequence[str] | None = None,
                          reaction_model: Sequence[str] | None = None,
                          jerk: Sequence[float | None] | None = None,
                          initial_deceleration: Sequence[float] | None = None,
                          grid_keys: Sequence[str] = (),
                          grid_values: Sequence[Sequence[str]] | None = None,
                          stamp: Any = None, frame_id: str = 'map') -> fcw_msg.BrakeCommands:
    """The ``fcw_msgs/BrakeCommands`` table
    (the fields of :func:`encode_brake_commands`)."""
    n = len(commands)
    warned = list(warning_time) if warning_time is not None else []   # not given: empty
    jerks = list(jerk) if jerk is not None else [None] * n
    msg = fcw_msg.BrakeCommands()
    msg.header.frame_id = frame_id
    _stamp(msg.header, stamp)
    msg.case_id = case_id
    msg.fov_deg = array.array('d', [float(fov) for fov, _, _ in commands])
    msg.trigger_ttc_s = array.array('d', [float(trigger) for _, trigger, _ in commands])
    msg.reaction_s = array.array('d', [float(c.reaction_s) for _, _, c in commands])
    msg.has_brake_time = [c.brake_time_s is not None for _, _, c in commands]
    msg.brake_time = array.array('d', [0.0 if c.brake_time_s is None else c.brake_time_s
                                       for _, _, c in commands])
    msg.deceleration = array.array('d', [float(c.decel_mps2) for _, _, c in commands])
    msg.applies = [c.reason == '' for _, _, c in commands]
    msg.reason = [c.reason for _, _, c in commands]
    msg.has_warning_time = [t_w is not None for t_w in warned]
    msg.warning_time = array.array('d', [0.0 if t_w is None else float(t_w) for t_w in warned])
    msg.probability = array.array('d', [float(p) for p in probability]
                                  if probability is not None else [1.0] * n)
    msg.brake_source = (list(brake_source) if brake_source is not None else
                        ['' if c.brake_time_s is None else 'driver' for _, _, c in commands])
    msg.reaction_model = list(reaction_model) if reaction_model is not None else ['fixed'] * n
    msg.ramp = [j is not None for j in jerks]
    msg.jerk = array.array('d', [0.0 if j is None else float(j) for j in jerks])
    msg.initial_deceleration = array.array(
        'd', [float(a) for a in initial_deceleration] if initial_deceleration is not None
        else [0.0] * n)
    msg.grid_keys = list(grid_keys)
    msg.grid_values = _flat_rows(grid_keys, grid_values, n)
    return msg


def outcomes_to_msg(case_id: str, scenario: str, weight: float,
                    records: Sequence[OutcomeRecord], *, valid: bool = True, error: str = '',
                    grid_keys: Sequence[str] = (),
                    stamp: Any = None, frame_id: str = 'map') -> fcw_msg.Outcomes:
    """The ``fcw_msgs/Outcomes`` table of one case
    (the fields of :func:`~fcw_ros.io.messages.outcomes_fields`)."""
    msg = fcw_msg.Outcomes()
    msg.header.frame_id = frame_id
    _stamp(msg.header, stamp)
    msg.case_id = case_id
    msg.scenario = scenario
    msg.weight = float(weight)
    msg.valid = bool(valid)
    msg.error = error
    msg.fov_deg = array.array('d', [r.fov_deg for r in records])
    msg.trigger_ttc_s = array.array('d', [r.trigger_ttc_s for r in records])
    msg.reaction_s = array.array('d', [r.reaction_s for r in records])
    msg.outcome = [r.outcome for r in records]
    msg.reason = [r.reason for r in records]
    msg.has_warning_time = [r.warning_time_s is not None for r in records]
    msg.warning_time = array.array('d', [0.0 if r.warning_time_s is None else r.warning_time_s
                                         for r in records])
    msg.has_brake_time = [r.brake_time_s is not None for r in records]
    msg.brake_time = array.array('d', [0.0 if r.brake_time_s is None else r.brake_time_s
                                       for r in records])
    msg.original_impact_speed = array.array('d', [r.original_impact_speed_mps for r in records])
    msg.impact_speed = array.array('d', [r.impact_speed_mps for r in records])
    msg.speed_reduction = array.array('d', [r.speed_reduction_mps for r in records])
    msg.probability = array.array('d', [float(getattr(r, 'probability', 1.0)) for r in records])
    msg.brake_source = [getattr(r, 'brake_source', '') or
                        ('' if r.brake_time_s is None else 'driver') for r in records]
    msg.reaction_model = [str(getattr(r, 'reaction_model', 'fixed')) for r in records]
    msg.grid_keys = list(grid_keys)
    msg.grid_values = (_flat_rows(grid_keys, [tuple(getattr(r, 'grid_values', ()))
                                              for r in records], len(records))
                       if grid_keys else [])
    return msg
