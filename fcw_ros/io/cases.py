# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Case files in the ``fcw-case/1`` format: JSON Lines, plain or gzip-compressed.

One JSON object per line, one case per object (SPEC.md section 1). Reading is
tolerant: a line that is not valid JSON or that fails validation becomes an error
naming the file, the line, the case id and the field, and every good case of the
file is still returned. Only a file that cannot be read at all (missing,
unreadable, empty, not gzip although it starts like gzip) raises.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field
import gzip
import json
import os
from pathlib import Path
import re
from typing import IO, Any
import zlib

from fcw_ros.core.case import Case, case_from_dict
from fcw_ros.core.errors import CaseError, FcwError, FormatError

__all__ = [
    'LoadResult',
    'CaseFormatError',
    'ErrorRecord',
    'error_record',
    'iter_cases',
    'load_cases',
    'write_cases',
    'is_gzip',
]

GZIP_MAGIC = b'\x1f\x8b'
GZIP_LEVEL = 6  # measured: a third of the time of level 9 for 3 % more bytes
_CASE_ID_RE = re.compile(r'"case_id"\s*:\s*"((?:[^"\\]|\\.)*)"')
_LINE_RE = re.compile(r':(\d+)$')


@dataclass
class LoadResult:
    """The outcome of reading a case file: the good cases and one error per bad line.

    :param cases: validated cases, in file order
    :param errors: one error per rejected line (:class:`CaseError` for a case that fails
        validation, with ``source='file:line'``; :class:`FormatError` with ``line`` for a
        line that is not a JSON object)
    :param source: the file the cases came from ('' when built otherwise)
    """

    cases: list[Case] = field(default_factory=list)
    errors: list[FcwError] = field(default_factory=list)
    source: str = ''

    @property
    def ok(self) -> bool:
        """True when no line was rejected."""
        return not self.errors

    def __len__(self) -> int:
        return len(self.cases)


@dataclass(frozen=True)
class ErrorRecord:
    """A flat description of a rejected case, for reports and ``errors.txt``.

    :param source: file (and line) the error comes from, '' if unknown
    :param line: 1-based line number, or None
    :param case_id: the case id, '?' if it could not be read
    :param field: dotted path of the offending field, '' if none applies
    :param reason: what is wrong
    """

    source: str
    line: int | None
    case_id: str
    field: str
    reason: str

    def __str__(self) -> str:
        where = f'{self.source}: ' if self.source else ''
        what = f'field {self.field!r}: ' if self.field else ''
        return f'{where}case {self.case_id!r}: {what}{self.reason}'


def error_record(error: FcwError) -> ErrorRecord:
    """Flatten a :class:`CaseError` or :class:`FormatError` into an :class:`ErrorRecord`.

    :param error: an error collected by :func:`load_cases` (or any project error)
    """
    if isinstance(error, CaseError):
        source = error.source or ''
        match = _LINE_RE.search(source)
        line = int(match.group(1)) if match else None
        return ErrorRecord(source, line, error.case_id, error.field, error.reason)
    if isinstance(error, FormatError):
        source = error.path if error.line is None else f'{error.path}:{error.line}'
        case_id = getattr(error, 'case_id', '?')
        return ErrorRecord(source, error.line, case_id, error.field or '', error.reason)
    return ErrorRecord('', None, '?', '', str(error))


def is_gzip(path: str | os.PathLike[str]) -> bool:
    """True if the file starts with the gzip magic bytes (whatever its suffix)."""
    with open(path, 'rb') as handle:
        return handle.read(2) == GZIP_MAGIC


def _guess_case_id(text: str) -> str:
    match = _CASE_ID_RE.search(text)
    if not match:
        return '?'
    try:
        return str(json.loads(f'"{match.group(1)}"'))
    except ValueError:
        return match.group(1)


class CaseFormatError(FormatError):
    """A line of a case file that is not a readable JSON object.

    :param path: the case file
    :param reason: what is wrong with the line
    :param line: 1-based line number
    :param case_id: the case id if it can be made out of the broken text, else '?'
    """

    def __init__(self, path: str, reason: str, *, line: int, case_id: str = '?',
                 field: str | None = None):
        self.case_id = case_id
        super().__init__(path, reason if case_id == '?' else f'case {case_id!r}: {reason}',
                         line=line, field=field)
        self.reason = reason


def _line_error(path: str, line_no: int, reason: str, *, case_id: str = '?') -> FormatError:
    return CaseFormatError(path, reason, line=line_no, case_id=case_id)


def _open_binary(path: str) -> IO[bytes]:
    try:
        if is_gzip(path):
            return gzip.open(path, 'rb')
        return open(path, 'rb')
    except FileNotFoundError:
        raise FormatError(path, 'no such file') from None
    except IsADirectoryError:
        raise FormatError(path, 'is a directory, not a case file') from None
    except OSError as exc:
        raise FormatError(path, f'cannot read ({exc.strerror or exc})') from None


def iter_cases(path: str | os.PathLike[str], *, strict: bool = False
               ) -> Iterator[Case | FcwError]:
    """Stream a case file: yield each good :class:`Case` or, for a bad line, its error.

    Blank lines are skipped. A ``case_id`` seen before is an error for the later line.
    The gzip format is detected by its magic bytes, not by the file name.

    :param path: ``.jsonl`` or ``.jsonl.gz`` file
    :param strict: raise the first line error instead of yielding it
    :raises FormatError: the file is missing, unreadable or holds no case line
    """
    name = os.fspath(path)
    seen: dict[str, int] = {}
    n_lines = 0
    line_no = 0
    with _open_binary(name) as handle:
        lines = iter(handle)
        while True:
            try:
                raw_line = next(lines)
            except StopIteration:
                break
            except (EOFError, zlib.error, gzip.BadGzipFile, OSError) as exc:
                if n_lines == 0:
                    raise FormatError(name, f'corrupt or truncated gzip stream ({exc})') from None
                error = _line_error(name, line_no + 1,
                                    f'corrupt or truncated gzip stream ({exc}); '
                                    'the rest of the file is lost')
                if strict:
                    raise error from None
                yield error
                return
            line_no += 1
            if not raw_line.strip():
                continue
            n_lines += 1
            item = _parse_line(name, line_no, raw_line, seen)
            if strict and isinstance(item, FcwError):
                raise item
            yield item
    if n_lines == 0:
        raise FormatError(name, 'empty file: no case lines')


def _parse_line(path: str, line_no: int, raw_line: bytes, seen: dict[str, int]
                ) -> Case | FcwError:
    try:
        text = raw_line.decode('utf-8').strip()
    except UnicodeDecodeError as exc:
        return _line_error(path, line_no, f'not UTF-8 text ({exc.reason} at byte {exc.start})')
    try:
        raw: Any = json.loads(text)
    except json.JSONDecodeError as exc:
        return _line_error(path, line_no, f'invalid JSON ({exc.msg} at column {exc.colno})',
                           case_id=_guess_case_id(text))
    except RecursionError:
        return _line_error(path, line_no, 'invalid JSON (nested too deeply)',
                           case_id=_guess_case_id(text))
    source = f'{path}:{line_no}'
    try:
        case = case_from_dict(raw, source=source)
    except CaseError as exc:
        return exc
    except (TypeError, ValueError, ArithmeticError, RecursionError) as exc:
        # Not foreseen by the validation: still one bad line, never the whole file.
        case_id = raw.get('case_id') if isinstance(raw, dict) else None
        return CaseError(case_id if isinstance(case_id, str) and case_id else '?', '(case)',
                         f'cannot be read ({type(exc).__name__}: {exc})', source=source)
    first = seen.get(case.case_id)
    if first is not None:
        return CaseError(case.case_id, 'case_id', f'duplicate case id (first on line {first})',
                         source=source)
    seen[case.case_id] = line_no
    return case


def load_cases(path: str | os.PathLike[str], *, strict: bool = False) -> LoadResult:
    """Read a whole ``fcw-case/1`` file (``.jsonl`` or ``.jsonl.gz``).

    :param path: the case file
    :param strict: raise the first bad line instead of collecting it
    :returns: the good cases and one error per bad line (file, line, case id, field)
    :raises FormatError: the file is missing, unreadable or empty
    :raises FcwError: with ``strict``, the first bad line
    """
    result = LoadResult(source=os.fspath(path))
    for item in iter_cases(path, strict=strict):
        if isinstance(item, Case):
            result.cases.append(item)
        else:
            result.errors.append(item)
    return result


def case_to_json(case: Case) -> str:
    """One ``fcw-case/1`` line (without newline); floats keep their exact value (repr)."""
    try:
        return json.dumps(case.to_dict(), allow_nan=False, ensure_ascii=False,
                          separators=(', ', ': '))
    except (TypeError, ValueError) as exc:
        raise CaseError(case.case_id, 'meta', f'not serialisable as JSON ({exc})') from None


def write_cases(path: str | os.PathLike[str], cases: Iterable[Case]) -> int:
    """Write cases as ``fcw-case/1`` JSON Lines, gzip-compressed if the name ends in ``.gz``.

    The file is written to a temporary name beside it and moved into place at the end,
    so a reader never sees half a file. Gzip output is reproducible (no timestamp).

    :param path: destination (``.jsonl`` or ``.jsonl.gz``)
    :param cases: the cases, written in the given order
    :returns: the number of cases written
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp_name = target.with_name(f'.{target.name}.{os.getpid()}.tmp')
    count = 0
    try:
        with open(tmp_name, 'wb') as raw_handle:
            if target.name.endswith('.gz'):
                with gzip.GzipFile(filename='', mode='wb', fileobj=raw_handle,
                                   compresslevel=GZIP_LEVEL, mtime=0) as handle:
                    count = _write_lines(handle, cases)
            else:
                count = _write_lines(raw_handle, cases)
        os.replace(tmp_name, target)
    except BaseException:
        try:
            os.unlink(tmp_name)
        except FileNotFoundError:
            pass
        raise
    return count


def _write_lines(handle: IO[bytes], cases: Iterable[Case]) -> int:
    count = 0
    for case in cases:
        handle.write(case_to_json(case).encode('utf-8'))
        handle.write(b'\n')
        count += 1
    return count
