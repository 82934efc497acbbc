# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The binary case store: validated cases in one file that loads in a fraction of a second.

fcw-case/1 JSON Lines stays the exchange format; the store is a cache of cases already
validated (the default synthetic population is kept in one, ``generate --out X.fcwstore``
writes one, and every case-reading command reads it through
:func:`fcw_ros.io.read.read_cases`, which recognises it by its magic bytes, :func:`is_store`).

Layout (version 1, little-endian; docs/scale.md says why not Parquet):

====================  ==========================================================
bytes 0-7             magic ``\\x89FCWCS\\r\\n``
bytes 8-11, 12-15     format version (uint32, 1), reserved (0)
bytes 16-23, 24-31    header length H, payload length P (uint64)
bytes 32-35, 36-39    CRC-32 of the header, CRC-32 of the payload (uint32)
40 .. 40+H            header: UTF-8 JSON, ``{"format": "fcw-case-store/1", "cases": [...]}``,
                      per case every scalar field of :class:`~fcw_ros.core.case.Case`,
                      the box sizes, the occluders, and where its arrays are in the payload
40+H .. 40+H+P        payload: the track arrays as float64, case after case
                      (``t`` once when car and cyclist share the time grid, else each
                      agent's own), then ``x, y, yaw, speed`` of car and cyclist
====================  ==========================================================

Every float is kept bit for bit (raw float64 in the payload; shortest round-trip
``repr`` in the JSON header). A file whose length, magic, version, checksums or structure
do not match is refused with one :class:`~fcw_ros.core.errors.FormatError` that says
which (a truncated or corrupted file never yields cases).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
import dataclasses
import json
import os
from pathlib import Path
import struct
import threading
from typing import Any
import zlib

import numpy as np

from fcw_ros.core.case import Agent, Case, Occluder, Track
from fcw_ros.core.errors import FormatError
from fcw_ros.core.outputs import atomic_output
from fcw_ros.io.cases import LoadResult

__all__ = ['FORMAT', 'MAGIC', 'STORE_SUFFIX', 'decode_store', 'encode_store', 'is_store',
           'load_store', 'sniff', 'write_store']

MAGIC = b'\x89FCWCS\r\n'
"""First bytes of a case store: a non-ASCII byte first (never text), then CR LF (caught
by a text-mode transfer)."""
FORMAT = 'fcw-case-store/1'
VERSION = 1
STORE_SUFFIX = '.fcwstore'
"""File name ending of case stores (the reader goes by :data:`MAGIC`, not by the name)."""

_PREFIX = struct.Struct('<8sIIQQII')
_FIELDS = ('x', 'y', 'yaw', 'speed')
_STRUCTURED = ('car', 'cyclist', 'occluders')


def is_store(path: str | os.PathLike[str]) -> bool:
    """True when ``path`` is a file that starts with the store's magic bytes."""
    try:
        with open(path, 'rb') as handle:
            return handle.read(len(MAGIC)) == MAGIC
    except OSError:
        return False


sniff = is_store


def _scalars(case: Case) -> dict[str, Any]:
    """Every field of the case but the agents and occluders, JSON-ready."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(case):
        if f.name in _STRUCTURED:
            continue
        value = getattr(case, f.name)
        out[f.name] = dict(value) if f.name == 'meta' else value
    return out


def write_store(path: str | os.PathLike[str], cases: Iterable[Case]) -> int:
    """Write cases into a store (to a temporary name, then moved into place).

    :param path: the file (by convention ending in :data:`STORE_SUFFIX`)
    :param cases: validated cases, stored in this order
    :returns: the number of cases written
    :raises FormatError: a case field that JSON cannot hold exactly
    """
    target = Path(path)
    data, count = _encode(cases, str(target))
    with atomic_output(target, binary=True) as handle:   # whole or not at all
        handle.write(data)
    return count


def encode_store(cases: Iterable[Case]) -> bytearray:
    """The bytes of a store holding ``cases`` (what :func:`write_store` writes), e.g. to
    send a chunk of cases to a Dask worker; :func:`decode_store` reads them back.

    :raises FormatError: a case field that JSON cannot hold exactly
    """
    return _encode(cases, 'cases')[0]


def _encode(cases: Iterable[Case], name: str) -> tuple[bytearray, int]:
    entries: list[dict[str, Any]] = []
    arrays: list[np.ndarray[Any, Any]] = []
    offset = 0
    for case in cases:
        car_t, cyc_t = case.car.track.t, case.cyclist.track.t
        shared = car_t.shape == cyc_t.shape and bool(
            np.array_equal(car_t.view(np.uint64), cyc_t.view(np.uint64)))
        parts = [car_t, *(getattr(case.car.track, n) for n in _FIELDS)]
        if not shared:
            parts.append(cyc_t)
        parts.extend(getattr(case.cyclist.track, n) for n in _FIELDS)
        entry = _scalars(case)
        entry['car'] = [case.car.length, case.car.width, len(car_t)]
        entry['cyclist'] = [case.cyclist.length, case.cyclist.width, len(cyc_t)]
        entry['occluders'] = [[o.id, o.kind, o.polygon.tolist()] for o in case.occluders]
        entry['at'] = offset
        entry['shared_t'] = shared
        entries.append(entry)
        for part in parts:
            arrays.append(part)
            offset += int(part.shape[0])
    try:
        header = json.dumps({'format': FORMAT, 'n_cases': len(entries), 'cases': entries},
                            allow_nan=False, separators=(',', ':')).encode('utf-8')
    except (TypeError, ValueError) as exc:
        raise FormatError(name, f'cannot store these cases: {exc}') from None
    # one buffer, the arrays copied once straight into it (a chunk for a Dask worker is
    # about 9 MB: each extra copy of it costs milliseconds)
    start = _PREFIX.size + len(header)
    data = bytearray(start + 8 * offset)
    data[_PREFIX.size:start] = header
    payload = memoryview(data)[start:]
    if arrays:
        np.concatenate(arrays, out=np.frombuffer(payload, dtype='<f8'))
    _PREFIX.pack_into(data, 0, MAGIC, VERSION, 0, len(header), len(payload),
                      zlib.crc32(header), zlib.crc32(payload))
    payload.release()
    return data, len(entries)


def _read(path: Path) -> bytes:
    name = str(path)
    try:
        with open(path, 'rb') as handle:
            return handle.read()
    except OSError as exc:
        raise FormatError(name, f'cannot read ({exc.strerror or exc})') from None


def _decode(data: bytes | bytearray, name: str) -> list[Case]:
    """The cases of store bytes, every check made (module docstring).

    The payload's checksum and the finite check of its values run in a thread while the
    header is parsed and the cases are built (``zlib.crc32`` and numpy release the GIL:
    about 45 ms of the 0.3 s of loading the default population on the 2-core machine);
    no case is returned before both passed, and a payload that fails them is reported as
    such whatever else is wrong.
    """
    if len(data) < _PREFIX.size or not data.startswith(MAGIC):
        raise FormatError(name, 'not a case store (no fcw case-store magic bytes)')
    _, version, _, n_header, n_payload, crc_header, crc_payload = _PREFIX.unpack_from(data)
    if version != VERSION:
        raise FormatError(name, f'case store version {version} is not supported (this '
                          f'fcw_ros reads version {VERSION})')
    expected = _PREFIX.size + n_header + n_payload
    if len(data) != expected:
        raise FormatError(name, f'truncated or extended case store: {len(data)} bytes, the '
                          f'header says {expected}')
    header = data[_PREFIX.size:_PREFIX.size + n_header]
    payload = memoryview(data)[_PREFIX.size + n_header:]
    if zlib.crc32(header) != crc_header:
        raise FormatError(name, 'corrupted case store: the header checksum (CRC-32) does '
                          'not match')
    if n_payload % 8:   # (the checksum first, as for any other payload)
        if zlib.crc32(payload) != crc_payload:
            raise FormatError(name, 'corrupted case store: the payload checksum (CRC-32) '
                              'does not match')
        raise FormatError(name, 'corrupted case store: payload is not float64 values')
    values = np.frombuffer(payload, dtype='<f8')
    found: dict[str, Any] = {}

    def check_payload() -> None:
        found['crc'] = zlib.crc32(payload)
        found['finite'] = bool(np.isfinite(values).all())

    checker = threading.Thread(target=check_payload, name='case-store-check', daemon=True)
    checker.start()
    cases: list[Case] = []
    problem: FormatError | None = None
    try:
        cases = _cases(_meta(header, name), values, name)
    except FormatError as exc:
        problem = exc
    finally:
        checker.join()
    if found.get('crc') != crc_payload:
        raise FormatError(name, 'corrupted case store: the payload checksum (CRC-32) does '
                          'not match')
    if not found.get('finite'):
        raise FormatError(name, 'corrupted case store: a stored value is not finite')
    if problem is not None:
        raise problem
    return cases


def _meta(header: bytes | bytearray, name: str) -> dict[str, Any]:
    try:
        meta = json.loads(header)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise FormatError(name, f'corrupted case store header ({exc})') from None
    if not isinstance(meta, dict) or meta.get('format') != FORMAT or not isinstance(
            meta.get('cases'), list):
        raise FormatError(name, f'case store header is not {FORMAT}')
    return meta


def _case(entry: dict[str, Any], values: np.ndarray[Any, Any], name: str,
          index: int) -> Case:
    try:
        car_len, car_wid, n_car = entry['car']
        cyc_len, cyc_wid, n_cyc = entry['cyclist']
        at = int(entry['at'])
        n_needed = 5 * n_car + 4 * n_cyc + (0 if entry['shared_t'] else n_cyc)
        if at < 0 or at + n_needed > values.shape[0] or (entry['shared_t'] and
                                                         n_car != n_cyc):
            raise ValueError('arrays out of range')

        def take(n: int) -> np.ndarray[Any, Any]:
            nonlocal at
            part = values[at:at + n]
            at += n
            return part

        car_t = take(n_car)
        car = Track(car_t, take(n_car), take(n_car), take(n_car), take(n_car))
        cyc_t = car_t if entry['shared_t'] else take(n_cyc)
        cyclist = Track(cyc_t, take(n_cyc), take(n_cyc), take(n_cyc), take(n_cyc))
        occluders = tuple(Occluder(str(i), str(k), np.asarray(p, dtype=np.float64))
                          for i, k, p in entry['occluders'])
        scalars = {key: value for key, value in entry.items()
                   if key not in (*_STRUCTURED, 'at', 'shared_t')}
        return Case(car=Agent(float(car_len), float(car_wid), car),
                    cyclist=Agent(float(cyc_len), float(cyc_wid), cyclist),
                    occluders=occluders, **scalars)
    except (KeyError, TypeError, ValueError) as exc:
        case_id = entry.get('case_id', '?') if isinstance(entry, dict) else '?'
        raise FormatError(name, f'corrupted case store: case {index} ({case_id!r}) is '
                          f'malformed ({exc})') from None


def load_store(path: str | os.PathLike[str], **options: Any) -> LoadResult:
    """Every case of a store.

    The cases were validated when they were made (the store holds only
    :class:`~fcw_ros.core.case.Case` objects); the reader checks the checksums, the
    structure and that every stored value is finite.

    :param path: the store
    :param options: accepted and ignored (the options of other readers, e.g. ``workers``)
    :raises FormatError: not a store, another version, truncated, corrupted
    """
    del options
    name = str(path)
    return LoadResult(cases=_decode(_read(Path(path)), name), errors=[], source=name)


def decode_store(data: bytes | bytearray, name: str = 'cases') -> list[Case]:
    """The cases of store bytes (from :func:`encode_store`), checked as
    :func:`load_store` checks a file.

    :param name: names the bytes in an error
    :raises FormatError: not a store, another version, truncated, corrupted
    """
    return _decode(data, name)


def _cases(meta: dict[str, Any], values: np.ndarray[Any, Any], name: str) -> list[Case]:
    return [_case(entry, values, name, i) for i, entry in enumerate(meta['cases'])]


def read_store_cases(path: str | os.PathLike[str]) -> Sequence[Case]:
    """The cases of a store (see :func:`load_store`)."""
    return load_store(path).cases
