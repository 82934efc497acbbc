# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``sensor`` node: per scenario, the detection series of every configured FOV.

Subscribes to ``/fcw/scenario`` (serialised; decoded by the process-wide
:data:`~fcw_ros.io.messages.SHARED_SCENARIO_DECODER`) and publishes one
``fcw_msgs/Detections`` per case on ``/fcw/detections`` (SPEC.md section 2), computed by
:func:`fcw_ros.core.sensor.detect_many` (the line of sight once for all FOVs); with
``sensor.confirm_frames`` N > 1, ``detected`` is :func:`fcw_ros.core.sensor.confirmed`
(SPEC-models M1), and ``sensor.latency_s`` travels in the series to the fcw node. A malformed
scenario is logged with its case id and field, and skipped.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from fcw_msgs.msg import Detections, Scenario
from fcw_ros.core.models.pipeline import sensor_detections
from fcw_ros.core.params import check_fov, PAPER_GRID
from fcw_ros.io.bag import DETECTIONS_TOPIC, SCENARIO_TOPIC
from fcw_ros.io.messages import encode_detections, SHARED_SCENARIO_DECODER
from fcw_ros.nodes.interface import NodeInterface
from fcw_ros.nodes.model_keys import axis_points, GRID_PARAM, model_config, model_key_params
from fcw_ros.nodes.parameters import (
    float_list,
    FRAME_ID_PARAM,
    Param,
    QOS_DEPTH_PARAM,
    ValidatedNode,
)
from fcw_ros.nodes.qos import pipeline_qos
from fcw_ros.nodes.run import run_node

__all__ = ['INTERFACE', 'SENSOR_PARAMS', 'SensorNode', 'main']


SENSOR_PARAMS = (
    Param('fovs_deg', list(PAPER_GRID.fovs_deg),
          'Half-angles of the detection cone (deg), one detection series each: 50 means a '
          '100 deg cone.', check=lambda v: float_list('fovs_deg', v, check_fov),
          constraints='each in (0, 180], no duplicates'),
    *model_key_params('sensor.range_m', 'sensor.mount_x', 'sensor.mount_y',
                      'sensor.visibility', 'sensor.latency_s', 'sensor.confirm_frames'),
    GRID_PARAM,
    FRAME_ID_PARAM,
    QOS_DEPTH_PARAM,
)

#: The SPEC-models keys of the sensor node.
SENSOR_KEYS = ('sensor.range_m', 'sensor.mount_x', 'sensor.mount_y', 'sensor.visibility',
               'sensor.latency_s', 'sensor.confirm_frames')
#: Detections fields of the keys (encode_detections keywords).
_COLUMNS = {'sensor.range_m': 'range_m', 'sensor.mount_x': 'mount_x',
            'sensor.mount_y': 'mount_y', 'sensor.visibility': 'visibility',
            'sensor.confirm_frames': 'confirm_frames', 'sensor.latency_s': 'latency_s'}

INTERFACE = NodeInterface(
    'sensor',
    'per scenario, the detection series of every configured FOV (SPEC.md section 2): whether '
    'the cyclist is in range, in the cone and in sight at every sample, computed by the core.',
    subscribes=((SCENARIO_TOPIC, 'fcw_msgs/msg/Scenario'),),
    publishes=((DETECTIONS_TOPIC, 'fcw_msgs/msg/Detections'),),
    params=SENSOR_PARAMS, config='config/sensor.yaml', example='sensor.range_m:=80.0')


class SensorNode(ValidatedNode):
    """Scenario in, detection series (one per FOV) out.

    :param node_name: node name (default ``sensor``)
    :param kwargs: passed to :class:`rclpy.node.Node` (``context``, ``parameter_overrides``)
    """

    def __init__(self, node_name: str = 'sensor', **kwargs: Any):
        super().__init__(node_name, SENSOR_PARAMS, **kwargs)
        qos = pipeline_qos(self.p['qos_depth'])
        self.publisher = self.create_publisher(Detections, DETECTIONS_TOPIC, qos)
        self.subscription = self.create_subscription(Scenario, SCENARIO_TOPIC,
                                                     self.on_scenario, qos, raw=True)
        self.cases_done = 0
        self.skipped: list[str] = []

    @property
    def fovs_deg(self) -> Sequence[float]:
        return self.p['fovs_deg']

    def on_scenario(self, raw: bytes) -> None:
        """Detect the cyclist in one (serialised) scenario and publish the series."""
        decoded = SHARED_SCENARIO_DECODER.decode(raw, source=SCENARIO_TOPIC)
        case = decoded.case
        if case is None:
            assert decoded.error is not None
            self.get_logger().error(f'skipping malformed scenario: {decoded.error}')
            self.skipped.append(decoded.error.case_id)
            return
        p = self.p
        keys, points = axis_points(p['grid'], SENSOR_KEYS)
        series: list[Any] = []
        columns: dict[str, list[Any]] = {name: [] for name in _COLUMNS.values()}
        rows: list[tuple[str, ...]] = []
        for texts, point in points:   # one sensor setting per point of its grid axes
            values = {key: point.get(key, p[key]) for key in SENSOR_KEYS}
            found = sensor_detections(case, model_config(values), p['fovs_deg'])
            series += found
            rows += [texts] * len(found)
            for key, name in _COLUMNS.items():
                columns[name] += [values[key]] * len(found)
        self.publisher.publish(encode_detections(
            case.case_id, case.t, series, grid_keys=keys, grid_values=rows if keys else None,
            stamp=self.stamp_pair(), frame_id=p['frame_id'], **columns))
        self.cases_done += 1


def main(argv: Sequence[str] | None = None) -> int:
    """Run the sensor node (``ros2 run fcw_ros sensor [--ros-args ...]``)."""
    return run_node(SensorNode, argv, interface=INTERFACE)


if __name__ == '__main__':
    raise SystemExit(main())
