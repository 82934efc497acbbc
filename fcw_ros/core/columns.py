# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Outcome records as columns: what a sweep hands from the core to its tables.

:class:`OutcomeColumns` holds the rows of ``outcomes.csv`` as numpy columns (floats as
float64, a time that does not exist as NaN; every text column as a small table of values
and one integer code per row). It is a read-only sequence of
:class:`~fcw_ros.core.evaluate.OutcomeRecord` -- indexing or iterating it builds the
records, so every consumer of records takes it as it is -- and the writers of the tables
read its columns instead (:func:`fcw_ros.core.results.format_outcome_rows`, the columnar
:func:`~fcw_ros.core.results.summarize`, the Parquet writer): a sweep of 81,396
simulations then builds no Python object per simulation between the core and the files.

The values are exactly those of the records (float64 both ways; None <-> NaN for the two
optional times), so every table is the same byte for byte whichever form reaches it.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
from dataclasses import dataclass, fields
import math
from typing import Any, overload

import numpy as np
from numpy.typing import NDArray

from fcw_ros.core.evaluate import OutcomeRecord

__all__ = ['FLOAT_COLUMNS', 'OPTIONAL_COLUMNS', 'OutcomeColumns', 'TEXT_COLUMNS',
           'join_records']

FloatArray = NDArray[np.float64]
CodeArray = NDArray[np.int32]

_NAMES = tuple(f.name for f in fields(OutcomeRecord))
#: The float fields of a record (float64 columns); the optional ones are NaN for None.
FLOAT_COLUMNS = ('weight', 'fov_deg', 'trigger_ttc_s', 'reaction_s', 'warning_time_s',
                 'brake_time_s', 'original_impact_speed_mps', 'impact_speed_mps',
                 'speed_reduction_mps', 'probability')
OPTIONAL_COLUMNS = ('warning_time_s', 'brake_time_s')
#: The other fields (``grid_values`` is a tuple of texts, coded as one value).
TEXT_COLUMNS = ('case_id', 'scenario', 'outcome', 'reason', 'brake_source', 'grid_values',
                'reaction_model')
assert set(FLOAT_COLUMNS) | set(TEXT_COLUMNS) == set(_NAMES)


@dataclass(frozen=True, eq=False)
class Coded:
    """A text column: its distinct values and one code (index into them) per row."""

    values: tuple[Any, ...]
    codes: CodeArray

    @classmethod
    def of(cls, items: Iterable[Any]) -> Coded:
        """The column of ``items`` (values in order of first appearance)."""
        listed = items if isinstance(items, (list, tuple)) else list(items)
        values = tuple(dict.fromkeys(listed))   # in order of first appearance
        index = {value: i for i, value in enumerate(values)}
        codes = np.fromiter(map(index.__getitem__, listed), dtype=np.int32, count=len(listed))
        return cls(values, codes)

    def items(self) -> list[Any]:
        """One value per row."""
        values = self.values
        return [values[c] for c in self.codes.tolist()]

    def take(self, rows: NDArray[np.integer[Any]]) -> Coded:
        """The column at ``rows`` (same value table)."""
        return Coded(self.values, self.codes[rows])


class OutcomeColumns(Sequence[OutcomeRecord]):
    """Outcome records as columns (see the module docstring).

    :param floats: :data:`FLOAT_COLUMNS` name -> float64 array, one value per row
    :param texts: :data:`TEXT_COLUMNS` name -> :class:`Coded`
    """

    __slots__ = ('floats', 'texts', '_n', '_prepared')

    def __init__(self, floats: dict[str, FloatArray], texts: dict[str, Coded]):
        n = len(floats['weight'])
        for name in FLOAT_COLUMNS:
            if floats[name].shape != (n,):
                raise ValueError(f'column {name}: {floats[name].shape} values for {n} rows')
        for name in TEXT_COLUMNS:
            if texts[name].codes.shape != (n,):
                raise ValueError(f'column {name}: {texts[name].codes.shape} codes for {n} rows')
        self.floats = floats
        self.texts = texts
        self._n = n
        self._prepared: dict[Hashable, Any] = {}

    # ------------------------------------------------------------------ construction

    @classmethod
    def from_records(cls, records: Iterable[OutcomeRecord]) -> OutcomeColumns:
        """The columns of ``records`` (any records: every model configuration)."""
        if isinstance(records, OutcomeColumns):
            return records
        rows = [tuple(vars(r).values()) for r in records]
        by_name: dict[str, Sequence[Any]] = (
            dict(zip(_NAMES, zip(*rows, strict=True), strict=True)) if rows
            else {name: () for name in _NAMES})
        return cls.from_lists(by_name)

    @classmethod
    def from_lists(cls, by_name: dict[str, Sequence[Any]]) -> OutcomeColumns:
        """Columns from one list of values per field (None for a missing time)."""
        floats = {name: np.asarray(by_name[name], dtype=np.float64) for name in FLOAT_COLUMNS}
        texts = {name: Coded.of(by_name[name]) for name in TEXT_COLUMNS}
        return cls(floats, texts)

    @classmethod
    def concat(cls, parts: Sequence[OutcomeColumns]) -> OutcomeColumns:
        """The rows of ``parts``, one after the other."""
        if len(parts) == 1:
            return parts[0]
        if not parts:
            return cls.from_lists({name: () for name in _NAMES})
        floats = {name: np.concatenate([p.floats[name] for p in parts]) for name in FLOAT_COLUMNS}
        texts = {}
        for name in TEXT_COLUMNS:
            index: dict[Any, int] = {}
            codes = []
            for part in parts:
                column = part.texts[name]
                remap = np.asarray([index.setdefault(v, len(index)) for v in column.values],
                                   dtype=np.int32)
                codes.append(remap[column.codes] if len(remap) else column.codes)
            texts[name] = Coded(tuple(index), np.concatenate(codes).astype(np.int32))
        return cls(floats, texts)

    def take(self, rows: NDArray[np.integer[Any]]) -> OutcomeColumns:
        """The rows at the indices ``rows``, in that order."""
        return OutcomeColumns({n: a[rows] for n, a in self.floats.items()},
                              {n: c.take(rows) for n, c in self.texts.items()})

    # ------------------------------------------------------------------ sequence

    def __len__(self) -> int:
        return self._n

    @overload
    def __getitem__(self, index: int) -> OutcomeRecord: ...

    @overload
    def __getitem__(self, index: slice) -> OutcomeColumns: ...

    def __getitem__(self, index: int | slice) -> OutcomeRecord | OutcomeColumns:
        if isinstance(index, slice):
            return self.take(np.arange(self._n)[index])
        i = range(self._n)[index]   # IndexError, negative indices
        values: list[Any] = []
        for name in _NAMES:
            if name in self.floats:
                value = float(self.floats[name][i])
                values.append(None if name in OPTIONAL_COLUMNS and math.isnan(value) else value)
            else:
                column = self.texts[name]
                values.append(column.values[int(column.codes[i])])
        return OutcomeRecord(*values)

    def __eq__(self, other: object) -> bool:
        """Equal to any sequence of the same records in the same order (a list too)."""
        if not isinstance(other, Sequence) or isinstance(other, (str, bytes)):
            return NotImplemented
        return len(other) == self._n and self.records() == list(other)

    __hash__ = None   # type: ignore[assignment]  # mutable arrays: not hashable

    def __iter__(self) -> Iterator[OutcomeRecord]:
        return iter(self.records())

    def records(self) -> list[OutcomeRecord]:
        """Every row as an :class:`OutcomeRecord`."""
        return [OutcomeRecord(*row) for row in zip(*self.lists(), strict=True)] \
            if self._n else []

    def lists(self) -> list[list[Any]]:
        """One list of Python values per field, in field order (None for a missing time)."""
        out: list[list[Any]] = []
        for name in _NAMES:
            if name in self.floats:
                values = self.floats[name].tolist()
                if name in OPTIONAL_COLUMNS:
                    values = [None if math.isnan(v) else v for v in values]
                out.append(values)
            else:
                out.append(self.texts[name].items())
        return out

    def column(self, name: str) -> list[Any]:
        """One field's values, one per row (None for a missing time)."""
        if name in self.floats:
            values = self.floats[name].tolist()
            return [None if math.isnan(v) else v for v in values] if name in OPTIONAL_COLUMNS \
                else values
        return self.texts[name].items()

    def prepared(self, key: Hashable, make: Callable[[OutcomeColumns], Any]) -> Any:
        """``make(self)``, made once and kept under ``key``: a form of the rows for a writer
        (the text of outcomes.csv, an Arrow table), which a worker process can make before
        it returns the columns (what is kept is pickled with them), sparing the process
        that writes the file that work."""
        if key not in self._prepared:
            self._prepared[key] = make(self)
        return self._prepared[key]

    def csv_rows(self, n_grid_keys: int) -> str:
        """The rows as outcomes.csv holds them (no header;
        :func:`fcw_ros.core.results.format_outcome_rows`), formatted once
        (:meth:`prepared`).

        :param n_grid_keys: the number of ``--grid`` key columns
        """
        from fcw_ros.core.results import format_outcome_rows  # noqa: PLC0415 (imports this)

        text: str = self.prepared(('csv', n_grid_keys),
                                  lambda columns: format_outcome_rows(columns, n_grid_keys))
        return text

    def case_ids(self) -> list[str]:
        """The case id of every row."""
        return self.texts['case_id'].items()


def join_records(*parts: Sequence[OutcomeRecord]) -> Sequence[OutcomeRecord]:
    """The records of ``parts`` one after the other: columns when every non-empty part is
    :class:`OutcomeColumns`, else a list."""
    present = [p for p in parts if len(p)]
    if not present:
        return []
    if all(isinstance(p, OutcomeColumns) for p in present):
        return OutcomeColumns.concat(present)   # type: ignore[arg-type]
    if len(present) == 1:
        return present[0]
    return [r for p in present for r in p]
