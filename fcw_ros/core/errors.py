# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""One exception hierarchy for the whole project."""

from __future__ import annotations


class FcwError(Exception):
    """Base class of every error raised by fcw_ros.

    Every subclass pickles with its fields (a worker process sends its error to the one
    that started it), whatever its constructor takes.
    """

    def __reduce__(self) -> tuple[object, ...]:
        return (_restored, (type(self), self.args, dict(self.__dict__)))


def _restored(cls: type[FcwError], args: tuple[object, ...], state: dict[str, object]
              ) -> FcwError:
    """An error of class ``cls`` with its ``args`` and fields, its constructor not called."""
    error = Exception.__new__(cls)
    error.args = args
    error.__dict__.update(state)
    return error


class CaseError(FcwError, ValueError):
    """A case violates SPEC.md section 1.

    :param case_id: id of the offending case ('?' when it has none yet)
    :param field: dotted path of the offending field, e.g. ``car.track.speed``
    :param reason: what is wrong with it
    :param source: optional origin, e.g. ``cases.jsonl:12``
    """

    def __init__(self, case_id: str, field: str, reason: str, *, source: str | None = None):
        self.case_id = case_id
        self.field = field
        self.reason = reason
        self.source = source
        where = f'{source}: ' if source else ''
        super().__init__(f'{where}case {case_id!r}: field {field!r}: {reason}')


class ParameterError(FcwError, ValueError):
    """An invalid simulation parameter (FOV, trigger, reaction, range, ...)."""

    def __init__(self, name: str, reason: str):
        self.name = name
        self.reason = reason
        super().__init__(f'parameter {name!r}: {reason}')


class FormatError(FcwError, ValueError):
    """A file (case file, CSV, bag) that cannot be read at all, or a bad line in it."""

    def __init__(self, path: str, reason: str, *, line: int | None = None,
                 field: str | None = None):
        self.path = path
        self.line = line
        self.field = field
        self.reason = reason
        where = path if line is None else f'{path}:{line}'
        what = f'field {field!r}: ' if field else ''
        super().__init__(f'{where}: {what}{reason}')


class OutputError(FcwError):
    """An output path that cannot be written, found before the work or while writing.

    :param path: the file or directory
    :param reason: what is wrong (``is a file, not a directory``, ``No space left on
        device``, ...)
    :param kept: what is on disk after the error and still readable, if anything (e.g.
        ``its first 120 rows are complete``)
    """

    def __init__(self, path: str, reason: str, *, kept: str = ''):
        self.path = path
        self.reason = reason
        self.kept = kept
        super().__init__(f'cannot write {path}: {reason}' + (f'; {kept}' if kept else ''))
