# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``fcw`` node: per detection series and trigger TTC, the warning (or none).

Subscribes to ``/fcw/detections`` and publishes one ``fcw_msgs/Warnings`` per case on
``/fcw/warnings`` (SPEC.md section 3): for every FOV of the detections and every
configured trigger TTC (FOV outer, trigger inner), :func:`fcw_ros.core.fcw.warn_many` (equal
to :func:`~fcw_ros.core.fcw.warn` per trigger) gives the warning time and the delay caused by
occlusion or the cone.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fcw_msgs.msg import Detections, Warnings
from fcw_ros.core.case import Case
from fcw_ros.core.errors import CaseError
from fcw_ros.core.fcw import TIME_DECIMALS, warn_many, Warning
from fcw_ros.core.params import check_trigger, PAPER_GRID
from fcw_ros.io.bag import DETECTIONS_TOPIC, SCENARIO_TOPIC, WARNINGS_TOPIC
from fcw_ros.io.messages import decode_detections, detected_from_msg, encode_warnings
from fcw_ros.nodes.interface import NodeInterface
from fcw_ros.nodes.joining import CaseJoiningNode
from fcw_ros.nodes.model_keys import axis_points, GRID_PARAM, model_config, model_key_params
from fcw_ros.nodes.parameters import float_list, FRAME_ID_PARAM, Param, QOS_DEPTH_PARAM
from fcw_ros.nodes.run import run_node

__all__ = ['FCW_PARAMS', 'FcwNode', 'INTERFACE', 'main']

FCW_PARAMS = (
    Param('triggers_s', list(PAPER_GRID.triggers_s),
          'Trigger times to collision T (s): the warning is due at t = -T, or later if the '
          'cyclist is not detected then.',
          check=lambda v: float_list('triggers_s', v, check_trigger),
          constraints='each > 0, no duplicates'),
    *model_key_params('fcw.ttc', 'fcw.horizon_s', 'system', 'aeb.trigger_ttc_s',
                      'aeb.latency_s', 'aeb.trigger', 'brake.decel_mps2'),
    GRID_PARAM,
    FRAME_ID_PARAM,
    QOS_DEPTH_PARAM,
)

#: The SPEC-models keys of the fcw node.
FCW_KEYS = ('fcw.ttc', 'fcw.horizon_s', 'system', 'aeb.trigger_ttc_s', 'aeb.latency_s',
            'aeb.trigger')
#: Also the fcw node's when the AEB may decide on the brake threat number: its a_max
#: (SPEC-models-2 M10). An axis of it is then expanded here, and taken from the row by the
#: driver_model node.
BTN_KEYS = ('brake.decel_mps2',)

INTERFACE = NodeInterface(
    'fcw',
    'per detection series and trigger TTC, the forward collision warning (SPEC.md section 3): '
    'its time, or none, and the delay caused by occlusion or the cone.',
    subscribes=((DETECTIONS_TOPIC, 'fcw_msgs/msg/Detections'),
                (SCENARIO_TOPIC, 'fcw_msgs/msg/Scenario, for the estimated TTC and latency')),
    publishes=((WARNINGS_TOPIC, 'fcw_msgs/msg/Warnings'),),
    params=FCW_PARAMS, example='triggers_s:="[2.0, 2.6]"')


class FcwNode(CaseJoiningNode):
    """Detections in, warnings (one per FOV and trigger TTC) out.

    With the paper's TTC and no sensor latency the warnings come from the detections alone
    (:func:`fcw_ros.core.fcw.warn_many`, SPEC 3). Otherwise (``fcw.ttc = estimated`` or a
    ``sensor.latency_s`` in the detections) the decision is the core's
    :func:`fcw_ros.core.models.pipeline.decide` (SPEC-models M1, M2), which needs the case:
    the node then joins each detections message with its scenario by case id.

    :param node_name: node name (default ``fcw``)
    :param kwargs: passed to :class:`rclpy.node.Node`
    """

    def __init__(self, node_name: str = 'fcw', **kwargs: Any):
        super().__init__(node_name, FCW_PARAMS, **kwargs)
        self._connect(('detections', Detections, DETECTIONS_TOPIC, self.on_detections),
                      (Warnings, WARNINGS_TOPIC))

    def _keys(self) -> tuple[str, ...]:
        """The keys this node expands: :data:`FCW_KEYS`, and :data:`BTN_KEYS` when some
        value of ``aeb.trigger`` (set or an axis) is a brake threat number."""
        values = [self.p['aeb.trigger'], *(v for name, axis in self.p['grid']
                                           if name == 'aeb.trigger' for v in axis)]
        return FCW_KEYS + (BTN_KEYS if any(v != 'ttc' for v in values) else ())

    def _paper_ttc(self) -> bool:
        """The paper's FCW alone: ideal TTC, no AEB (and no axes of these keys)."""
        return bool(self.p['fcw.ttc'] == 'ideal' and self.p['system'] == 'fcw')

    def on_detections(self, raw: bytes) -> None:
        """Warn for every FOV x trigger of one (serialised) detections message and publish."""
        try:
            msg = decode_detections(raw)
            t, series = detected_from_msg(msg)
        except (CaseError, ValueError) as exc:
            self.get_logger().error(f'skipping malformed detections: {exc}')
            return
        latency = {float(ser.latency_s) for ser in msg.series}
        keys, _ = axis_points(self.p['grid'], self._keys())
        answered = self._paper_ttc() and latency <= {0.0} and not keys
        if answered:   # SPEC 3 from the detections alone; the case is not needed
            triggers = self.p['triggers_s']
            warnings = [(fov, warning) for fov, detected in series
                        for warning in warn_many(t, detected, triggers)]
            sensor_keys = [str(k) for k in msg.grid_keys]
            rows = [tuple(str(v) for v in ser.grid_values) for ser in msg.series
                    for _ in triggers] if sensor_keys else None
            self.publisher.publish(encode_warnings(msg.case_id, warnings,
                                                   grid_keys=sensor_keys, grid_values=rows,
                                                   stamp=self.stamp_pair(),
                                                   frame_id=self.p['frame_id']))
            self.cases_done += 1
        # joined either way, so that the scenario kept for it is let go when both are in
        self._join(str(msg.case_id), 'detections', (msg, series, answered))

    def _join(self, case_id: str, part: str, value: Any) -> None:
        parts = self._pending.add(case_id, part, value)
        if parts is not None:
            msg, series, answered = parts['detections']
            if not answered:
                self._decide(parts['case'], msg, series)

    def _decide(self, case: Case, msg: Any, series: list[tuple[float, Any]]) -> None:
        """SPEC-models M1 to M3 decisions of every series at every trigger: the core's
        decision stage, :func:`~fcw_ros.core.models.pipeline.fcw_decisions` (the FCW
        decision, none when ``system`` is ``aeb``, and with an AEB its onset, beside each
        entry). ``reason`` is
        why nobody brakes from a decision: the FCW's, or the AEB's for ``system = aeb``.
        """
        from fcw_ros.core.models.pipeline import (  # noqa: PLC0415
            CaseWork,
            fcw_decisions,
            ttc_limit,
        )

        p = self.p
        triggers = list(p['triggers_s'])
        names = self._keys()
        keys, points = axis_points(p['grid'], names)
        work = CaseWork(case)   # the TTC of each model, once per case
        sensor_keys = tuple(str(k) for k in msg.grid_keys)
        warnings, reasons, aeb_times, systems, rows = [], [], [], [], []
        for ser, (fov, detected) in zip(msg.series, series, strict=True):
            sensor_row = tuple(str(v) for v in ser.grid_values)
            for texts, point in points:   # one FCW / AEB setting per point of its axes
                config = model_config({**{key: p[key] for key in names}, **point,
                                        'sensor.latency_s': float(ser.latency_s)})
                ttc = work.ttc_of(config, ttc_limit(config, triggers))
                decisions, aeb = fcw_decisions(case, config, detected, triggers, ttc)
                for trigger, decision in zip(triggers, decisions, strict=True):
                    t_w = None if decision is None else decision.time_s
                    delay = None if t_w is None else round(t_w + trigger, TIME_DECIMALS)
                    warnings.append((fov, Warning(trigger, t_w, delay)))
                    reasons.append(decision.reason if decision is not None else
                                   aeb.reason if aeb is not None else '')
                    aeb_times.append(None if aeb is None else aeb.time_s)
                    systems.append(config.system)
                    rows.append(sensor_row + texts)
        all_keys = sensor_keys + keys
        self.publisher.publish(encode_warnings(
            case.case_id, warnings, reason=reasons, system=systems, aeb_brake_time=aeb_times,
            grid_keys=all_keys, grid_values=rows if all_keys else None,
            stamp=self.stamp_pair(), frame_id=p['frame_id']))
        self.cases_done += 1


def main(argv: Sequence[str] | None = None) -> int:
    """Run the fcw node (``ros2 run fcw_ros fcw [--ros-args ...]``)."""
    return run_node(FcwNode, argv, interface=INTERFACE)


if __name__ == '__main__':
    raise SystemExit(main())
