# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""How the stream nodes' messages travel: one interface, two transports.

A node gets a :class:`Port` (its name on the bus) and uses ``publisher(topic, type, qos)``
and ``subscribe(topic, type, callback, qos)``; the same node classes run on either:

- :class:`DirectBus`: in one process with only the project's nodes, each published message
  object is handed to the callbacks of its topic's subscribers, in publication order, from
  one FIFO queue (:meth:`DirectBus.spin_until` drains it). Deterministic, no copies, no DDS.
- :class:`RosBus`: every node is an rclpy node on one executor; messages go over DDS, so
  nodes in other processes (``--external``) take part. The player's lockstep makes the
  outcomes independent of the delivery order.

Both call the ``taps`` with ``(topic, message)`` for every message one of their nodes
publishes (:class:`DirectBus`) or every message of a recorded topic (:class:`RosBus`, through
subscriptions of its own): the recording of the run.
"""

from __future__ import annotations

from collections import defaultdict, deque
from collections.abc import Callable
import time
from typing import Any, Protocol

__all__ = ['Bus', 'DirectBus', 'Port', 'RosBus', 'Tap']

Callback = Callable[[Any], None]
Publish = Callable[[Any], None]
Tap = Callable[[str, Any], None]


class Port(Protocol):
    """What a node sees of the transport."""

    def publisher(self, topic: str, msg_type: Any, qos: Any) -> Publish:
        """A function publishing one message on ``topic``."""
        ...

    def subscribe(self, topic: str, msg_type: Any, callback: Callback, qos: Any) -> None:
        """Call ``callback(message)`` for every message on ``topic``."""
        ...


class Bus(Protocol):
    """A transport: ports for the nodes, and the spinning the lockstep waits with."""

    def port(self, name: str) -> Port:
        """The port of the node ``name``."""
        ...

    def spin_until(self, done: Callable[[], bool], timeout_s: float) -> bool:
        """Deliver messages until ``done()`` or ``timeout_s`` of wall time; ``done()``."""
        ...

    def close(self) -> None:
        """Release the transport's resources."""
        ...


class DirectBus:
    """In-process delivery of the message objects (see the module docstring)."""

    def __init__(self) -> None:
        self._subscribers: dict[str, list[Callback]] = defaultdict(list)
        self._latched: dict[str, Any] = {}
        self._latching: set[str] = set()
        self._queue: deque[tuple[str, Any]] = deque()
        self.taps: list[Tap] = []

    def port(self, name: str) -> DirectBus:
        return self

    def publisher(self, topic: str, msg_type: Any, qos: Any) -> Publish:
        if _latched(qos):
            self._latching.add(topic)
        return _DirectPublisher(self._queue, topic)

    def subscribe(self, topic: str, msg_type: Any, callback: Callback, qos: Any) -> None:
        self._subscribers[topic].append(callback)
        if topic in self._latched:      # transient-local: a late subscriber gets the last one
            self._queue.append((topic, self._latched[topic]))

    def spin_until(self, done: Callable[[], bool], timeout_s: float) -> bool:
        queue = self._queue
        subscribers = self._subscribers
        taps = self.taps
        while queue:
            topic, msg = queue.popleft()
            if topic in self._latching:
                self._latched[topic] = msg
            for tap in taps:
                tap(topic, msg)
            for callback in subscribers.get(topic, ()):
                callback(msg)
        return done()

    def close(self) -> None:
        self._queue.clear()


class _DirectPublisher:
    """Publishing on a :class:`DirectBus` (an object, not a closure, so that a copied bus
    gets its own)."""

    __slots__ = ('queue', 'topic')

    def __init__(self, queue: deque[tuple[str, Any]], topic: str):
        self.queue = queue
        self.topic = topic

    def __call__(self, msg: Any) -> None:
        self.queue.append((self.topic, msg))


def _latched(qos: Any) -> bool:
    from rclpy.qos import DurabilityPolicy  # noqa: PLC0415

    return getattr(qos, 'durability', None) == DurabilityPolicy.TRANSIENT_LOCAL


class _RosPort:
    def __init__(self, node: Any, bus: RosBus):
        self._node = node
        self._bus = bus

    def publisher(self, topic: str, msg_type: Any, qos: Any) -> Publish:
        pub = self._node.create_publisher(msg_type, topic, qos)
        self._bus.publishers.append((topic, pub))
        publish: Publish = pub.publish
        return publish

    def subscribe(self, topic: str, msg_type: Any, callback: Callback, qos: Any) -> None:
        sub = self._node.create_subscription(msg_type, topic, callback, qos)
        self._bus.subscriptions.append((topic, sub))

    def subscribe_raw(self, topic: str, msg_type: Any, callback: Callable[[bytes], None],
                      qos: Any) -> None:
        """Call ``callback(cdr_bytes)`` for every message on ``topic`` (not deserialised)."""
        sub = self._node.create_subscription(msg_type, topic, callback, qos, raw=True)
        self._bus.subscriptions.append((topic, sub))


class RosBus:
    """Every node an rclpy node in one context and executor; messages over DDS.

    :param prefix: node names are ``prefix + name``
    :param record: topic -> message type of the topics whose messages go to the taps
        (through subscriptions of a recorder node)
    """

    def __init__(self, *, prefix: str = 'stream_', record: dict[str, Any] | None = None,
                 args: list[str] | None = None):
        import rclpy  # noqa: PLC0415
        from rclpy.context import Context  # noqa: PLC0415

        self._rclpy = rclpy
        self.context = Context()
        rclpy.init(context=self.context, args=args)
        # rclpy's EventsExecutor: a callback per message without rebuilding a wait set
        # (about ten times the SingleThreadedExecutor's rate here)
        from rclpy.experimental import EventsExecutor  # noqa: PLC0415

        self.executor = EventsExecutor(context=self.context)
        self._prefix = prefix
        self._nodes: dict[str, Any] = {}
        self.publishers: list[tuple[str, Any]] = []
        self.subscriptions: list[tuple[str, Any]] = []
        self.taps: list[Tap] = []
        if record:
            recorder = self.port('recorder')
            for topic, (msg_type, qos) in record.items():
                recorder.subscribe(topic, msg_type, self._tap_of(topic), qos)

    def _tap_of(self, topic: str) -> Callback:
        def tap(msg: Any) -> None:
            for each in self.taps:
                each(topic, msg)
        return tap

    def node(self, name: str) -> Any:
        """The rclpy node of ``name`` (created on first use, ``use_sim_time``)."""
        found = self._nodes.get(name)
        if found is None:
            from rclpy.node import Node  # noqa: PLC0415
            from rclpy.parameter import Parameter  # noqa: PLC0415

            found = Node(self._prefix + name, context=self.context, parameter_overrides=[
                Parameter('use_sim_time', Parameter.Type.BOOL, True)])
            self._nodes[name] = found
            self.executor.add_node(found)
        return found

    def port(self, name: str) -> _RosPort:
        return _RosPort(self.node(name), self)

    def spin_until(self, done: Callable[[], bool], timeout_s: float) -> bool:
        deadline = time.monotonic() + timeout_s
        while not done():
            left = deadline - time.monotonic()
            if left <= 0.0:
                return done()
            self.executor.spin_once(timeout_sec=min(left, 0.05))
        return True

    def close(self) -> None:
        for node in self._nodes.values():
            self.executor.remove_node(node)
            node.destroy_node()
        self._nodes.clear()
        self.executor.shutdown()
        self._rclpy.try_shutdown(context=self.context)
