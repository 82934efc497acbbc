# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""MCAP bags of the /fcw topics in rosbag2 layout (a directory with ``metadata.yaml``).

Writing uses ``rosbags`` (:class:`rosbags.rosbag2.Writer` with the MCAP storage plugin);
every connection carries the full ``ros2msg`` definition of its type (``fcw_msgs`` from
the project's .msg files on top of the ROS 2 Jazzy standard types), so any MCAP or
rosbag2 tool can decode the bag without the project installed.

Reading accepts a rosbag2 directory or a bare ``.mcap`` file; messages are decoded
with the definitions embedded in the bag (falling back to the project's), without
rclpy. :func:`read_scenarios` turns the scenario topic back into validated cases.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass
import functools
import os
from pathlib import Path
import sys
from typing import Any, Literal

from rosbags.interfaces import (
    Qos,
    QosDurability,
    QosHistory,
    QosLiveliness,
    QosReliability,
    QosTime,
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_types_from_msg, get_typestore, Stores
from rosbags.typesys.store import Typestore

from fcw_ros.core.case import Case
from fcw_ros.core.errors import CaseError, FcwError, FormatError

__all__ = [
    'BRAKE_COMMANDS_TOPIC',
    'DETECTIONS_TOPIC',
    'FCW_TOPICS',
    'OUTCOMES_TOPIC',
    'SCENARIO_TOPIC',
    'WARNINGS_TOPIC',
    'BagMessage',
    'BagRecorder',
    'fcw_typestore',
    'iter_bag_messages',
    'msg_definition_dir',
    'read_outcomes',
    'read_scenarios',
    'write_scenario_bag',
]

SCENARIO_TOPIC = '/fcw/scenario'
DETECTIONS_TOPIC = '/fcw/detections'
WARNINGS_TOPIC = '/fcw/warnings'
BRAKE_COMMANDS_TOPIC = '/fcw/brake_commands'
OUTCOMES_TOPIC = '/fcw/outcomes'
FCW_TOPICS: Mapping[str, str] = {
    SCENARIO_TOPIC: 'fcw_msgs/msg/Scenario',
    DETECTIONS_TOPIC: 'fcw_msgs/msg/Detections',
    WARNINGS_TOPIC: 'fcw_msgs/msg/Warnings',
    BRAKE_COMMANDS_TOPIC: 'fcw_msgs/msg/BrakeCommands',
    OUTCOMES_TOPIC: 'fcw_msgs/msg/Outcomes',
}
"""Every topic of the node graph and its message type."""

BAG_VERSION: Literal[8] = 8
"""rosbag2 metadata version written: 8 is what ROS 2 Jazzy's rosbag2 reads and writes."""


# --------------------------------------------------------------------------- type store

def _candidate_msg_dirs() -> list[Path]:
    dirs = []
    env = os.environ.get('FCW_MSGS_MSG_DIR')
    if env:
        dirs.append(Path(env))
    try:
        import fcw_msgs  # noqa: PLC0415 (optional: only to locate its share directory)
        # <prefix>/lib/pythonX.Y/site-packages/fcw_msgs -> <prefix>/share/fcw_msgs/msg
        dirs.append(Path(fcw_msgs.__file__).resolve().parents[4] / 'share' / 'fcw_msgs' / 'msg')
    except ImportError:
        pass
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix:
            dirs.append(Path(prefix) / 'share' / 'fcw_msgs' / 'msg')
    dirs.append(Path(sys.prefix) / 'share' / 'fcw_msgs' / 'msg')
    dirs.append(Path(sys.prefix) / 'share' / 'fcw_ros' / 'msg')
    dirs.append(Path(__file__).resolve().parents[2] / 'msg_defs' / 'msg')
    return dirs


def msg_definition_dir() -> Path:
    """The directory of the ``fcw_msgs`` .msg files used for bag definitions.

    Looked up in order: ``$FCW_MSGS_MSG_DIR``, the share directory of the installed
    ``fcw_msgs`` (so definitions match the compiled type support), ``$AMENT_PREFIX_PATH``,
    the Python prefix, and the source tree's ``msg_defs/msg``.

    :raises FormatError: when none holds ``Scenario.msg``
    """
    candidates = _candidate_msg_dirs()
    for directory in candidates:
        if (directory / 'Scenario.msg').is_file():
            return directory
    raise FormatError('fcw_msgs', 'no directory with the .msg definitions found (looked in '
                      + ', '.join(str(d) for d in candidates) + ')')


@functools.lru_cache(maxsize=1)
def fcw_typestore() -> Typestore:
    """The ROS 2 Jazzy type store with the ``fcw_msgs`` types registered."""
    store = get_typestore(Stores.ROS2_JAZZY)
    directory = msg_definition_dir()
    types: dict[str, Any] = {}
    for path in sorted(directory.glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(encoding='utf-8'),
                                        f'fcw_msgs/msg/{path.stem}'))
    store.register(types)
    return store


def reliable_qos(depth: int) -> Qos:
    """The offered QoS recorded for a topic: reliable, volatile, keep the last ``depth``."""
    zero = QosTime(0, 0)
    return Qos(QosHistory.KEEP_LAST, depth, QosReliability.RELIABLE, QosDurability.VOLATILE,
               zero, zero, QosLiveliness.AUTOMATIC, zero, False)


# --------------------------------------------------------------------------- writing

class BagRecorder:
    """An MCAP bag in rosbag2 layout, written one serialised (CDR) message at a time.

    The directory must not exist yet. :meth:`close` finalises the file (MCAP summary,
    ``metadata.yaml``); it is idempotent, and a bag that was never closed is not readable,
    so owners close it on shutdown and on SIGINT.

    :param path: the bag directory to create (it holds ``<name>.mcap`` and ``metadata.yaml``)
    :param topics: topic -> message type (``pkg/msg/Name``) of every connection
    :param typestore: where the definitions come from (default :func:`fcw_typestore`)
    :param qos_depth: history depth recorded in the offered QoS profiles
    :param custom_data: string key/values stored in ``metadata.yaml``
    """

    def __init__(self, path: str | os.PathLike[str], topics: Mapping[str, str] = FCW_TOPICS,
                 *, typestore: Typestore | None = None, qos_depth: int = 1000,
                 custom_data: Mapping[str, str] | None = None):
        self.path = Path(path)
        store = typestore or fcw_typestore()
        self._writer: Writer | None = Writer(self.path, version=BAG_VERSION,
                                             storage_plugin=StoragePlugin.MCAP)
        for key, value in (custom_data or {}).items():
            self._writer.set_custom_data(key, value)
        self._writer.open()
        qos = [reliable_qos(qos_depth)]
        self._connections = {
            topic: self._writer.add_connection(topic, msgtype, typestore=store,
                                               offered_qos_profiles=qos)
            for topic, msgtype in topics.items()
        }
        self.counts: dict[str, int] = {topic: 0 for topic in topics}

    @property
    def mcap_path(self) -> Path:
        """The MCAP file inside the bag directory."""
        return self.path / f'{self.path.name}.mcap'

    @property
    def closed(self) -> bool:
        return self._writer is None

    def write(self, topic: str, data: bytes | memoryview, timestamp_ns: int) -> None:
        """Add one serialised message.

        :param topic: one of the topics given at construction
        :param data: the CDR bytes (e.g. from a raw subscription)
        :param timestamp_ns: receive time (ns)
        :raises FormatError: unknown topic or closed bag
        """
        if self._writer is None:
            raise FormatError(str(self.path), 'bag is closed')
        connection = self._connections.get(topic)
        if connection is None:
            raise FormatError(str(self.path), f'topic {topic!r} is not recorded in this bag')
        self._writer.write(connection, int(timestamp_ns), data)
        self.counts[topic] += 1

    def close(self) -> None:
        """Finalise the bag (idempotent)."""
        writer, self._writer = self._writer, None
        if writer is not None:
            writer.close()

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def write_scenario_bag(path: str | os.PathLike[str], cases: Sequence[Case], *,
                       source: str = '', start_ns: int = 0, period_ns: int = 1_000_000) -> int:
    """Write cases as ``/fcw/scenario`` messages into a new bag (needs rclpy and fcw_msgs).

    :param path: bag directory to create
    :param cases: the cases, published in this order (``index``/``count`` set accordingly)
    :param source: the ``source`` label of every message
    :param start_ns: timestamp of the first message
    :param period_ns: timestamp step between messages
    :returns: the number of messages written
    """
    from rclpy.serialization import serialize_message  # noqa: PLC0415 (rclpy only here)

    from fcw_ros.io.messages import case_to_scenario  # noqa: PLC0415

    with BagRecorder(path, {SCENARIO_TOPIC: FCW_TOPICS[SCENARIO_TOPIC]},
                     custom_data={'fcw_ros.source': source} if source else None) as bag:
        for i, case in enumerate(cases):
            stamp_ns = start_ns + i * period_ns
            msg = case_to_scenario(case, index=i, count=len(cases), source=source)
            msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(stamp_ns, 1_000_000_000)
            bag.write(SCENARIO_TOPIC, serialize_message(msg), stamp_ns)
    return len(cases)


# --------------------------------------------------------------------------- reading

@dataclass(frozen=True)
class BagMessage:
    """One decoded message of a bag."""

    topic: str
    msgtype: str
    timestamp_ns: int
    message: Any


def _typestore_from_defs(defs: Iterable[tuple[str, str, str]]) -> Typestore:
    """Jazzy + fcw types, overridden by the definitions embedded in the bag."""
    store = get_typestore(Stores.ROS2_JAZZY)
    types: dict[str, Any] = {}
    try:
        base = fcw_typestore()
        types.update({name: base.fielddefs[name] for name in base.fielddefs
                      if name.startswith('fcw_msgs/')})
    except FormatError:
        pass
    for msgtype, encoding, text in defs:
        if encoding == 'ros2msg' and text:
            types.update(get_types_from_msg(text, msgtype))
    store.register(types)
    return store


def _iter_rosbag2(path: Path, topics: set[str] | None) -> Iterator[BagMessage]:
    from rosbags.rosbag2 import Reader  # noqa: PLC0415

    with Reader(path) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        if not conns:   # (an empty list would mean every connection to rosbags)
            return
        store = _typestore_from_defs((c.msgtype, 'ros2msg' if c.msgdef.data else '',
                                      c.msgdef.data) for c in conns)
        for conn, timestamp, data in reader.messages(connections=conns):
            yield BagMessage(conn.topic, conn.msgtype, timestamp,
                             store.deserialize_cdr(data, conn.msgtype))


def _iter_mcap(path: Path, topics: set[str] | None) -> Iterator[BagMessage]:
    from mcap.reader import make_reader  # noqa: PLC0415

    with open(path, 'rb') as handle:
        reader = make_reader(handle)
        summary = reader.get_summary()
        schemas = summary.schemas if summary is not None else {}
        if topics is not None and summary is not None and not any(
                channel.topic in topics for channel in summary.channels.values()):
            return
        store = _typestore_from_defs((s.name, s.encoding, s.data.decode('utf-8'))
                                     for s in schemas.values())
        for schema, channel, message in reader.iter_messages(
                topics=sorted(topics) if topics is not None else None, log_time_order=True):
            if schema is None:
                continue
            yield BagMessage(channel.topic, schema.name, message.log_time,
                             store.deserialize_cdr(message.data, schema.name))


def iter_bag_messages(path: str | os.PathLike[str], topics: Iterable[str] | None = None
                      ) -> Iterator[BagMessage]:
    """Decode the messages of a bag (rosbag2 directory or ``.mcap`` file) in time order.

    :param path: a rosbag2 directory (with ``metadata.yaml``) or an MCAP file
    :param topics: only these topics (default: all)
    :raises FormatError: when the path is neither
    """
    path = Path(path)
    wanted = set(topics) if topics is not None else None
    try:
        if path.is_dir():
            if not (path / 'metadata.yaml').is_file():
                mcaps = sorted(path.glob('*.mcap'))
                if len(mcaps) != 1:
                    raise FormatError(str(path), 'not a rosbag2 directory (no metadata.yaml)')
                yield from _iter_mcap(mcaps[0], wanted)
                return
            yield from _iter_rosbag2(path, wanted)
        elif path.is_file():
            yield from _iter_mcap(path, wanted)
        else:
            raise FormatError(str(path), 'no such bag')
    except FcwError:
        raise
    except Exception as exc:
        raise FormatError(str(path), f'cannot read bag: {exc}') from exc


def read_scenarios(path: str | os.PathLike[str], *, topic: str = SCENARIO_TOPIC) -> Any:
    """The cases recorded on the scenario topic of a bag.

    A message that fails validation is reported (case id and field, source
    ``<bag>#<n>``) and skipped; a case id seen before is reported as a duplicate.

    :param path: rosbag2 directory or MCAP file
    :param topic: the scenario topic
    :returns: a :class:`fcw_ros.io.cases.LoadResult` (cases in bag order, errors)
    :raises FormatError: when the bag cannot be read at all
    """
    from fcw_ros.io.cases import LoadResult  # noqa: PLC0415
    from fcw_ros.io.messages import scenario_to_case  # noqa: PLC0415

    result = LoadResult(source=str(path))
    seen: set[str] = set()
    for n, item in enumerate(iter_bag_messages(path, [topic])):
        where = f'{path}#{n}'
        try:
            case = scenario_to_case(item.message, source=where)
        except CaseError as exc:
            result.errors.append(exc)
            continue
        if case.case_id in seen:
            result.errors.append(CaseError(case.case_id, 'case_id', 'duplicate case id in bag',
                                           source=where))
            continue
        seen.add(case.case_id)
        result.cases.append(case)
    return result


def read_outcomes(path: str | os.PathLike[str], *, topic: str = OUTCOMES_TOPIC) -> list[Any]:
    """The outcome records of the valid ``Outcomes`` messages of a bag, in bag order.

    :returns: a list of :class:`fcw_ros.core.evaluate.OutcomeRecord`
    """
    from fcw_ros.io.messages import outcomes_from_msg  # noqa: PLC0415

    records = []
    for item in iter_bag_messages(path, [topic]):
        if item.message.valid:
            records.extend(outcomes_from_msg(item.message))
    return records
