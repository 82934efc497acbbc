# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""One CDR codec for every message type, compiled from its field table.

The bytes are those of rclpy, rosbags and mcap_ros2 (XCDR1, "plain CDR"): a 4-byte
encapsulation header (``00 01 00 00`` little-endian, ``00 00 00 00`` big-endian); every
primitive aligned to its size from the start of the payload (byte 4); a sequence is its
``uint32`` length, then its elements, aligned only when there is at least one; a string is
its ``uint32`` length with the terminating NUL, its UTF-8 bytes and the NUL; a nested
message is its fields in place. Padding is written as zeros. Writing is little-endian;
reading accepts both.

For each message type, :func:`codec` generates the Python source of one encoder and one
decoder per byte order from the :class:`~fcw_ros.io.msgs.schema.MsgType` table (as rosbags
does for its own types): the alignment known at each field is worked out once, runs of
fixed-size fields become one ``struct`` call, nested messages are written in place, and
``float64[]`` (and every numeric array) moves as one block (``np.frombuffer`` on reading:
a read-only view of the message bytes, no copy; ``tobytes`` on writing). ``codec(name).source``
shows the generated code.

The encoder takes the fields of a message as a ``dict`` (a key that is not a field is an
error; a missing one takes the table's default) or any object with the fields as attributes
(an rclpy or rosbags message, the :class:`Fields` the decoder returns). Arrays may be numpy
arrays, ``array.array``, lists or tuples. The decoder returns :class:`Fields`: scalars as
Python values, numeric arrays as numpy arrays (``bool[]`` as ``np.bool_``), ``string[]`` as
lists, nested messages as :class:`Fields`. Bytes that end too early or are garbled raise
:class:`MessageError`, which names the message type and the field (``series[2].detected``).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
import functools
import struct
import sys
from typing import Any

import numpy as np

from fcw_ros.io.msgs.schema import Field, message_type, MsgType, PRIMITIVES

__all__ = ['Codec', 'Fields', 'MessageError', 'codec', 'decode', 'encode']

_U32 = struct.Struct('<I')
_NATIVE = '<' if sys.byteorder == 'little' else '>'
_DTYPE_CODES = {'?': 'u1', 'B': 'u1', 'b': 'i1', 'h': 'i2', 'H': 'u2', 'i': 'i4', 'I': 'u4',
                'q': 'i8', 'Q': 'u8', 'f': 'f4', 'd': 'f8'}


class MessageError(ValueError):
    """A message that cannot be written or read, naming its type and the field.

    :param type_name: the message type, e.g. ``'fcw_msgs/msg/Detections'``
    :param field: the field's path, e.g. ``'series[2].detected'`` (``''``: the whole message)
    :param reason: what is wrong
    """

    def __init__(self, type_name: str, field: str, reason: str):
        self.type_name = type_name
        self.field = field
        self.reason = reason
        where = f'{type_name}: field {field}' if field else type_name
        super().__init__(f'{where}: {reason}')


class Fields:
    """A decoded message or sub-message: its fields as attributes (read-only by convention)."""

    def __init__(self, **fields: Any):
        self.__dict__.update(fields)

    def __getattr__(self, name: str) -> Any:   # only for names that are not fields
        raise AttributeError(f'no field {name!r}')

    def __repr__(self) -> str:
        return f'Fields({", ".join(self.__dict__)})'


def _new_fields(values: dict[str, Any]) -> Fields:
    out = object.__new__(Fields)
    out.__dict__ = values
    return out


# --------------------------------------------------------------------------- run-time helpers

def _empty_get(name: str, default: Any) -> Any:
    return default


def _getter(value: Any, names: frozenset[str], type_name: str) -> Callable[[str, Any], Any]:
    """The field reader of one message value (a dict or an object with attributes)."""
    if type(value) is dict:
        if not names.issuperset(value):
            raise ValueError(f'{", ".join(sorted(set(value) - names))}: not a field of '
                             f'{type_name}')
        return value.get
    if value is None:
        return _empty_get
    if isinstance(value, Mapping):
        return _getter(dict(value), names, type_name)
    return functools.partial(getattr, value)


_F64_LISTS: dict[int, struct.Struct] = {}
_LE_F64 = np.dtype('<f8')
_OCTET_TYPES = (np.dtype(np.uint8), np.dtype(np.bool_))


def _put_f64s(buf: bytearray, values: Any, n: int) -> None:
    if (type(values) is np.ndarray and values.dtype == _LE_F64 and values.ndim == 1
            and values.flags.c_contiguous):
        buf += values.data
        return
    if type(values) is list or type(values) is tuple:
        packer = _F64_LISTS.get(n)
        if packer is None:
            packer = struct.Struct(f'<{n}d')
            if n < 4096:
                _F64_LISTS[n] = packer
        buf += packer.pack(*values)
        return
    arr = np.ascontiguousarray(values, dtype='<f8')
    if arr.ndim != 1:
        raise ValueError(f'expected a 1-D array, got shape {arr.shape}')
    buf += arr.data


def _put_numbers(buf: bytearray, values: Any, dtype: str) -> None:
    arr = np.ascontiguousarray(values, dtype=dtype)
    if arr.ndim != 1:
        raise ValueError(f'expected a 1-D array, got shape {arr.shape}')
    buf += arr.data


def _put_bools(buf: bytearray, values: Any) -> None:
    if (type(values) is np.ndarray and values.dtype == np.bool_ and values.ndim == 1
            and values.flags.c_contiguous):
        buf += values.data   # its bytes are 0 and 1
        return
    if type(values) is list or type(values) is tuple:
        try:
            data = bytes(values)
        except TypeError:   # not ints (numpy booleans, ...)
            data = b''
        if len(data) != len(values) or data.strip(b'\x00\x01'):   # not only 0 and 1
            data = bytes(map(bool, values))
        buf += data
        return
    arr = np.asarray(values)
    if arr.ndim != 1:
        raise ValueError(f'expected a 1-D array, got shape {arr.shape}')
    buf += np.ascontiguousarray(arr if arr.dtype == np.bool_ else arr != 0).view(np.uint8).data


def _put_octets(buf: bytearray, values: Any) -> None:
    if type(values) is bytes or type(values) is bytearray:
        buf += values
    elif (type(values) is np.ndarray and values.ndim == 1 and values.flags.c_contiguous
          and values.dtype in _OCTET_TYPES):
        buf += values.data
    elif type(values) is list or type(values) is tuple:
        buf += bytes(values)
    else:
        arr = np.asarray(values)
        if arr.ndim != 1:
            raise ValueError(f'expected a 1-D array, got shape {arr.shape}')
        if arr.dtype == np.bool_:
            arr = arr.view(np.uint8)
        elif arr.dtype != np.uint8:
            if arr.size and (arr.min() < 0 or arr.max() > 255):
                raise ValueError('uint8 values must lie in 0..255')
            arr = arr.astype(np.uint8)
        buf += np.ascontiguousarray(arr).data


# The few distinct texts of the tables (outcomes, reasons, grid values), each encoded once
# as its length, text, NUL and padding to 4 bytes; and decoded once.
_ENCODED: dict[str, bytes] = {}
_DECODED: dict[bytes, str] = {}
_CACHED_TEXTS = 4096


#: Whole ``string[]`` columns seen before (a table's reasons, outcomes, models repeat from
#: message to message), each written once: the elements' bytes by column, and by count the
#: columns last read (tried in turn, most recent first).
_COLUMNS_ENCODED: dict[tuple[str, ...], bytes] = {}
_COLUMNS_DECODED: dict[tuple[int, str], list[tuple[bytes, list[str]]]] = {}
_CACHED_COLUMNS = 4096
_COLUMN_BYTES = 4096
_RECENT_COLUMNS = 8


def _put_strings(buf: bytearray, values: Any) -> None:
    """The elements of a ``string[]`` (its count is written and aligned already). Each
    element padded to 4 bytes does not depend on where it lands, so it is encoded once; the
    padding of the last one is not written (the next field may not need it). A column seen
    before is written as it was."""
    if not values:
        return
    key = tuple(values)
    blob = _COLUMNS_ENCODED.get(key)
    if blob is None:
        chunks = []
        for value in values:
            chunk = _ENCODED.get(value)
            if chunk is None:
                data = value.encode('utf-8') + b'\x00'
                chunk = _U32.pack(len(data)) + data + bytes(-len(data) & 3)
                if len(_ENCODED) < _CACHED_TEXTS and len(data) < 64:
                    _ENCODED[value] = chunk
            chunks.append(chunk)
        last = chunks[-1]
        chunks[-1] = last[:4 + _U32.unpack_from(last)[0]]
        blob = b''.join(chunks)
        if len(_COLUMNS_ENCODED) < _CACHED_COLUMNS and len(blob) <= _COLUMN_BYTES:
            _COLUMNS_ENCODED[key] = blob
    buf += blob


def _put_strings_padded(buf: bytearray, values: Any, pad: bytes) -> None:
    """:func:`_put_strings` with a padding byte of choice (to tell padding from data)."""
    for i, value in enumerate(values):
        if i:
            buf += pad[:-len(buf) & 3]
        data = value.encode('utf-8')
        buf += _U32.pack(len(data) + 1) + data + b'\x00'


def _bools(data: bytes, start: int, end: int, n: int) -> Any:
    """A ``bool[]`` of ``n`` bytes: a view of them, or (bytes other than 0 and 1) a copy."""
    if data[start:end].strip(b'\x00\x01'):
        return np.frombuffer(data, np.uint8, n, start) != 0
    return np.frombuffer(data, np.bool_, n, start)


def _get_strings(data: bytes, pos: int, n: int, u32: struct.Struct) -> tuple[list[str], int]:
    """The ``n`` elements of a ``string[]`` from ``pos`` (after its count) and the position
    after them; a column whose bytes are those of one read before is taken as it was."""
    recent = _COLUMNS_DECODED.get((n, u32.format))
    if recent is not None:
        for i, (blob, texts) in enumerate(recent):
            if data.startswith(blob, pos):
                if i:
                    recent.insert(0, recent.pop(i))
                return list(texts), pos + len(blob)
    start_all = pos
    out = []
    unpack, known = u32.unpack_from, _DECODED
    for _ in range(n):
        pos += -pos & 3
        start = pos + 4
        pos = start + unpack(data, pos)[0]
        if pos > len(data):
            raise ValueError(f'a string ends at byte {pos}')
        text = data[start:pos - 1]
        name = known.get(text)
        if name is None:
            name = text.decode('utf-8')
            if len(known) < _CACHED_TEXTS and len(text) < 64:
                known[text] = name
        out.append(name)
    if n and pos - start_all <= _COLUMN_BYTES:
        if recent is None:
            if len(_COLUMNS_DECODED) >= _CACHED_COLUMNS:
                return out, pos
            recent = _COLUMNS_DECODED[(n, u32.format)] = []
        recent.insert(0, (data[start_all:pos], list(out)))
        del recent[_RECENT_COLUMNS:]
    return out, pos


def _describe(exc: BaseException) -> str:
    return f'{type(exc).__name__}: {exc}' if not isinstance(exc, ValueError) else str(exc)


def _path(template: str, scope: Mapping[str, Any]) -> str:
    try:
        return template.format(**scope)
    except (KeyError, IndexError):
        return template


def _encode_error(type_name: str, spot: Any, scope: Mapping[str, Any],
                  exc: BaseException) -> MessageError:
    if isinstance(exc, MessageError):
        return exc
    if isinstance(spot, tuple):   # a run of fixed-size fields written by one struct call
        for template, code, var in spot:
            if not template:   # padding
                continue
            value = scope.get(var)
            try:
                struct.pack('<' + code, value)
            except (struct.error, TypeError) as one:
                return MessageError(type_name, _path(template, scope),
                                    f'cannot write {value!r}: {one}')
        spot = spot[0][0]
    return MessageError(type_name, _path(spot, scope), f'cannot write it: {_describe(exc)}')


def _decode_error(type_name: str, spot: Any, scope: Mapping[str, Any],
                  data: bytes, exc: BaseException) -> MessageError:
    template = spot
    if isinstance(spot, tuple):   # a run of fixed-size fields read by one struct call
        start = scope.get('pos', 0)
        template = next((where for where, end in spot if start + end > len(data)), spot[0][0])
    return MessageError(type_name, _path(template, scope),
                        f'the message ({len(data)} bytes) is truncated or garbled here '
                        f'(at byte {scope.get("pos", "?")}): {_describe(exc)}')


# --------------------------------------------------------------------------- generation

class _Source:
    """Lines of generated Python, the alignment known at the current field, and the
    constants the code refers to."""

    def __init__(self, namespace: dict[str, Any]):
        self.lines: list[str] = []
        self.indent = 1
        self.namespace = namespace
        self.spots: list[Any] = []
        self.known: dict[tuple[str, Any], str] = {}
        self.names = 0
        # payload offset == rest (mod modulus): 0 mod 8 at the start of the payload
        self.rest, self.modulus = 0, 8

    def line(self, text: str) -> None:
        self.lines.append('    ' * self.indent + text)

    def const(self, value: Any, prefix: str = 'K') -> str:
        key = ((type(value).__name__, value.format if isinstance(value, struct.Struct) else
                repr(value)) if not isinstance(value, np.ndarray) else None)
        if key is not None and key in self.known:
            return self.known[key]
        name = f'{prefix}{len(self.namespace)}'
        self.namespace[name] = value
        if key is not None:
            self.known[key] = name
        return name

    def var(self, prefix: str) -> str:
        self.names += 1
        return f'{prefix}{self.names}'

    def spot(self, where: Any) -> None:
        self.spots.append(where)
        self.line(f'at = {len(self.spots) - 1}')

    def unknown(self) -> None:
        self.rest, self.modulus = 0, 1

    def advance(self, size: int) -> None:
        self.rest = (self.rest + size) % self.modulus

    def static_pad(self, align: int) -> int | None:
        """The padding before a field aligned to ``align`` when it is known, else None."""
        if align <= 1:
            return 0
        if self.modulus >= align:
            return -self.rest % align
        return None


def _template(path: list[str]) -> str:
    return ''.join(path).lstrip('.')


class _EncoderSource(_Source):
    """The encoder of one type: ``encode(m) -> bytes``."""

    def __init__(self, msgtype: MsgType, pad: bytes):
        super().__init__({})
        self.pad = pad
        self.run: list[tuple[str, str, str]] = []   # (path template, struct code, variable)

    def pad_to(self, align: int) -> None:
        padding = self.static_pad(align)
        if padding is None:
            self.flush()
            if align == 4:
                self.line('if len(buf) & 3: buf += _PAD[:-len(buf) & 3]')
            else:
                self.line(f'p = (4 - len(buf)) & {align - 1}')
                self.line('if p: buf += _PAD[:p]')
            self.rest, self.modulus = 0, align
        elif padding:
            self.flush()
            self.line(f'buf += {self.const(self.pad[:padding], "P")}')
            self.advance(padding)

    def names_of(self, msgtype: MsgType) -> str:
        return self.const(frozenset(msgtype.field_names), 'N')

    def flush(self) -> None:
        if not self.run:
            return
        packer = self.const(struct.Struct('<' + ''.join(code for _, code, _ in self.run)), 'S')
        self.spot(tuple(self.run))
        self.line(f'buf += {packer}.pack({", ".join(var for _, _, var in self.run)})')
        self.run = []

    def message(self, msgtype: MsgType, getter: str, path: list[str]) -> None:
        for item in msgtype.fields:
            self.field(item, getter, [*path, f'.{item.name}'])

    def field(self, item: Field, getter: str, path: list[str]) -> None:
        default = self.const(item.default, 'D')
        value = f'{getter}({item.name!r}, {default})'
        where = _template(path)
        if not item.is_array and item.nested is None and item.type in PRIMITIVES:
            code, size = PRIMITIVES[item.type]
            padding = self.static_pad(size)
            if padding is None:
                self.pad_to(size)
            elif padding:
                self.run.append(('', f'{padding}s', self.const(self.pad[:padding], 'P')))
                self.advance(padding)
            var = self.var('a')
            self.line(f'{var} = {value}')
            self.run.append((where, code, var))
            self.advance(size)
            return
        if not item.is_array and item.nested is not None:
            sub = self.var('g')
            self.spot(where)
            self.line(f'{sub} = _getter({value}, {self.names_of(item.nested)}, '
                      f'{item.nested.name!r})')
            self.message(item.nested, sub, path)
            return
        self.flush()
        if item.type == 'string' and not item.is_array:
            self.pad_to(4)
            self.spot(where)
            self.line(f's = {value}.encode()')
            if item.bound is not None:
                self.line(f'if len(s) > {item.bound}: '
                          f'raise ValueError("longer than {item.bound} bytes")')
            self.line('buf += _U32.pack(len(s) + 1); buf += s; buf += b"\\x00"')
            self.unknown()
            return
        self.spot(where)
        self.line(f'v = {value}')
        self.line('n = len(v)')
        if item.sequence:
            self.pad_to(4)
            if item.bound is not None:
                self.line(f'if n > {item.bound}: raise ValueError(f"{{n}} elements, at most '
                          f'{item.bound}")')
            self.line('buf += _U32.pack(n)')
            self.rest, self.modulus = 0, 4
        else:
            self.line(f'if n != {item.length}: raise ValueError(f"{{n}} elements, '
                      f'not {item.length}")')
        if item.nested is not None:
            index, element = self.var('i'), self.var('o')
            self.line(f'for {index}, {element} in enumerate(v):')
            self.indent += 1
            self.unknown()
            sub = self.var('g')
            self.spot(_template([*path, f'[{{{index}}}]']))
            self.line(f'{sub} = _getter({element}, {self.names_of(item.nested)}, '
                      f'{item.nested.name!r})')
            self.message(item.nested, sub, [*path, f'[{{{index}}}]'])
            self.flush()
            self.indent -= 1
            self.unknown()
            return
        if item.type == 'string':
            if self.pad == b'\x00' * 8:
                self.line('_put_strings(buf, v)')
            else:
                self.line(f'_put_strings_padded(buf, v, {self.const(self.pad, "P")})')
            self.unknown()
            return
        code, size = PRIMITIVES[item.type]
        if size > 1:
            self.line(f'if n and (4 - len(buf)) & {size - 1}: '
                      f'buf += _PAD[:(4 - len(buf)) & {size - 1}]')
        if item.type == 'float64':
            self.line('_put_f64s(buf, v, n)')
        elif item.type == 'bool':
            self.line('_put_bools(buf, v)')
        elif size == 1 and code == 'B':
            self.line('_put_octets(buf, v)')
        else:
            self.line(f'_put_numbers(buf, v, {"<" + _DTYPE_CODES[code]!r})')
        if size >= 4:
            self.rest, self.modulus = 0, 4
        else:
            self.unknown()


class _DecoderSource(_Source):
    """The decoder of one type and byte order: ``decode(data) -> Fields``."""

    def __init__(self, endian: str):
        super().__init__({})
        self.endian = endian
        self.run: list[tuple[str, str, str]] = []
        self.run_size = 0

    def pad_to(self, align: int) -> None:
        padding = self.static_pad(align)
        if padding is None:
            self.flush()
            self.line(f'pos += (4 - pos) & {align - 1}')
            self.rest, self.modulus = 0, align
        elif padding:
            if self.run:
                self.run.append(('', f'{padding}x', ''))
                self.run_size += padding
            else:
                self.line(f'pos += {padding}')
            self.advance(padding)

    def flush(self) -> None:
        if not self.run:
            return
        fmt = self.endian + ''.join(code for _, code, _ in self.run)
        unpacker = self.const(struct.Struct(fmt), 'S')
        named = [(where, var) for where, _, var in self.run if var]
        ends, end = [], 0
        for where, code, _ in self.run:
            end += struct.calcsize('<' + code)
            if where:
                ends.append((where, end))
        self.spot(tuple(ends))
        targets = ', '.join(var for _, var in named)
        self.line(f'{targets}, = {unpacker}.unpack_from(data, pos)')
        self.line(f'pos += {self.run_size}')
        self.run, self.run_size = [], 0

    def message(self, msgtype: MsgType, path: list[str]) -> str:
        """Lines that decode the fields of ``msgtype``; returns the variable of its Fields."""
        values = []
        for item in msgtype.fields:
            values.append((item.name, self.field(item, [*path, f'.{item.name}'])))
        self.flush()
        out = self.var('m')
        self.line(f'{out} = _new_fields({{{", ".join(f"{n!r}: {v}" for n, v in values)}}})')
        return out

    def array_dtype(self, code: str) -> tuple[str, bool]:
        dtype = self.endian + _DTYPE_CODES[code]
        return dtype, self.endian != _NATIVE and _DTYPE_CODES[code][1] != '1'

    def field(self, item: Field, path: list[str]) -> str:
        where = _template(path)
        out = self.var('v')
        if not item.is_array and item.nested is None and item.type in PRIMITIVES:
            code, size = PRIMITIVES[item.type]
            self.pad_to(size)
            self.run.append((where, code, out))
            self.run_size += size
            self.advance(size)
            return out
        self.flush()
        if not item.is_array and item.nested is not None:
            return self.message(item.nested, path)
        if item.type == 'string' and not item.is_array:
            self.pad_to(4)
            self.spot(where)
            self.line('n = U32(data, pos)[0]; pos += 4; end = pos + n')
            self.line('if end > size: raise ValueError(f"the string needs bytes up to {end}")')
            self.line(f'{out} = data[pos:end - 1].decode() if n else ""; pos = end')
            self.unknown()
            return out
        self.spot(where)
        if item.sequence:
            self.pad_to(4)
            self.line('n = U32(data, pos)[0]; pos += 4')
            self.line('if n > size - pos: raise ValueError(f"a count of {n} elements")')
            self.rest, self.modulus = 0, 4
        else:
            self.line(f'n = {item.length}')
        if item.nested is not None:
            index, items = self.var('i'), self.var('l')
            self.line(f'{items} = []')
            self.line(f'for {index} in range(n):')
            self.indent += 1
            self.unknown()
            element = self.message(item.nested, [*path, f'[{{{index}}}]'])
            self.line(f'{items}.append({element})')
            self.indent -= 1
            self.line(f'{out} = {items}')
            self.unknown()
            return out
        if item.type == 'string':
            self.line(f'{out}, pos = _get_strings(data, pos, n, {self.const(self.u32(), "S")})')
            self.unknown()
            return out
        code, size = PRIMITIVES[item.type]
        dtype, swap = self.array_dtype(code)
        self.line('if n:')
        if size > 1:
            self.line(f'    pos += (4 - pos) & {size - 1}')
        self.line(f'    end = pos + {size} * n')
        self.line('    if end > size: raise ValueError(f"{n} elements need bytes up to {end}")')
        view = f'_frombuffer(data, {self.const(np.dtype(dtype), "T")}, n, pos)'
        if swap:
            view += f'.astype({self.const(np.dtype(_NATIVE + _DTYPE_CODES[code]), "T")})'
        if item.type == 'bool':   # a view of the bytes when they are 0 and 1 (as written)
            self.line(f'    {out} = _bools(data, pos, end, n); pos = end')
        else:
            self.line(f'    {out} = {view}; pos = end')
        empty = np.empty(0, dtype=bool if item.type == 'bool' else _NATIVE + _DTYPE_CODES[code])
        empty.flags.writeable = False
        self.line(f'else: {out} = {self.const(empty, "E")}')
        if size >= 4:
            self.rest, self.modulus = 0, 4
        else:
            self.unknown()
        return out

    def u32(self) -> struct.Struct:
        return struct.Struct(self.endian + 'I')


_COMMON: dict[str, Any] = {
    '_U32': _U32, '_getter': _getter, '_put_f64s': _put_f64s, '_put_numbers': _put_numbers,
    '_put_bools': _put_bools, '_put_octets': _put_octets, '_put_strings': _put_strings,
    '_put_strings_padded': _put_strings_padded, '_get_strings': _get_strings,
    '_new_fields': _new_fields, '_bools': _bools, '_frombuffer': np.frombuffer,
    '_encode_error': _encode_error,
    '_decode_error': _decode_error, 'MessageError': MessageError, 'struct': struct,
}


def _compile(source: str, namespace: dict[str, Any], name: str) -> Callable[..., Any]:
    scope = {**_COMMON, **namespace}
    exec(compile(source, f'<codec {name}>', 'exec'), scope)  # the generated source above
    function: Callable[..., Any] = scope['run']
    return function


def _encoder(msgtype: MsgType, pad: bytes) -> tuple[Callable[[Any], bytes], str]:
    gen = _EncoderSource(msgtype, pad)
    gen.namespace['_PAD'] = pad
    gen.namespace['_HEAD'] = b'\x00\x01\x00\x00'
    gen.line(f'g0 = _getter(m, {gen.names_of(msgtype)}, '
             f'{msgtype.name!r})')
    gen.message(msgtype, 'g0', [])
    gen.flush()
    body = gen.lines
    gen.namespace['SPOTS'] = tuple(gen.spots)
    source = '\n'.join([
        'def run(m):',
        '    buf = bytearray(_HEAD)',
        '    at = 0',
        '    try:',
        *('    ' + line for line in body),
        '    except Exception as exc:',
        f'        raise _encode_error({msgtype.name!r}, SPOTS[at] if SPOTS else "", '
        'locals(), exc) from None',
        '    return bytes(buf)',
        ''])
    return _compile(source, gen.namespace, msgtype.name), source


def _decoder(msgtype: MsgType, endian: str) -> tuple[Callable[[bytes], Fields], str]:
    gen = _DecoderSource(endian)
    gen.namespace['U32'] = struct.Struct(endian + 'I').unpack_from
    result = gen.message(msgtype, [])
    body = gen.lines
    gen.namespace['SPOTS'] = tuple(gen.spots) or ('',)
    source = '\n'.join([
        'def run(data):',
        '    size = len(data)',
        '    pos = 4',
        '    at = 0',
        '    try:',
        *('    ' + line for line in body),
        '    except (struct.error, ValueError, IndexError, OverflowError, MemoryError) as exc:',
        f'        raise _decode_error({msgtype.name!r}, SPOTS[at], locals(), data, exc) '
        'from None',
        f'    return {result}',
        ''])
    return _compile(source, gen.namespace, msgtype.name), source


class Codec:
    """The CDR encoder and decoders of one message type (see the module's description).

    :param msgtype: its field table
    :param pad_byte: the value written into padding (0, as rclpy and rosbags read it; a
        test writes another to tell padding from data)
    """

    def __init__(self, msgtype: MsgType, *, pad_byte: int = 0):
        self.type = msgtype
        self.encode_fields, encode_source = _encoder(msgtype, bytes([pad_byte]) * 8)
        self._little, decode_source = _decoder(msgtype, '<')
        self._big, _ = _decoder(msgtype, '>')
        self.source = encode_source + '\n' + decode_source

    def encode(self, value: Any) -> bytes:
        """The serialised message (encapsulation header first) of a dict of its fields or
        an object with them as attributes.

        :raises MessageError: naming the field that cannot be written
        """
        return self.encode_fields(value)

    def decode(self, data: bytes | bytearray | memoryview) -> Fields:
        """The fields of a serialised message (either byte order).

        :raises MessageError: naming the field where the bytes end or are garbled
        """
        raw = bytes(data)   # no copy for bytes
        if len(raw) < 4 or raw[0] != 0 or raw[1] not in (0, 1):
            raise MessageError(self.type.name, '', 'not a CDR-encoded message (its first '
                               f'bytes are {raw[:4].hex(" ") or "missing"})')
        return self._little(raw) if raw[1] == 1 else self._big(raw)


@functools.cache
def codec(name: str) -> Codec:
    """The codec of a message type, compiled once.

    :param name: ``'Scenario'`` (an fcw_msgs type), ``'std_msgs/Header'``, ...
    """
    msgtype = message_type(name)
    if msgtype.name != name:
        return codec(msgtype.name)
    return Codec(msgtype)


def encode(name: str, value: Any) -> bytes:
    """The serialised message of type ``name`` (see :meth:`Codec.encode`)."""
    return codec(name).encode(value)


def decode(name: str, data: bytes | bytearray | memoryview) -> Fields:
    """The fields of a serialised message of type ``name`` (see :meth:`Codec.decode`)."""
    return codec(name).decode(data)
