# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The rate of a topic: ``ros2 topic hz`` for a machine without ros2cli.

``ros2`` (ros2cli) is not on PyPI, so the project's venv has no ``ros2 topic hz``. This
module subscribes to one topic (its type found on the ROS graph, or given with ``--type``),
takes every message as it arrives, without deserialising it, and once a second prints, as
``ros2 topic hz`` does, the mean rate over the last ``--window`` messages and the minimum,
maximum and standard deviation of the gaps between them, on the wall clock. On a stream run
(``sweep --engine stream``) the rate of ``/fcw/stream/ego`` is the lockstep loop's steps per
second. Where ROS 2 is installed, ``ros2 topic hz /fcw/stream/ego`` shows the same.

Usage::

    python -m fcw_ros.report.topic_hz /fcw/stream/ego [--window 10000] [--duration S]

The subscription is best effort (as ``ros2 topic hz``'s default sensor-data QoS), so it
never holds a reliable publisher back; under a heavy load it may miss messages, and then
shows a lower rate.
"""

from __future__ import annotations

import argparse
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass
import importlib
import itertools
import math
import sys
import time
from typing import Any

__all__ = ['RateFigures', 'main', 'rate_figures']

#: Messages the statistics are taken over by default (ros2 topic hz's default window).
DEFAULT_WINDOW = 10000


@dataclass(frozen=True)
class RateFigures:
    """The rate of the messages in a window.

    :param rate_hz: messages per second: (count - 1) / (last - first arrival)
    :param min_s: the shortest gap between two arrivals
    :param max_s: the longest gap
    :param std_s: the standard deviation of the gaps (population)
    :param window: messages in the window
    """

    rate_hz: float
    min_s: float
    max_s: float
    std_s: float
    window: int

    def text(self) -> str:
        """As ``ros2 topic hz`` prints it."""
        return (f'average rate: {self.rate_hz:.3f}\n\tmin: {self.min_s:.3f}s max: '
                f'{self.max_s:.3f}s std dev: {self.std_s:.5f}s window: {self.window}')


def rate_figures(arrivals: Sequence[float]) -> RateFigures | None:
    """The figures of the arrival times ``arrivals`` (s, increasing); None for fewer than
    two."""
    if len(arrivals) < 2:
        return None
    gaps = [b - a for a, b in itertools.pairwise(arrivals)]
    span = arrivals[-1] - arrivals[0]
    mean = span / len(gaps)
    std = math.sqrt(sum((g - mean) ** 2 for g in gaps) / len(gaps))
    return RateFigures(len(gaps) / span if span > 0 else math.inf, min(gaps), max(gaps), std,
                       len(arrivals))


def _message_class(type_name: str) -> Any:
    package, _, name = type_name.replace('/msg/', '/').partition('/')
    return getattr(importlib.import_module(f'{package}.msg'), name)


def _find_type(node: Any, executor: Any, topic: str, timeout_s: float) -> str | None:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        for name, types in node.get_topic_names_and_types():
            if name == topic and types:
                return str(types[0])
        executor.spin_once(timeout_sec=0.1)
    return None


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='python -m fcw_ros.report.topic_hz',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('topic', help='the topic, e.g. /fcw/stream/ego')
    parser.add_argument('--type', default='', metavar='PKG/msg/NAME',
                        help='its message type (default: as the ROS graph has it)')
    parser.add_argument('--window', type=int, default=DEFAULT_WINDOW, metavar='N',
                        help='messages the figures are taken over (default: %(default)s)')
    parser.add_argument('--duration', type=float, default=None, metavar='S',
                        help='stop after S seconds of wall time (default: until Ctrl-C)')
    parser.add_argument('--wait-s', type=float, default=30.0, metavar='S',
                        help='how long to wait for the topic to appear (default: %(default)s)')
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Print the topic's rate once a second (see the module docstring); 0, or 1 when the
    topic did not appear within ``--wait-s``."""
    args = _parser().parse_args(argv)
    if args.window < 2:
        _parser().error('--window must be >= 2')
    import rclpy  # noqa: PLC0415
    from rclpy.context import Context  # noqa: PLC0415
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor  # noqa: PLC0415
    from rclpy.qos import qos_profile_sensor_data  # noqa: PLC0415

    context = Context()
    rclpy.init(context=context)
    node = rclpy.create_node('topic_hz', context=context)
    executor = SingleThreadedExecutor(context=context)
    executor.add_node(node)
    arrivals: deque[float] = deque(maxlen=args.window)
    try:
        type_name = args.type or _find_type(node, executor, args.topic, args.wait_s)
        if not type_name:
            print(f'topic_hz: error: topic {args.topic!r} did not appear within '
                  f'{args.wait_s:g} s', file=sys.stderr)
            return 1

        def arrived(_: bytes) -> None:
            arrivals.append(time.monotonic())

        node.create_subscription(_message_class(type_name), args.topic, arrived,
                                 qos_profile_sensor_data, raw=True)
        print(f'subscribed to [{args.topic}] ({type_name})', flush=True)
        start = time.monotonic()
        shown, last = start, -1.0
        while args.duration is None or time.monotonic() - start < args.duration:
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() - shown >= 1.0:
                shown = time.monotonic()
                newest = arrivals[-1] if arrivals else -1.0
                figures = rate_figures(list(arrivals)) if newest != last else None
                last = newest
                print(figures.text() if figures else 'no new messages', flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown()
        rclpy.try_shutdown(context=context)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
