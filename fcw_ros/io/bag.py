# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""MCAP bags of the /fcw topics in rosbag2 layout (a directory with ``metadata.yaml``).

Writing uses ``rosbags`` (:class:`rosbags.rosbag2.Writer` with the MCAP storage plugin);
every connection carries the full ``ros2msg`` definition of its type (``fcw_msgs`` and the
standard types they nest, from the project's field tables of the .msg files), so any MCAP
or rosbag2 tool can decode the bag without the project installed.

Reading accepts a rosbag2 directory or a bare ``.mcap`` file; messages are decoded
with the definitions embedded in the bag (falling back to the project's), without
rclpy. :func:`read_scenarios` turns the scenario topic back into validated cases.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
import contextlib
from dataclasses import dataclass, field
import functools
import os
from pathlib import Path
import queue
import shutil
import threading
from typing import Any, Literal, TYPE_CHECKING
import zlib

from fcw_ros.core.case import Case
from fcw_ros.core.errors import CaseError, FcwError, FormatError
from fcw_ros.core.outputs import output_error
from fcw_ros.io.mcap_scan import add_chunk_crcs, MAGIC, scan_mcap

if TYPE_CHECKING:   # rosbags is imported where a bag is written or read (start-up of the
    # nodes that only name the topics: sensor, fcw, driver_model)
    from rosbags.interfaces import Qos
    from rosbags.rosbag2 import Writer
    from rosbags.typesys.store import Typestore
from fcw_ros.io.msgs import msg_definition_dir
from fcw_ros.io.msgs.schema import fcw_message_types, Field, MsgType

__all__ = [
    'BRAKE_COMMANDS_TOPIC',
    'CHUNK_COMPRESSIONS',
    'DETECTIONS_TOPIC',
    'FCW_TOPICS',
    'OUTCOMES_TOPIC',
    'SCENARIO_TOPIC',
    'WARNINGS_TOPIC',
    'BagContents',
    'BagMessage',
    'BagRecorder',
    'NotConvertibleError',
    'fcw_only_typestore',
    'fcw_typestore',
    'check_new_bag',
    'iter_bag_messages',
    'join_bag_parts',
    'msg_definition_dir',
    'read_bag',
    'read_outcomes',
    'read_scenarios',
    'rosbags_fielddefs',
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

@functools.lru_cache(maxsize=1)
def fcw_typestore() -> Typestore:
    """The ROS 2 Jazzy type store with the ``fcw_msgs`` types registered.

    The ``fcw_msgs`` definitions are converted from the project's field tables
    (:func:`rosbags_fielddefs` of :func:`~fcw_ros.io.msgs.schema.fcw_message_types`, the
    tables the codec is compiled from) rather than parsed a second time by rosbags; rosbags'
    parser gives the same definitions, ``ros2msg`` text and RIHS01 hashes
    (test/io/test_bag_io.py) and stays the fallback for a table the conversion does not
    cover.
    """
    from rosbags.typesys import get_typestore, Stores  # noqa: PLC0415

    defs = _converted_fielddefs()
    if defs is None:
        defs = _parsed_fielddefs()
    store = get_typestore(Stores.ROS2_JAZZY)
    store.register({name: value for name, value in defs.items()
                    if name.startswith('fcw_msgs/')})
    return store


@functools.lru_cache(maxsize=1)
def fcw_only_typestore() -> Typestore:
    """A type store of the ``fcw_msgs`` types and of the standard types they nest only
    (``std_msgs/Header``, ``builtin_interfaces/Time``, ``geometry_msgs/Pose``, ...): what a
    bag of the /fcw topics needs, without rosbags' Jazzy store (0.04 s to build, against
    0.15 s for :func:`fcw_typestore` as it was, with rosbags' .msg parser, at the start of
    every graph worker's bag writer). Its definitions are those of :func:`fcw_typestore`
    (tested); a table the conversion does not cover gets :func:`fcw_typestore` itself.
    """
    from rosbags.typesys import get_typestore, Stores  # noqa: PLC0415

    defs = _converted_fielddefs()
    if defs is None:
        return fcw_typestore()
    store = get_typestore(Stores.EMPTY)
    store.register(defs)
    return store


@functools.lru_cache(maxsize=1)
def _converted_fielddefs() -> dict[str, Any] | None:
    """:func:`rosbags_fielddefs` of the fcw_msgs tables, converted once for both stores;
    None when a table is not convertible."""
    try:
        return rosbags_fielddefs(fcw_message_types())
    except NotConvertibleError:
        return None


def _writer_typestore(msgtypes: Iterable[str]) -> Typestore:
    """:func:`fcw_only_typestore` when it has every one of ``msgtypes``, else
    :func:`fcw_typestore` (the stream engine's bag records standard topics too; the small
    store is then not built)."""
    defs = _converted_fielddefs()
    if defs is not None and all(name in defs for name in msgtypes):
        return fcw_only_typestore()
    return fcw_typestore()


class NotConvertibleError(Exception):
    """A field table that :func:`rosbags_fielddefs` does not convert."""


def rosbags_fielddefs(tables: Iterable[MsgType]) -> dict[str, Any]:
    """The rosbags field definitions (``{name: (constants, fields)}``) of some field
    tables and of every type nested in them.

    :raises NotConvertibleError: for a bounded string or sequence, or ``byte`` / ``char``
        (which rosbags' parser renames)
    """
    from rosbags.typesys.base import Nodetype  # noqa: PLC0415

    out: dict[str, Any] = {}

    def element(item: Field) -> tuple[Any, Any]:
        if item.nested is not None:
            visit(item.nested)
            return (Nodetype.NAME, item.nested.name)
        if item.type in ('byte', 'char'):
            raise NotConvertibleError(item.type)
        return (Nodetype.BASE, (item.type, 0))

    def visit(table: MsgType) -> None:
        if table.name in out:
            return
        fields = []
        for item in table.fields:
            if item.bound is not None:
                raise NotConvertibleError(f'{table.name}.{item.name}')
            kind = element(item)
            if item.sequence:
                kind = (Nodetype.SEQUENCE, (kind, 0))
            elif item.length is not None:
                kind = (Nodetype.ARRAY, (kind, item.length))
            fields.append((item.name, kind))
        out[table.name] = ([(name, type_name, value)
                            for name, type_name, value in table.constants], fields)

    for table in tables:
        visit(table)
    return out


def _parsed_fielddefs() -> dict[str, Any]:
    """The ``fcw_msgs`` types as rosbags' parser reads their .msg files (the fallback of
    :func:`rosbags_fielddefs`; nested standard types by name, from the Jazzy store)."""
    from rosbags.typesys import get_types_from_msg  # noqa: PLC0415

    types: dict[str, Any] = {}
    for path in sorted(msg_definition_dir().glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(encoding='utf-8'),
                                        f'fcw_msgs/msg/{path.stem}'))
    return types


def reliable_qos(depth: int) -> Qos:
    """The offered QoS recorded for a topic: reliable, volatile, keep the last ``depth``."""
    from rosbags.interfaces import (  # noqa: PLC0415
        Qos,
        QosDurability,
        QosHistory,
        QosLiveliness,
        QosReliability,
        QosTime,
    )

    zero = QosTime(0, 0)
    return Qos(QosHistory.KEEP_LAST, depth, QosReliability.RELIABLE, QosDurability.VOLATILE,
               zero, zero, QosLiveliness.AUTOMATIC, zero, False)


# --------------------------------------------------------------------------- writing

#: Chunk compressions of :class:`BagRecorder` (``''``: none).
CHUNK_COMPRESSIONS = ('zstd', '')
#: zstd level of the chunks: on the paper sweep's 137 MB of messages in 1 MiB chunks,
#: level 2 gives 24.2 MB for 0.29 s of CPU, level 3 (rosbags' default) 23.4 MB for 0.51 s,
#: level 1 37.5 MB for 0.21 s (bench/README.md, bench_bag.py)
ZSTD_LEVEL = 2
#: Messages :meth:`BagRecorder.write` hands to its writer thread at a time.
WRITE_BATCH = 256


def _chunk_compressor(compression: str, crcs: list[int]) -> Callable[[bytes], bytes]:
    """What the rosbags MCAP writer calls on the records of every chunk it closes: their
    CRC-32 noted in ``crcs`` (for :func:`~fcw_ros.io.mcap_scan.add_chunk_crcs`, which then
    need not read the chunks back), then the zstd compression at :data:`ZSTD_LEVEL` (or
    none). Runs in the writer thread."""
    if compression == 'zstd':
        from rosbags.rosbag2.storage_mcap import zstd  # noqa: PLC0415 (rosbags' module)

        def compress(data: bytes) -> bytes:
            crcs.append(zlib.crc32(data))
            compressed: bytes = zstd.compress(data, level=ZSTD_LEVEL)
            return compressed
    else:
        def compress(data: bytes) -> bytes:
            crcs.append(zlib.crc32(data))
            return data
    return compress


class BagRecorder:
    """An MCAP bag in rosbag2 layout, written one serialised (CDR) message at a time.

    The directory must not exist yet. :meth:`close` finalises the file (MCAP summary,
    ``metadata.yaml``) and writes the CRC-32 of every chunk, so that a reader detects a
    changed byte; it is idempotent. A bag that was never closed is read up to its last
    complete chunk (:func:`read_bag`), so owners close it on shutdown and on SIGINT.

    :param path: the bag directory to create (it holds ``<name>.mcap`` and ``metadata.yaml``)
    :param topics: topic -> message type (``pkg/msg/Name``) of every connection
    :param typestore: where the definitions come from (default :func:`fcw_only_typestore`
        when it has every topic's type, else :func:`fcw_typestore`)
    :param qos_depth: history depth recorded in the offered QoS profiles
    :param custom_data: string key/values stored in ``metadata.yaml``
    :param chunk_each: one MCAP chunk per message (damage then costs one message, not the
        up to 1 MiB of messages of a shared chunk)
    :param compression: ``'zstd'`` (default): every chunk compressed with zstd (rosbags'
        storage compression, at level :data:`ZSTD_LEVEL`; mcap, rosbags, ros2 bag and
        :mod:`fcw_ros.io.mcap_scan` read it), about a sixth of the size for the sweep's
        messages; ``''``: chunks stored as they are

    :meth:`write` collects the messages and hands them to a writer thread
    :data:`WRITE_BATCH` at a time: the MCAP records and the compression (which releases the
    GIL) run beside the caller, not in its callbacks, and the two threads take turns on the
    GIL once per batch, not once per message (which, on a loaded machine, made every
    message wait for the writer thread to be scheduled). A write that failed there (a full
    disk) is raised by the next :meth:`write` or by :meth:`close`, which writes what is
    left and waits for the thread.
    """

    def __init__(self, path: str | os.PathLike[str], topics: Mapping[str, str] = FCW_TOPICS,
                 *, typestore: Typestore | None = None, qos_depth: int = 1000,
                 custom_data: Mapping[str, str] | None = None, chunk_each: bool = False,
                 compression: str = 'zstd'):
        from rosbags.rosbag2 import (  # noqa: PLC0415
            CompressionFormat,
            CompressionMode,
            StoragePlugin,
            Writer,
        )

        self.path = Path(path)
        self._chunk_each = chunk_each
        if compression not in CHUNK_COMPRESSIONS:
            raise FormatError(str(self.path), f'unknown chunk compression {compression!r} '
                              f'(one of {CHUNK_COMPRESSIONS})')
        store = typestore or _writer_typestore(topics.values())
        self._writer: Writer | None = Writer(self.path, version=BAG_VERSION,
                                             storage_plugin=StoragePlugin.MCAP)
        if compression == 'zstd':
            self._writer.set_compression(CompressionMode.STORAGE, CompressionFormat.ZSTD)
        for key, value in (custom_data or {}).items():
            self._writer.set_custom_data(key, value)
        self._writer.open()
        storage = self._writer.storage
        self._crcs: list[int] | None = None
        if callable(getattr(storage, 'compressor', None)):
            self._crcs = []
            storage.compressor = _chunk_compressor(  # type: ignore[union-attr]
                compression, self._crcs)
        qos = [reliable_qos(qos_depth)]
        self._connections = {
            topic: self._writer.add_connection(topic, msgtype, typestore=store,
                                               offered_qos_profiles=qos)
            for topic, msgtype in topics.items()
        }
        self.counts: dict[str, int] = {topic: 0 for topic in topics}
        self._queue: queue.SimpleQueue[list[tuple[Any, int, bytes]] | None] = queue.SimpleQueue()
        self._batch: list[tuple[Any, int, bytes]] = []
        self._failure: OSError | None = None
        self._thread = threading.Thread(target=self._drain, name=f'bag {self.path.name}',
                                        daemon=True)
        self._thread.start()

    def _drain(self) -> None:
        """The writer thread: every message handed over, in order, into the MCAP file."""
        writer = self._writer
        assert writer is not None and writer.storage is not None
        storage, counts = writer.storage, writer.counts
        while True:
            batch = self._queue.get()
            if batch is None:
                return
            if self._failure is not None:   # the bag ends at the first failed write
                continue
            try:
                for connection, stamp, data in batch:
                    # the writer's own write, without its check that the connection is one
                    # of its own (a list search comparing dataclasses: a third of its time)
                    storage.write(connection, stamp, data)
                    counts[connection.id] += 1
                    if self._chunk_each:
                        storage.close_chunk()  # type: ignore[attr-defined]
            except OSError as exc:
                self._failure = exc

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
        if self._failure is not None:   # a full disk: the bag ends here
            self._abandon()
            raise output_error(self.mcap_path, self._failure, kept=(
                f'the bag is cut after at most {sum(self.counts.values())} messages (no '
                'summary, no metadata.yaml)'))
        self._batch.append((connection, int(timestamp_ns), bytes(data)))
        if len(self._batch) >= WRITE_BATCH:
            self._queue.put(self._batch)
            self._batch = []
        self.counts[topic] += 1

    def _abandon(self) -> None:
        """Drop a writer that failed: close what can be closed, write nothing more."""
        writer, self._writer = self._writer, None
        if writer is not None:
            self._batch = []
            self._queue.put(None)
            self._thread.join()
            with contextlib.suppress(Exception):
                writer.close()

    def close(self) -> None:
        """Finalise the bag and write its chunk CRCs (idempotent)."""
        writer, self._writer = self._writer, None
        if writer is not None:
            self._queue.put(self._batch)
            self._batch = []
            self._queue.put(None)
            self._thread.join()
            if self._failure is not None:
                with contextlib.suppress(Exception):
                    writer.close()
                raise output_error(self.mcap_path, self._failure, kept=(
                    f'the bag is cut after at most {sum(self.counts.values())} messages (no '
                    'summary, no metadata.yaml)')) from None
            try:
                writer.close()
                add_chunk_crcs(self.mcap_path, self._crcs)
            except OSError as exc:
                raise output_error(self.mcap_path, exc, kept=(
                    f'its {sum(self.counts.values())} messages are written up to the error; '
                    'its summary (and metadata.yaml) may be missing')) from None

    def __enter__(self) -> BagRecorder:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def write_scenario_bag(path: str | os.PathLike[str], cases: Sequence[Case], *,
                       source: str = '', start_ns: int = 0, period_ns: int = 1_000_000) -> int:
    """Write cases as ``/fcw/scenario`` messages into a new bag.

    :param path: bag directory to create
    :param cases: the cases, published in this order (``index``/``count`` set accordingly)
    :param source: the ``source`` label of every message
    :param start_ns: timestamp of the first message
    :param period_ns: timestamp step between messages
    :returns: the number of messages written
    """
    from fcw_ros.io.messages import encode_scenario  # noqa: PLC0415

    with BagRecorder(path, {SCENARIO_TOPIC: FCW_TOPICS[SCENARIO_TOPIC]},
                     custom_data={'fcw_ros.source': source} if source else None,
                     chunk_each=True, compression='') as bag:
        for i, case in enumerate(cases):
            stamp_ns = start_ns + i * period_ns
            bag.write(SCENARIO_TOPIC, encode_scenario(
                case, index=i, count=len(cases), source=source,
                stamp=divmod(stamp_ns, 1_000_000_000)), stamp_ns)
    return len(cases)


def check_new_bag(path: str | os.PathLike[str]) -> None:
    """Refuse a bag directory that exists already (a bag is never written over).

    :raises FormatError: naming the directory
    """
    if Path(path).exists():
        raise FormatError(os.fspath(path), 'bag directory exists already; choose a new '
                          'bag_path')


def _has_magic(path: Path) -> bool:
    try:
        with open(path, 'rb') as handle:
            return handle.read(len(MAGIC)) == MAGIC
    except OSError:
        return False


def join_bag_parts(path: str | os.PathLike[str], parts: Sequence[str | os.PathLike[str]]
                   ) -> int:
    """Make one rosbag2 bag of several, each written by its own process: the MCAP file of
    part ``k`` becomes ``<name>_<k>.mcap`` of ``path`` (rosbag2's names for the files of
    a bag) and one ``metadata.yaml`` lists them in the order of ``parts``, with the
    message counts of all of them. Each part directory is removed once its file is moved.

    The files are read in that order (rosbag2's sequential reader, :func:`read_bag`), so
    parts that hold consecutive shares of a run give its messages in run order.

    A part that was never closed (its process killed) has no ``metadata.yaml``: its file
    is listed without counts and read up to its last complete chunk (:func:`read_bag`); a
    part without an MCAP file, or killed before its file had the MCAP magic, is left out.

    :param path: the bag directory (it holds the part directories)
    :param parts: the part directories, each a rosbag2 bag of one MCAP file
    :returns: the number of messages of the joined bag (of the parts with counts)
    :raises OutputError: a file cannot be moved or the metadata cannot be written
    """
    import yaml  # noqa: PLC0415

    bag = Path(path)
    joined: dict[str, Any] | None = None
    topics: dict[str, dict[str, Any]] = {}
    files: list[dict[str, Any]] = []
    total = 0
    try:
        for k, part in enumerate(Path(p) for p in parts):
            found = sorted(part.glob('*.mcap')) if part.is_dir() else []
            if found and not (part / 'metadata.yaml').is_file() and not _has_magic(found[0]):
                found = []   # its process killed before the file's first bytes were written
            if not found:
                shutil.rmtree(part, ignore_errors=True)
                continue
            name = f'{bag.name}_{k}.mcap'
            os.replace(found[0], bag / name)
            info: dict[str, Any] = {}
            with contextlib.suppress(Exception):   # a part never closed: no metadata
                info = yaml.safe_load((part / 'metadata.yaml').read_text(encoding='utf-8')
                                      )['rosbag2_bagfile_information']
            shutil.rmtree(part, ignore_errors=True)
            count = int(info.get('message_count') or 0)
            total += count
            files.append({'path': name, 'starting_time': info.get('starting_time', {
                'nanoseconds_since_epoch': 0}), 'duration': info.get('duration', {
                    'nanoseconds': 0}), 'message_count': count})
            for entry in info.get('topics_with_message_count') or ():
                topic = entry['topic_metadata']['name']
                if topic in topics:
                    topics[topic]['message_count'] += int(entry['message_count'])
                else:
                    topics[topic] = dict(entry)
            if joined is None and info:
                joined = dict(info)
        meta = dict(joined or {'version': BAG_VERSION, 'storage_identifier': 'mcap',
                               'compression_format': '', 'compression_mode': '',
                               'custom_data': None, 'ros_distro': 'rosbags'})
        starts = [int(f['starting_time']['nanoseconds_since_epoch']) for f in files]
        ends = [s + int(f['duration']['nanoseconds']) for s, f in zip(starts, files,
                                                                         strict=True)]
        meta.update({
            'message_count': total,
            'relative_file_paths': [f['path'] for f in files],
            'files': files,
            'topics_with_message_count': list(topics.values()),
            'starting_time': {'nanoseconds_since_epoch': min(starts, default=0)},
            'duration': {'nanoseconds': max(ends, default=0) - min(starts, default=0)},
        })
        (bag / 'metadata.yaml').write_text(
            yaml.safe_dump({'rosbag2_bagfile_information': meta}, sort_keys=True),
            encoding='utf-8')
    except OSError as exc:
        raise output_error(bag, exc, kept='the parts not yet joined stay in their '
                           'directories, each a bag of its own') from None
    return total


# --------------------------------------------------------------------------- reading

@dataclass(frozen=True)
class BagMessage:
    """One decoded message of a bag."""

    topic: str
    msgtype: str
    timestamp_ns: int
    message: Any


@dataclass
class BagContents:
    """What :func:`read_bag` could read of a bag.

    :param path: the bag
    :param topics: topic -> message type of every connection found
    :param messages: the decoded messages of the wanted topics, in time order (file by
        file for a bag of several files, as rosbag2 reads them)
    :param custom_data: the ``custom_data`` of the bag's metadata
    :param problems: one error per damaged file (with the byte offset where the damage
        starts) and per message that cannot be decoded; empty for a sound bag
    :param complete: no message was lost (damage, if any, only hit the summary section)
    """

    path: str
    topics: dict[str, str] = field(default_factory=dict)
    messages: list[BagMessage] = field(default_factory=list)
    custom_data: dict[str, str] = field(default_factory=dict)
    problems: list[FormatError] = field(default_factory=list)
    complete: bool = True


def _typestore_from_defs(defs: Iterable[tuple[str, str, str]]) -> Typestore:
    """Jazzy + fcw types, overridden by the definitions embedded in the bag."""
    from rosbags.typesys import get_types_from_msg, get_typestore, Stores  # noqa: PLC0415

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


def _bag_files(path: Path, contents: BagContents) -> tuple[list[Path], str]:
    """The storage files of a bag and its storage identifier; fills ``custom_data``."""
    if path.is_file():
        return [path], 'mcap'
    if not path.is_dir():
        raise FormatError(str(path), 'no such bag')
    meta_file = path / 'metadata.yaml'
    storage, files = 'mcap', sorted(path.glob('*.mcap'))
    if meta_file.is_file():
        import yaml  # noqa: PLC0415 (only for rosbag2 directories)
        try:
            info = yaml.safe_load(meta_file.read_text(encoding='utf-8'))
            info = info['rosbag2_bagfile_information']
            storage = str(info.get('storage_identifier') or 'mcap')
            listed = [path / str(name) for name in info.get('relative_file_paths') or ()]
            if listed and all(p.is_file() for p in listed):
                files = listed
            contents.custom_data.update({str(k): str(v) for k, v in
                                         (info.get('custom_data') or {}).items()})
        except Exception as exc:  # noqa: BLE001 (a damaged metadata.yaml: use the files)
            contents.problems.append(FormatError(
                str(meta_file), f'damaged, ignored ({type(exc).__name__}: {exc}); the '
                'storage files of the directory are read instead'))
    elif len(files) != 1:
        raise FormatError(str(path), 'not a rosbag2 directory (no metadata.yaml)')
    if storage == 'mcap' and not files:
        raise FormatError(str(path), 'no .mcap file in the bag directory')
    return files, storage


def _custom_from_mcap(metadata: Mapping[str, Mapping[str, str]]) -> dict[str, str]:
    """``custom_data`` of the rosbag2 metadata that rosbag2 stores inside the MCAP file."""
    text = metadata.get('rosbag2', {}).get('serialized_metadata')
    if not text:
        return {}
    import yaml  # noqa: PLC0415

    try:
        info = yaml.safe_load(text)
        custom = info['rosbag2_bagfile_information'].get('custom_data') or {}
        return {str(k): str(v) for k, v in custom.items()}
    except Exception:  # noqa: BLE001 (damaged: the bag directory's metadata may still have it)
        return {}


def _read_with_rosbags(path: Path, topics: set[str] | None, contents: BagContents
                       ) -> list[tuple[int, int, str, str, bytes, Typestore | None]]:
    """Messages of a storage rosbags reads but our MCAP scanner does not (sqlite3)."""
    from rosbags.rosbag2 import Reader  # noqa: PLC0415

    out: list[tuple[int, int, str, str, bytes, Typestore | None]] = []
    with Reader(path) as reader:
        for conn in reader.connections:
            contents.topics.setdefault(conn.topic, conn.msgtype)
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        if not conns:   # (an empty list would mean every connection to rosbags)
            return out
        store = _typestore_from_defs((c.msgtype, 'ros2msg' if c.msgdef.data else '',
                                      c.msgdef.data) for c in conns)
        for n, (conn, timestamp, data) in enumerate(reader.messages(connections=conns)):
            out.append((timestamp, n, conn.topic, conn.msgtype, bytes(data), store))
    return out


def _scan_files(files: Sequence[Path], topics: set[str] | None, contents: BagContents
                ) -> list[tuple[int, int, str, str, bytes, Typestore | None]]:
    out: list[tuple[int, int, str, str, bytes, Typestore | None]] = []
    for index, file in enumerate(files):
        try:
            scan = scan_mcap(file, topics)
        except ValueError as exc:
            raise FormatError(str(file), f'cannot read bag: {exc}') from None
        if scan.damage is not None:
            offset, what = scan.damage
            lost = ('the messages it held are not read' if scan.data_lost
                    else 'no message lost (only the summary after the data)')
            contents.complete = contents.complete and not scan.data_lost
            contents.problems.append(FormatError(
                str(file), f'damaged from byte {offset}: {what}; {len(scan.messages)} '
                f'readable messages kept, {lost}'))
        if not contents.custom_data:
            contents.custom_data.update(_custom_from_mcap(scan.metadata))
        msgtypes = {sid: s.name for sid, s in scan.schemas.items()}
        for channel in scan.channels.values():
            contents.topics.setdefault(channel.topic, msgtypes.get(channel.schema_id, '?'))
        try:
            store: Typestore | None = _typestore_from_defs(
                (s.name, s.encoding, s.data.decode('utf-8')) for s in scan.schemas.values())
        except Exception as exc:  # noqa: BLE001 (a damaged definition: fall back to ours)
            contents.problems.append(FormatError(
                str(file), f'message definitions cannot be parsed ({type(exc).__name__}: '
                f'{exc}); the project definitions are used'))
            store = None
            contents.complete = False
        for message in scan.messages:
            channel = scan.channels[message.channel_id]
            out.append((message.log_time, (index << 40) + message.order, channel.topic,
                        msgtypes.get(channel.schema_id, ''), message.data, store))
    return out


def read_bag(path: str | os.PathLike[str], topics: Iterable[str] | None = None, *,
             types: Mapping[str, str] | None = None) -> BagContents:
    """Read a bag (rosbag2 directory or ``.mcap`` file) as far as it is readable.

    MCAP files are walked record by record (:mod:`fcw_ros.io.mcap_scan`): a truncated or
    damaged file gives every message before the damage, and every later chunk that is
    whole and passes its CRC, plus one problem saying at which byte the damage starts. A
    chunk that fails its CRC is reported, never decoded.

    :param path: a rosbag2 directory or an MCAP file
    :param topics: only these topics (default: all)
    :param types: topic -> required message type; another type on such a topic raises
    :raises FormatError: the path is not a bag, not MCAP, a topic has the wrong type, or
        the storage cannot be read at all (with the reason)
    """
    bag = Path(path)
    wanted = set(topics) if topics is not None else None
    contents = BagContents(str(bag))
    try:
        files, storage = _bag_files(bag, contents)
        if storage == 'mcap':
            raw = _scan_files(files, wanted, contents)
        else:
            raw = _read_with_rosbags(bag, wanted, contents)
    except FcwError:
        raise
    except Exception as exc:
        raise FormatError(str(bag), f'cannot read bag: {type(exc).__name__}: {exc}') from exc
    for topic, required in (types or {}).items():
        found = contents.topics.get(topic)
        if found is not None and found != required:
            raise FormatError(str(bag), f'topic {topic!r} carries {found}, expected {required}',
                              field=topic)
    fallback: Typestore | None = None
    # the files one after the other (rosbag2's sequential reader), each in time order
    raw.sort(key=lambda item: (item[1] >> 40, item[0], item[1]))
    for n, (stamp, _, topic, msgtype, data, bag_store) in enumerate(raw):
        if types and topic in types and msgtype != types[topic]:
            continue   # (a message whose channel type could not be told: not decoded)
        try:
            if bag_store is None:
                fallback = fallback or _typestore_from_defs(())
            message = (bag_store or fallback).deserialize_cdr(data, msgtype)  # type: ignore[union-attr]
        except Exception as exc:  # noqa: BLE001 (a damaged message: report it, go on)
            contents.problems.append(FormatError(
                str(bag), f'message {n} on {topic} ({msgtype or "unknown type"}) cannot be '
                f'decoded ({type(exc).__name__}: {exc}); skipped'))
            contents.complete = False
            continue
        contents.messages.append(BagMessage(topic, msgtype, stamp, message))
    return contents


def iter_bag_messages(path: str | os.PathLike[str], topics: Iterable[str] | None = None, *,
                      problems: list[FormatError] | None = None) -> Iterator[BagMessage]:
    """Decode the readable messages of a bag (rosbag2 directory or ``.mcap`` file) in time
    order, file by file (see :func:`read_bag`).

    :param path: a rosbag2 directory (with ``metadata.yaml``) or an MCAP file
    :param topics: only these topics (default: all)
    :param problems: where damage and undecodable messages are reported; None raises the
        first of them after the readable messages
    :raises FormatError: when the path is not a readable bag
    """
    contents = read_bag(path, topics)
    yield from contents.messages
    if problems is not None:
        problems.extend(contents.problems)
    elif contents.problems:
        raise contents.problems[0]


def read_scenarios(path: str | os.PathLike[str], *, topic: str = SCENARIO_TOPIC) -> Any:
    """The cases recorded on the scenario topic of a bag.

    A message that fails validation is reported (case id and field, source
    ``<bag>#<n>``) and skipped; a case id seen before is reported as a duplicate. A
    damaged bag gives the cases of its readable messages and one error saying where the
    damage starts (:func:`read_bag`).

    :param path: rosbag2 directory or MCAP file
    :param topic: the scenario topic
    :returns: a :class:`fcw_ros.io.cases.LoadResult` (cases in bag order, errors)
    :raises FormatError: when the bag cannot be read at all, or ``topic`` carries another
        message type than ``fcw_msgs/msg/Scenario``
    """
    from fcw_ros.io.cases import LoadResult  # noqa: PLC0415
    from fcw_ros.io.messages import scenario_to_case  # noqa: PLC0415

    contents = read_bag(path, [topic], types={topic: FCW_TOPICS[SCENARIO_TOPIC]})
    result = LoadResult(source=str(path))
    result.errors.extend(contents.problems)
    seen: set[str] = set()
    for n, item in enumerate(contents.messages):
        where = f'{path}#{n}'
        try:
            case = scenario_to_case(item.message, source=where)
        except CaseError as exc:
            result.errors.append(exc)
            continue
        except (TypeError, ValueError, AttributeError, UnicodeError) as exc:
            result.errors.append(CaseError('?', '(message)', f'cannot be read '
                                           f'({type(exc).__name__}: {exc})', source=where))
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
    :raises FormatError: the bag cannot be read, or is damaged (an incomplete list of
        outcomes is never returned as if it were complete)
    """
    from fcw_ros.io.messages import outcomes_from_msg  # noqa: PLC0415

    records = []
    for item in iter_bag_messages(path, [topic]):
        if item.message.valid:
            records.extend(outcomes_from_msg(item.message))
    return records
