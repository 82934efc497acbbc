# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A damage-tolerant MCAP reader, and the chunk CRCs of the bags we write.

The MCAP readers of ``rosbags`` and ``mcap`` start from the summary at the end of the
file: a bag cut short or with one flipped byte is refused whole. This reader walks the
records from the start instead (MCAP specification: magic, then records of an opcode,
a 64-bit length and the content), so everything before the damage is kept:

- a chunk whose content fails its CRC (or cannot be decompressed, or whose inner records
  do not fit) is dropped and reading goes on with the next record: its length frames it;
- a record that does not fit in the file (truncation) or has a reserved opcode (a flipped
  length or opcode) ends the reading: nothing after it can be framed any more.

The first damage is reported once, with its byte offset (:class:`McapScan.damage`), and
whether message data was lost (damage in the data section) or only the summary that
follows it (nothing lost). Schemas and channels are taken from wherever they are found,
the summary included, so messages of a chunk are decoded even if the chunk that held
their channel records is the damaged one.

:func:`add_chunk_crcs` fills in the CRC-32 of every chunk of an MCAP file; rosbags writes
0 there ("no CRC"), so that without it a flipped byte inside a chunk goes unnoticed.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
import os
import struct
import zlib

__all__ = ['MAGIC', 'McapScan', 'McapSchema', 'McapChannel', 'RawMessage', 'add_chunk_crcs',
           'scan_mcap']

MAGIC = b'\x89MCAP0\r\n'
_OP_HEADER, _OP_FOOTER, _OP_SCHEMA, _OP_CHANNEL, _OP_MESSAGE, _OP_CHUNK = 1, 2, 3, 4, 5, 6
_OP_METADATA, _OP_DATA_END = 0x0C, 0x0F
_LAST_SPEC_OP = 0x0F   # 0x10-0x7f are reserved: seeing one means the framing is broken
_FIRST_USER_OP = 0x80  # 0x80-0xff are user records and are skipped


class _DamageError(Exception):
    """A record that cannot be parsed (internal); ``offset``: where, if known."""

    def __init__(self, reason: str, offset: int | None = None):
        super().__init__(reason)
        self.offset = offset


@dataclass(frozen=True)
class McapSchema:
    id: int
    name: str
    encoding: str
    data: bytes


@dataclass(frozen=True)
class McapChannel:
    id: int
    schema_id: int
    topic: str
    message_encoding: str


@dataclass(frozen=True)
class RawMessage:
    """One message record as found, in file order (``order``)."""

    channel_id: int
    log_time: int
    data: bytes
    order: int


@dataclass
class McapScan:
    """What :func:`scan_mcap` could read.

    :param schemas: schema records by id
    :param channels: channel records by id
    :param messages: message records of the wanted channels, in file order
    :param metadata: metadata records (name -> key/values)
    :param damage: the first damage, ``(byte offset, what)``, or None
    :param data_lost: whether message data was lost (damage before the end of the data
        section); False for damage that only affects the summary section
    """

    schemas: dict[int, McapSchema] = field(default_factory=dict)
    channels: dict[int, McapChannel] = field(default_factory=dict)
    messages: list[RawMessage] = field(default_factory=list)
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    damage: tuple[int, str] | None = None
    data_lost: bool = False
    data_end: bool = False
    n_chunks: int = 0
    n_bad_chunks: int = 0

    def note(self, offset: int, what: str) -> None:
        if self.damage is None:
            self.damage = (offset, what)
            self.data_lost = not self.data_end


class _Cursor:
    """Little-endian fields of one record's content."""

    def __init__(self, data: bytes | memoryview, start: int = 0, end: int | None = None):
        self.data = data
        self.pos = start
        self.end = len(data) if end is None else end

    def take(self, size: int) -> bytes:
        if size < 0 or self.pos + size > self.end:
            raise _DamageError(f'field of {size} bytes beyond its record')
        out = bytes(self.data[self.pos:self.pos + size])
        self.pos += size
        return out

    def u16(self) -> int:
        return int(struct.unpack('<H', self.take(2))[0])

    def u32(self) -> int:
        return int(struct.unpack('<I', self.take(4))[0])

    def u64(self) -> int:
        return int(struct.unpack('<Q', self.take(8))[0])

    def string(self) -> str:
        raw = self.take(self.u32())
        try:
            return raw.decode('utf-8')
        except UnicodeDecodeError:
            raise _DamageError('a string that is not UTF-8') from None

    def string_map(self) -> dict[str, str]:
        size = self.u32()
        sub = _Cursor(self.take(size))
        out = {}
        while sub.pos < sub.end:
            key = sub.string()
            out[key] = sub.string()
        return out

    def rest(self) -> bytes:
        return self.take(self.end - self.pos)


def _decompressor(name: str) -> Callable[[bytes, int], bytes]:
    if name == '':
        return lambda data, size: data
    from rosbags.rosbag2.storage_mcap import DECOMPRESSORS  # noqa: PLC0415 (compressed only)
    if name not in DECOMPRESSORS:
        raise _DamageError(f'unknown chunk compression {name[:20]!r}')
    decompress: Callable[[bytes, int], bytes] = DECOMPRESSORS[name]
    return decompress


#: Offset of a chunk's CRC field in its content (after its start and end times and its
#: uncompressed size, three u64).
_CHUNK_CRC_AT = 24


def _chunk_records(content: bytes | memoryview) -> tuple[bytes, int, int]:
    """The uncompressed records of a chunk, its CRC field and the CRC field's offset."""
    cur = _Cursor(content)
    cur.u64()
    cur.u64()
    size = cur.u64()
    crc_at = cur.pos
    crc = cur.u32()
    compression = cur.string()
    compressed = cur.take(cur.u64())
    try:
        records = _decompressor(compression)(compressed, size)
    except _DamageError:
        raise
    except Exception as exc:  # noqa: BLE001 (any decoder failure is damage)
        raise _DamageError(f'chunk cannot be decompressed ({type(exc).__name__})') from None
    if len(records) != size:
        raise _DamageError(f'chunk holds {len(records)} bytes, its header says {size}')
    return records, crc, crc_at


def _parse_record(scan: McapScan, op: int, content: bytes | memoryview,
                  wanted: Callable[[int], bool]) -> None:
    cur = _Cursor(content)
    if op == _OP_SCHEMA:
        sid = cur.u16()
        name, encoding = cur.string(), cur.string()
        scan.schemas.setdefault(sid, McapSchema(sid, name, encoding, cur.take(cur.u32())))
    elif op == _OP_CHANNEL:
        cid, sid = cur.u16(), cur.u16()
        topic, encoding = cur.string(), cur.string()
        cur.string_map()
        scan.channels.setdefault(cid, McapChannel(cid, sid, topic, encoding))
    elif op == _OP_MESSAGE:
        cid = cur.u16()
        cur.u32()
        log_time = cur.u64()
        cur.u64()
        if wanted(cid):
            scan.messages.append(RawMessage(cid, log_time, cur.rest(), len(scan.messages)))
    elif op == _OP_METADATA:
        name = cur.string()
        scan.metadata[name] = cur.string_map()


def _iter_records(data: bytes | memoryview, start: int, end: int
                  ) -> Iterable[tuple[int, int, int, int]]:
    """(offset, opcode, content start, content end) of each record; raises _DamageError."""
    pos = start
    while pos < end:
        if end - pos < 9:
            raise _DamageError(f'{end - pos} bytes left, too few for a record', pos)
        op = data[pos]
        (length,) = struct.unpack_from('<Q', data, pos + 1)
        if op == 0 or _LAST_SPEC_OP < op < _FIRST_USER_OP:
            raise _DamageError(f'reserved opcode 0x{op:02x}', pos)
        if length > end - pos - 9:
            raise _DamageError(f'record of {length} bytes runs past the end ({end - pos - 9} '
                           'bytes left)', pos)
        yield pos, op, pos + 9, pos + 9 + length
        pos += 9 + length


def scan_mcap(path: str | os.PathLike[str], wanted_topics: set[str] | None = None,
              *, check_crc: bool = True) -> McapScan:
    """Read every readable record of an MCAP file (see the module docstring).

    :param path: the ``.mcap`` file
    :param wanted_topics: keep the messages of these topics only (None: all)
    :param check_crc: verify the CRC of every chunk that has one
    :raises OSError: the file cannot be read
    :raises ValueError: the file does not start with the MCAP magic
    """
    with open(path, 'rb') as handle:
        data = handle.read()
    if not data.startswith(MAGIC):
        raise ValueError('not an MCAP file (no MCAP magic at its start)')
    scan = McapScan()
    view = memoryview(data)
    topic_of: dict[int, bool] = {}

    def wanted(cid: int) -> bool:
        # channels may come later than their messages (summary): decide at the end
        return wanted_topics is None or topic_of.get(cid, True)

    def learn(cid: int) -> None:
        channel = scan.channels.get(cid)
        if channel is not None and wanted_topics is not None:
            topic_of[cid] = channel.topic in wanted_topics

    end = len(data)
    if end >= 2 * len(MAGIC) and data.endswith(MAGIC):
        end -= len(MAGIC)  # the closing magic
    offset = len(MAGIC)
    try:
        for offset, op, start, stop in _iter_records(view, len(MAGIC), end):
            if op == _OP_FOOTER:
                if end == len(data):
                    scan.note(stop, 'the closing magic is missing (file cut short)')
                break
            if op == _OP_DATA_END:
                scan.data_end = True
                continue
            if op == _OP_CHUNK:
                scan.n_chunks += 1
                try:
                    records, crc, _ = _chunk_records(view[start:stop])
                    if check_crc and crc and zlib.crc32(records) != crc:
                        raise _DamageError('chunk CRC mismatch: its content was changed')
                    inner = list(_iter_records(records, 0, len(records)))
                    for _, inner_op, a, b in inner:
                        _parse_record(scan, inner_op, records[a:b], wanted)
                        if inner_op == _OP_CHANNEL:
                            learn(max(scan.channels))
                except _DamageError as exc:
                    scan.n_bad_chunks += 1
                    scan.note(offset, f'chunk {scan.n_chunks} dropped: {exc}')
                continue
            try:
                _parse_record(scan, op, view[start:stop], wanted)
            except _DamageError as exc:
                scan.note(offset, f'record 0x{op:02x}: {exc}')
        else:
            if end == len(data):
                offset = end
                raise _DamageError('file ends before the data section is complete'
                               if not scan.data_end else 'file ends before the footer')
    except _DamageError as exc:
        # (offset: the record that does not fit, or the end of the last complete one)
        scan.note(offset if exc.offset is None else exc.offset, str(exc))
    for cid in scan.channels:
        learn(cid)
    scan.messages = [m for m in scan.messages if topic_of.get(m.channel_id, True)
                     and (wanted_topics is None or m.channel_id in scan.channels)]
    return scan


def add_chunk_crcs(path: str | os.PathLike[str], crcs: Sequence[int] | None = None) -> int:
    """Write the CRC-32 of its uncompressed content into every chunk of an MCAP file.

    :param path: an MCAP file written by rosbags (chunk CRCs 0)
    :param crcs: the CRC-32 of every chunk's uncompressed records, in file order, when the
        writer computed them as it wrote (:class:`fcw_ros.io.bag.BagRecorder`): the chunks
        are then not read back and decompressed; if their number differs from the file's
        chunks, every CRC is computed from the file
    :returns: the number of chunks updated
    :raises ValueError: the file is not a complete MCAP file
    """
    with open(path, 'r+b') as handle:
        data = handle.read()
        if not data.startswith(MAGIC) or not data.endswith(MAGIC):
            raise ValueError(f'{os.fspath(path)}: not a complete MCAP file')
        view = memoryview(data)
        try:
            chunks = [(start, stop) for _, op, start, stop in _iter_records(
                view, len(MAGIC), len(data) - len(MAGIC)) if op == _OP_CHUNK]
            if crcs is None or len(crcs) != len(chunks):
                crcs = [zlib.crc32(_chunk_records(view[start:stop])[0])
                        for start, stop in chunks]
            for (start, _), crc in zip(chunks, crcs, strict=True):
                handle.seek(start + _CHUNK_CRC_AT)
                handle.write(struct.pack('<I', crc))
        except _DamageError as exc:
            raise ValueError(f'{os.fspath(path)}: {exc}') from None
    return len(chunks)
