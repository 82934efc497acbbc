# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The one case reader: :func:`read_cases` reads every case source, chosen by content.

``sweep --cases``, ``python -m fcw_ros.core --cases``, ``render --cases`` and the
``case_player`` node all read through it. The kind of source is told from what the path
holds, not only from its name (:func:`sniff`):

- ``jsonl``: fcw-case/1 JSON Lines, plain or gzip (first non-blank character ``{``);
- ``store``: the binary case store of :mod:`fcw_ros.io.store` (by its own sniffer);
- ``csv``: a CSV cases or samples table (a header with ``case_id`` and ``car_length``, or
  ``participant`` and ``t``), or a folder with ``cases.csv``;
- ``pcm``: a PCM table (a header with ``FALL``/``CASEID`` and ``BETNR``/``PARTID``), or a
  folder with ``participant_data.csv``;
- ``bag``: an MCAP file (magic bytes) or a rosbag2 folder: a scenario bag, else a pose bag;
- ``openscenario``: XML whose root element is ``OpenSCENARIO``;
- ``commonroad``: XML whose root element is ``commonRoad``.

A file of another kind is ONE :class:`~fcw_ros.core.errors.FormatError` that says what it
looks like. On every loaded case the reader then runs the contact check of
:func:`fcw_ros.core.conflict.contact_problem` (a crash without contact is an error with
its minimum gap) and the plausibility warnings of :mod:`fcw_ros.io.plausibility`, and it
groups the errors of one field: several errors of the same file, case and field become
one error with their count and the first rows.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
import gzip
import importlib
import os
from pathlib import Path
import re
from typing import Any
import zlib

from fcw_ros.core.conflict import contact_problems
from fcw_ros.core.errors import CaseError, FcwError, FormatError
from fcw_ros.io.cases import CaseFormatError, LoadResult
from fcw_ros.io.plausibility import case_warnings, collecting, LoadWarning, surely_plausible

__all__ = ['ReadResult', 'SOURCE_KINDS', 'add_reader_arguments', 'group_errors', 'read_cases',
           'reader_options', 'sniff']

SOURCE_KINDS = ('jsonl', 'store', 'csv', 'pcm', 'bag', 'openscenario', 'commonroad')
_HEAD_BYTES = 64 * 1024
_MCAP_MAGIC = b'\x89MCAP'
_SQLITE_MAGIC = b'SQLite format 3\x00'
_GZIP_MAGIC = b'\x1f\x8b'
_XML_SKIP = re.compile(r'\s*(<\?.*?\?>|<!--.*?-->|<!DOCTYPE[^>]*>)', re.S)
_XML_ROOT = re.compile(r'\s*<([A-Za-z_][\w.:-]*)')
_PCM_TABLES = ('participant_data', 'dynamics')
_SHOWN_ROWS = 5
_LINE_RE = re.compile(r'^(.*):(\d+)$')


@dataclass
class ReadResult(LoadResult):
    """A :class:`~fcw_ros.io.cases.LoadResult` with the warnings and the kind of source.

    :param warnings: plausibility warnings and notes of the importers (the cases run)
    :param kind: the kind of source read (one of :data:`SOURCE_KINDS`)
    """

    warnings: list[LoadWarning] = field(default_factory=list)
    kind: str = ''


def _head(path: Path) -> bytes:
    try:
        with open(path, 'rb') as handle:
            head = handle.read(_HEAD_BYTES)
    except OSError as exc:
        raise FormatError(str(path), f'cannot read ({exc.strerror or exc})') from None
    if head.startswith(_GZIP_MAGIC):
        try:
            with gzip.open(path, 'rb') as handle:
                return handle.read(_HEAD_BYTES)
        except (EOFError, OSError, zlib.error) as exc:
            raise FormatError(str(path), f'corrupt or truncated gzip stream ({exc})') from None
    return head


def _store_module() -> Any:
    try:
        return importlib.import_module('fcw_ros.io.store')
    except ImportError:
        return None


def _is_store(path: Path) -> bool:
    store = _store_module()
    if store is None:
        return False
    for name in ('is_store', 'sniff'):
        check = getattr(store, name, None)
        if callable(check):
            return bool(check(path))
    return False


def _xml_root(text: str) -> str | None:
    position = 0
    while True:
        match = _XML_SKIP.match(text, position)
        if not match:
            break
        position = match.end()
    root = _XML_ROOT.match(text, position)
    return root.group(1).split(':')[-1] if root else None


def _header_kind(first_line: str) -> str | None:
    cells = {c.strip().strip('"').lower() for c in re.split(r'[,;\t]', first_line)}
    if {'case_id', 'participant', 't'} <= cells or {'case_id', 'car_length'} <= cells:
        return 'csv'
    if ({'fall', 'caseid'} & cells) and ({'betnr', 'partid'} & cells):
        return 'pcm'
    if {'case_id', 'occluder_id', 'vertex'} <= cells:
        return 'csv'
    if 'fall' in cells and ({'lineno', 'scenario', 'weight'} & cells):
        return 'pcm'
    return None


def _describe(text: str) -> str:
    line = text.split('\n', 1)[0].strip()
    return repr(line[:60] + ('...' if len(line) > 60 else ''))


def sniff(source: str | os.PathLike[str]) -> str:
    """The kind of case source at ``source`` (one of :data:`SOURCE_KINDS`).

    :raises FormatError: missing, unreadable, or not a case source (one error saying what
        the file looks like)
    """
    path = Path(source)
    name = str(path)
    if not path.exists():
        raise FormatError(name, 'no such file or directory')
    if path.is_dir():
        if (path / 'metadata.yaml').is_file() or any(path.glob('*.mcap')) \
                or any(path.glob('*.db3')):
            return 'bag'
        if (path / 'cases.csv').is_file():
            return 'csv'
        if any((path / f'{table}.csv').is_file() for table in _PCM_TABLES):
            return 'pcm'
        if _is_store(path):
            return 'store'
        raise FormatError(name, 'a directory that holds no case source (expected a rosbag2 '
                                'bag, cases.csv + samples.csv, or PCM tables such as '
                                'participant_data.csv)')
    if _is_store(path):
        return 'store'
    raw = _head(path)
    if raw.startswith(_MCAP_MAGIC) or raw.startswith(_SQLITE_MAGIC):
        return 'bag'
    if not raw.strip():
        raise FormatError(name, 'empty file: no case data')
    if raw.startswith(b'\xef\xbb\xbf'):
        raw = raw[3:]
    if raw.startswith((b'\xff\xfe', b'\xfe\xff')):
        raise FormatError(name, 'UTF-16 text: save it as UTF-8')
    # JSON Lines with a damaged byte (a NUL in a line) are still JSON Lines: the reader
    # reports that line and reads the others
    looks_jsonl = raw.lstrip().startswith(b'{') or b'\n{"' in raw
    if b'\x00' in raw[:4096] and not looks_jsonl:
        raise FormatError(name, f'a binary file (starts with {raw[:8]!r}), not a case source '
                                f'of a known kind ({", ".join(SOURCE_KINDS)})')
    text = raw.decode('utf-8', errors='replace').lstrip()
    if text.startswith('<'):
        root = _xml_root(text)
        if root == 'OpenSCENARIO':
            return 'openscenario'
        if root == 'commonRoad':
            return 'commonroad'
        raise FormatError(name, f'an XML file with root element <{root}>, not a case source '
                                '(OpenSCENARIO files have the root <OpenSCENARIO>, CommonRoad '
                                'scenarios <commonRoad>)')
    if text.startswith('{') or any(line.lstrip().startswith('{"')
                                   for line in text.split('\n')[1:]):
        # (a JSON Lines file whose first line is broken: the reader reports that line)
        return 'jsonl'
    if text.startswith('['):
        raise FormatError(name, 'a JSON array, not JSON Lines: write one case object per line '
                                '(fcw-case/1, docs/SPEC.md section 1)')
    kind = _header_kind(text.split('\n', 1)[0])
    if kind is not None:
        return kind
    raise FormatError(name, f'not a case source of a known kind (starts with {_describe(text)});'
                            ' expected fcw-case/1 JSON Lines, the case store, CSV or PCM tables,'
                            ' a bag, OpenSCENARIO or CommonRoad (docs/import.md)')


def _csv(path: Path, options: dict[str, Any]) -> LoadResult:
    from fcw_ros.io.csv_import import load_csv_cases  # noqa: PLC0415

    folder = path if path.is_dir() else path.parent
    cases_csv = folder / 'cases.csv'
    samples_csv = folder / 'samples.csv'
    if not path.is_dir() and path.name.lower() not in ('cases.csv', 'samples.csv',
                                                       'occluders.csv'):
        raise FormatError(str(path), 'a CSV case table: give the folder (or cases.csv) '
                                     'holding cases.csv and samples.csv (docs/import.md)')
    for needed in (cases_csv, samples_csv):
        if not needed.is_file():
            raise FormatError(str(path), f'CSV cases need {needed} (docs/import.md)')
    occluders = folder / 'occluders.csv'
    return load_csv_cases(cases_csv, samples_csv, occluders if occluders.is_file() else None,
                          **options)


def _pcm(path: Path, options: dict[str, Any]) -> LoadResult:
    from fcw_ros.io.pcm import load_pcm_cases  # noqa: PLC0415

    return load_pcm_cases(path if path.is_dir() else path.parent, **options)


def _bag(path: Path, options: dict[str, Any]) -> LoadResult:
    from fcw_ros.io.bag import read_scenarios  # noqa: PLC0415

    result: LoadResult = read_scenarios(path)
    if not result.cases and not result.errors:
        from fcw_ros.io.pose_bag import load_pose_bag  # noqa: PLC0415

        result = load_pose_bag(path, **options)
    return result


def _jsonl(path: Path, options: dict[str, Any]) -> LoadResult:
    from fcw_ros.io.cases import load_cases  # noqa: PLC0415

    return load_cases(path, **options)


def _store(path: Path, options: dict[str, Any]) -> LoadResult:
    store = _store_module()
    for name in ('load_store', 'read_store', 'load_cases'):
        reader = getattr(store, name, None)
        if callable(reader):
            result: LoadResult = reader(path, **options)
            return result
    raise FormatError(str(path), 'fcw_ros.io.store has no reader')


def _importer(module: str, function: str, what: str) -> Callable[[Path, dict[str, Any]],
                                                                  LoadResult]:
    def read(path: Path, options: dict[str, Any]) -> LoadResult:
        try:
            loader = getattr(importlib.import_module(module), function)
        except (ImportError, AttributeError):
            raise FormatError(str(path), f'{what} files cannot be read by this installation '
                                         f'({module}.{function} is missing)') from None
        result: LoadResult = loader(path, **options)
        return result
    return read


_openscenario = _importer('fcw_ros.io.openscenario', 'load_openscenario', 'OpenSCENARIO')
_commonroad = _importer('fcw_ros.io.commonroad', 'load_commonroad', 'CommonRoad')


_READERS: dict[str, Callable[[Path, dict[str, Any]], LoadResult]] = {
    'jsonl': _jsonl, 'store': _store, 'csv': _csv, 'pcm': _pcm, 'bag': _bag,
    'openscenario': _openscenario, 'commonroad': _commonroad,
}


def _error_key(error: FcwError) -> tuple[str, str, str, int | None] | None:
    if isinstance(error, CaseFormatError):
        return (error.path, error.case_id, error.field or '', error.line)
    if isinstance(error, CaseError):
        match = _LINE_RE.match(error.source or '')
        if match:
            return (match.group(1), error.case_id, error.field, int(match.group(2)))
        return (error.source or '', error.case_id, error.field, None)
    if isinstance(error, FormatError) and error.line is not None:
        return (error.path, getattr(error, 'case_id', '?'), error.field or '', error.line)
    return None


def group_errors(errors: Sequence[FcwError]) -> list[FcwError]:
    """Errors of one file, case and field (with a line each) merged into one error.

    The merged error is a :class:`~fcw_ros.core.errors.CaseError` with the count, the first
    reason and the first rows; it stands at the place of the first of them. Errors alone
    in their group are kept as they are.
    """
    groups: dict[tuple[str, str, str], list[tuple[int, FcwError]]] = {}
    order: list[tuple[str, str, str] | int] = []
    for index, error in enumerate(errors):
        key = _error_key(error)
        if key is None or key[3] is None:
            order.append(index)
            continue
        group = key[:3]
        if group not in groups:
            groups[group] = []
            order.append(group)
        groups[group].append((key[3], error))
    out: list[FcwError] = []
    for item in order:
        if isinstance(item, int):
            out.append(errors[item])
            continue
        members = groups[item]
        if len(members) == 1:
            out.append(members[0][1])
            continue
        path, case_id, field_name = item
        lines = [line for line, _ in members]
        first = members[0][1]
        reason = getattr(first, 'reason', str(first))
        shown = ', '.join(str(n) for n in lines[:_SHOWN_ROWS])
        more = ', ...' if len(lines) > _SHOWN_ROWS else ''
        out.append(CaseError(case_id, field_name or '(line)',
                             f'{len(members)} rows with errors in this field, the first: '
                             f'{reason} (lines {shown}{more})', source=f'{path}:{lines[0]}'))
    return out


def _distance(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not a number: {text!r}') from None
    if not (value >= 0.0 and value != float('inf')):
        raise argparse.ArgumentTypeError(f'must be a finite number >= 0, got {text!r}')
    return value


def add_reader_arguments(parser: argparse.ArgumentParser) -> None:
    """The reader's options of the commands that take ``--cases`` (sweep, the core's)."""
    parser.add_argument('--conflict-distance', type=_distance, metavar='M', default=None,
                        help='CommonRoad cases: the largest gap (m) at which a car/bicycle '
                             'pair that never touches is kept as a near miss (kind: conflict); '
                             'default 2.0 (assumed, docs/import.md)')


def reader_options(args: argparse.Namespace) -> dict[str, Any]:
    """The keyword arguments of :func:`read_cases` from :func:`add_reader_arguments`."""
    distance = getattr(args, 'conflict_distance', None)
    return {} if distance is None else {'conflict_distance_m': distance}


def read_cases(source: str | os.PathLike[str], *, kind: str | None = None,
               check_contact: bool = True, warn: bool = True, workers: int = 1,
               conflict_distance_m: float | None = None, **options: Any) -> ReadResult:
    """Read the cases of any case source (see the module docstring).

    :param source: a file or a directory
    :param kind: force the kind (one of :data:`SOURCE_KINDS`) instead of sniffing it
    :param check_contact: run :func:`fcw_ros.core.conflict.contact_problem` on every case
        (a failing case becomes an error and is left out)
    :param warn: compute the plausibility warnings
    :param workers: processes that parse JSON Lines (other kinds read in one process)
    :param conflict_distance_m: CommonRoad only: the near-miss threshold of
        :func:`fcw_ros.io.commonroad.load_commonroad` (None: its default)
    :param options: passed on to the importer of that kind (e.g. ``conflict_distance_m``
        for CommonRoad, ``car_size`` for a pose bag)
    :returns: the good cases, the errors (grouped by field), the warnings and the kind
    :raises FormatError: the source cannot be read at all, or is of no known kind
    """
    path = Path(source)
    if kind is None:
        kind = sniff(path)
    elif kind not in _READERS:
        raise FormatError(str(path), f'unknown source kind {kind!r} (one of {SOURCE_KINDS})')
    if kind == 'jsonl' and workers > 1:
        options = {**options, 'workers': workers}
    if kind == 'commonroad' and conflict_distance_m is not None:
        options = {**options, 'conflict_distance_m': conflict_distance_m}
    with collecting() as notes:
        loaded = _READERS[kind](path, dict(options))
    result = ReadResult(source=str(path), kind=kind, warnings=list(notes))
    errors: list[FcwError] = list(loaded.errors)
    problems = (contact_problems(loaded.cases, source=str(path)) if check_contact
                else [None] * len(loaded.cases))
    for case, problem in zip(loaded.cases, problems, strict=True):
        if problem is not None:
            errors.append(problem)
            continue
        result.cases.append(case)
        if warn and not surely_plausible(case):
            result.warnings.extend(case_warnings(case, source=str(path)))
    result.errors = group_errors(errors)
    return result
