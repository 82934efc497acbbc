# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""One stream stage as a process of its own: ``stream_node STAGE [--ros-args -p ...]``.

``STAGE`` is ``sensor``, ``fcw``, ``driver_model`` or ``evaluator``: the project's stage of
:mod:`fcw_ros.nodes.stream.stages` (or the evaluator of :mod:`fcw_ros.nodes.stream.evaluator`)
as the rclpy node ``stream_STAGE`` (``use_sim_time``), answering on the stream topics over
DDS. Its grid point and model keys are ROS parameters:
``fov_deg`` (default 50), ``trigger_ttc_s`` (2.0), ``reaction_s`` (0.9) and any SPEC-models
key under its K name as a string, e.g. ``-p sensor.latency_s:=0.1`` or
``-p system:=fcw+aeb`` (checked by the core; a bad value is one error naming the key, exit
status 2). Run it beside ``sweep --engine stream --external STAGE`` with the same grid
point (the recipe is in docs/stream.md); it answers every run the player streams until it is
stopped (SIGINT). The evaluator, and the fcw stage with ``aeb.trigger btn:X`` (the case's mu
and the arc length to the contact), take each run's case from ``/fcw/stream/scenario``.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
import sys

from fcw_ros.process.exits import add_cli_arguments, run_main

__all__ = ['main']

_DEFAULTS = {'fov_deg': 50.0, 'trigger_ttc_s': 2.0, 'reaction_s': 0.9}


def _main(argv: list[str]) -> int:
    from rclpy.utilities import remove_ros_args  # noqa: PLC0415

    plain = remove_ros_args(['stream_node', *argv])[1:]
    from fcw_ros.nodes.stream import topics as tp  # noqa: PLC0415

    parser = argparse.ArgumentParser(
        prog='stream_node', description=__doc__.split('\n\n')[1].replace('\n', ' '),
        epilog='parameters: --ros-args -p fov_deg:=50.0 -p trigger_ttc_s:=2.0 '
               '-p reaction_s:=0.9 -p sensor.latency_s:=0.1 ...')
    parser.add_argument('stage', choices=tp.EXTERNAL, help='the stage this process answers')
    add_cli_arguments(parser)
    stage_name = parser.parse_args(plain).stage
    import rclpy  # noqa: PLC0415
    from rclpy.executors import ExternalShutdownException  # noqa: PLC0415

    from fcw_ros.core.errors import ParameterError  # noqa: PLC0415
    from fcw_ros.core.models.keys import KEYS, PAPER, parse_value  # noqa: PLC0415
    from fcw_ros.nodes.stream.evaluator import EvaluatorProcess  # noqa: PLC0415
    from fcw_ros.nodes.stream.loop import STAGE_CLASSES  # noqa: PLC0415
    from fcw_ros.nodes.stream.stages import FcwStage, StageSettings  # noqa: PLC0415
    from fcw_ros.nodes.stream.transport import RosBus  # noqa: PLC0415

    bus = RosBus(prefix='stream_', args=['stream_node', *argv])
    try:
        node = bus.node(stage_name)
        values = {name: node.declare_parameter(name, default).value
                  for name, default in _DEFAULTS.items()}
        keys = {}
        for key in KEYS:
            if node.has_parameter(key.name):
                continue
            raw = node.declare_parameter(key.name, '').value
            if raw not in ('', None):
                try:
                    keys[key.name] = parse_value(key.name, str(raw))
                except ParameterError as exc:
                    print(f'stream_node: error: {exc}', file=sys.stderr)
                    return 2
        settings = StageSettings(PAPER.replace(keys), float(values['fov_deg']),
                                 float(values['trigger_ttc_s']), float(values['reaction_s']))
        def report(text: str) -> None:
            node.get_logger().warning(text)

        port = bus.port(stage_name)
        if stage_name == tp.EVALUATOR:
            EvaluatorProcess(port, settings, report)
        else:
            stage = STAGE_CLASSES[stage_name](port, report, settings)
            if stage_name == 'fcw' and FcwStage.needs_case(settings.config):
                stage.use_scenarios(port)   # the case's mu and arc length (M10)
        topic = tp.ANSWER_TOPICS.get(stage_name, tp.OUTCOME)
        node.get_logger().info(f'{stage_name} answering on {topic} '
                               f'(FOV {settings.fov_deg:g}, trigger {settings.trigger_ttc_s:g},'
                               f' reaction {settings.reaction_s:g}, keys {keys or "paper"})')
        try:
            while bus.context.ok():
                bus.executor.spin_once(timeout_sec=0.1)
        except (KeyboardInterrupt, ExternalShutdownException):
            pass
    finally:
        bus.close()
    del rclpy
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Run one stream stage (see the module docstring)."""
    return run_main('stream_node', _main, argv)


if __name__ == '__main__':
    raise SystemExit(main())
