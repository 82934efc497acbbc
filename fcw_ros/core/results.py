# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The result tables of SPEC.md section 8: ``outcomes.csv`` and ``summary.csv``.

Both files are plain CSV (comma, ``\\n`` line ends, a header row with the SPEC column
names in SPEC order). Floats are written with :func:`repr`, so reading a file back gives
exactly the numbers that were written; a time that does not exist (no warning, no brake
onset) and a mean over no mitigated case are empty cells.

:class:`OutcomeWriter` appends rows as they come and flushes after every batch, so a
sweep stopped by SIGINT keeps every row it has written; ``read_outcomes_csv(...,
allow_truncated=True)`` then drops a last row cut in the middle, for ``--resume``.

A row whose ``outcome`` is ``not_evaluated`` (:data:`~fcw_ros.core.outcome.NOT_EVALUATED`;
the stream engine's stalled combinations, ``reason`` ``stalled``) is no outcome: it has the
case, the combination and ``original_impact_speed_mps``, and empty cells where nothing is
known (times, impact speed, speed reduction; the reaction of a distribution). Reading and
writing keep it; :func:`summarize` and every rate, mean and risk leave it out
(:func:`evaluated`).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
import contextlib
import csv
from dataclasses import dataclass, replace
import functools
import io
import itertools
import math
import os
from pathlib import Path
from typing import Any, IO, TextIO

import numpy as np
from numpy.typing import NDArray

from fcw_ros.core.case import SCENARIO_LABELS
from fcw_ros.core.columns import OPTIONAL_COLUMNS, OutcomeColumns
from fcw_ros.core.errors import CaseError, FormatError, OutputError
from fcw_ros.core.evaluate import OUTCOME_COLUMNS, OutcomeRecord
from fcw_ros.core.files import read_text
from fcw_ros.core.injury import DEFAULT_CURVES, RiskCurve, row_risks
from fcw_ros.core.outcome import NOT_EVALUATED
from fcw_ros.core.outputs import atomic_output, output_error

__all__ = [
    'ALL',
    'OUTCOMES',
    'OUTCOME_COLUMNS',
    'SUMMARY_COLUMNS',
    'outcome_columns',
    'summary_columns',
    'OutcomeWriter',
    'RunningSummary',
    'SummaryRow',
    'best_combinations',
    'completed_case_ids',
    'evaluated',
    'format_outcome_rows',
    'format_table1',
    'not_evaluated_ids',
    'read_outcomes_csv',
    'read_summary_csv',
    'summarize',
    'write_outcomes_csv',
    'write_summary_csv',
]

ALL = 'ALL'
OUTCOMES = ('avoided', 'mitigated', 'no_effect')
# OUTCOME_COLUMNS (SPEC 8 order) are the fields of OutcomeRecord, from fcw_ros.core.evaluate.
#: The SPEC 8 columns of summary.csv; the ``--grid`` key columns and ``reaction_model``
#: (SPEC-models M8) follow them (:func:`summary_columns`), then the M6 / M7 columns.
SUMMARY_COLUMNS = (
    'scenario', 'fov_deg', 'trigger_ttc_s', 'reaction_s', 'n_cases', 'avoided_rate',
    'mitigated_rate', 'no_effect_rate', 'mean_speed_reduction_mps',
)
_SPEC8_OUTCOME_COLUMNS = OUTCOME_COLUMNS[:13]
_OUTCOME_FLOATS = ('weight', 'fov_deg', 'trigger_ttc_s', 'reaction_s',
                   'original_impact_speed_mps', 'impact_speed_mps', 'speed_reduction_mps')
_OUTCOME_OPTIONAL = ('warning_time_s', 'brake_time_s')
#: Cells empty in a not_evaluated row (NaN in the record); a reaction only for a distribution.
_UNKNOWN_WHEN_NOT_EVALUATED = ('reaction_s', 'impact_speed_mps', 'speed_reduction_mps')
_SUMMARY_FLOATS = ('fov_deg', 'trigger_ttc_s', 'avoided_rate', 'mitigated_rate',
                   'no_effect_rate')
_LINE_END = '\n'

Combination = tuple[float, float, float]
#: A summary group's combination: (fov, trigger, reaction or None, grid values, reaction model)
Group = tuple[float, float, float | None, tuple[str, ...], str]


def outcome_columns(grid_keys: Sequence[str] = ()) -> tuple[str, ...]:
    """The header of outcomes.csv: SPEC 8, probability, brake_source, the grid keys."""
    return (*OUTCOME_COLUMNS, *grid_keys)


def summary_columns(grid_keys: Sequence[str] = ()) -> tuple[str, ...]:
    """summary.csv up to ``reaction_model``: SPEC 8, the grid keys, reaction_model (M8)."""
    return (*SUMMARY_COLUMNS, *grid_keys, 'reaction_model')


@dataclass(frozen=True)
class SummaryRow:
    """Rates of one group of cases at one parameter combination (one summary.csv row).

    :param scenario: the group: a scenario label, or ``'ALL'`` for every case
    :param fov_deg: sensor half-angle (deg)
    :param trigger_ttc_s: FCW trigger TTC (s)
    :param reaction_s: driver reaction time (s); NaN (an empty cell) unless
        ``reaction_model`` is fixed
    :param n_cases: number of cases in the group (unweighted count)
    :param avoided_rate: weighted share of avoided cases, in [0, 1]
    :param mitigated_rate: weighted share of mitigated cases, in [0, 1]
    :param no_effect_rate: weighted share of cases without effect, in [0, 1]
    :param mean_speed_reduction_mps: weighted mean speed reduction over the mitigated
        cases (m/s), None when no case is mitigated
    :param extra: the columns after ``reaction_model``, ``(name, cell text)`` in file order:
        the injury risks (SPEC-models M6) and, with ``--ci``, their intervals (M7)
    :param grid_values: the ``--grid`` key values (column text), in axis order
    :param grid_keys: the ``--grid`` keys (their column names)
    :param reaction_model: ``'fixed'`` or the value of ``driver.reaction``
    """

    scenario: str
    fov_deg: float
    trigger_ttc_s: float
    reaction_s: float
    n_cases: int
    avoided_rate: float
    mitigated_rate: float
    no_effect_rate: float
    mean_speed_reduction_mps: float | None
    extra: tuple[tuple[str, str], ...] = ()
    grid_values: tuple[str, ...] = ()
    grid_keys: tuple[str, ...] = ()
    reaction_model: str = 'fixed'

    @property
    def combination(self) -> Combination:
        """``(fov_deg, trigger_ttc_s, reaction_s)`` (reaction NaN for a distribution)."""
        return (self.fov_deg, self.trigger_ttc_s, self.reaction_s)

    def value(self, column: str) -> float | None:
        """A numeric column after the SPEC ones (e.g. ``risk_mais3``, ``avoided_rate_lo``):
        its value, None when the cell is empty or the row has no such column."""
        for name, text in self.extra:
            if name == column:
                return float(text) if text else None
        return None

    @property
    def extra_columns(self) -> tuple[str, ...]:
        """Names of the columns after the SPEC ones."""
        return tuple(name for name, _ in self.extra)

    def with_columns(self, columns: Sequence[tuple[str, float | None]]) -> SummaryRow:
        """This row with numeric columns appended (floats written as repr, None empty)."""
        added = tuple((name, _float_cell(value)) for name, value in columns)
        return replace(self, extra=self.extra + added)


# --------------------------------------------------------------------------- cells

def _float_cell(value: float | None) -> str:
    return '' if value is None or math.isnan(value) else repr(float(value))  # None, NaN: empty


def _outcome_cells(record: OutcomeRecord) -> list[str]:
    # The cells in OUTCOME_COLUMNS order, spelled out: this runs once per row of a sweep.
    # Floats (_OUTCOME_FLOATS, and _OUTCOME_OPTIONAL unless None) as repr, text as str.
    r = record
    if r.outcome == NOT_EVALUATED:
        return _not_evaluated_cells(r)
    warning, brake = r.warning_time_s, r.brake_time_s
    return [str(r.case_id), str(r.scenario), repr(float(r.weight)), repr(float(r.fov_deg)),
            repr(float(r.trigger_ttc_s)), repr(float(r.reaction_s)), str(r.outcome),
            str(r.reason), '' if warning is None else repr(float(warning)),
            '' if brake is None else repr(float(brake)),
            repr(float(r.original_impact_speed_mps)), repr(float(r.impact_speed_mps)),
            repr(float(r.speed_reduction_mps)), repr(float(r.probability)), r.brake_source,
            *r.grid_values]


def _not_evaluated_cells(r: OutcomeRecord) -> list[str]:
    # _outcome_cells of a not_evaluated row: every float through _float_cell (NaN empty)
    return [str(r.case_id), str(r.scenario), _float_cell(r.weight), _float_cell(r.fov_deg),
            _float_cell(r.trigger_ttc_s), _float_cell(r.reaction_s), str(r.outcome),
            str(r.reason), _float_cell(r.warning_time_s), _float_cell(r.brake_time_s),
            _float_cell(r.original_impact_speed_mps), _float_cell(r.impact_speed_mps),
            _float_cell(r.speed_reduction_mps), _float_cell(r.probability), r.brake_source,
            *r.grid_values]


def _csv_field(text: str) -> str:
    """A text cell as csv.writer (excel dialect, minimal quoting) writes it in a row of
    several cells."""
    if not text:
        return ''
    out = io.StringIO()
    _writer(out).writerow([text])
    return out.getvalue()[:-len(_LINE_END)]


def _float_texts(values: NDArray[np.float64], *, optional: bool) -> list[str]:
    """``repr`` of every value (an empty cell for NaN when ``optional``), computed once
    per distinct value (bit pattern: -0.0 and 0.0 stay apart)."""
    if values.size == 0:
        return []
    bits, inverse = np.unique(np.ascontiguousarray(values).view(np.int64), return_inverse=True)
    texts = ['' if optional and math.isnan(v) else repr(v) for v in bits.view(np.float64).tolist()]
    return np.asarray(texts, dtype=object)[inverse.reshape(-1)].tolist()  # type: ignore[no-any-return]


def _coded_texts(values: Sequence[Any], codes: NDArray[np.int32]) -> list[str]:
    table = np.asarray([_csv_field(str(v)) for v in values] or [''], dtype=object)
    return table[codes].tolist()  # type: ignore[no-any-return]


def format_outcome_rows(columns: OutcomeColumns, n_grid_keys: int) -> str:
    """The rows of ``columns`` as outcomes.csv holds them (no header), built column by
    column: byte for byte what ``csv.writer`` writes of :func:`_outcome_cells` of each
    record (floats as ``repr``, a missing time empty, text cells quoted where csv quotes).

    :param columns: the records
    :param n_grid_keys: the number of ``--grid`` key columns (values from ``grid_values``)
    """
    if not len(columns):
        return ''
    floats, texts = columns.floats, columns.texts
    outcome = texts['outcome']
    # the not_evaluated rows: every NaN of theirs is an empty cell (_not_evaluated_cells)
    blank = (np.flatnonzero(outcome.codes == outcome.values.index(NOT_EVALUATED))
             if NOT_EVALUATED in outcome.values else None)
    cells: list[list[str]] = []
    for name in OUTCOME_COLUMNS:
        if name in floats:
            numbers = floats[name]
            column = _float_texts(numbers, optional=name in OPTIONAL_COLUMNS)
            if blank is not None:
                for row in blank[np.isnan(numbers[blank])].tolist():
                    column[row] = ''
            cells.append(column)
        else:
            cells.append(_coded_texts(texts[name].values, texts[name].codes))
    grid = texts['grid_values']
    for key in range(n_grid_keys):
        values = [v[key] if key < len(v) else '' for v in grid.values]
        cells.append(_coded_texts(values, grid.codes))
    return _LINE_END.join(map(','.join, zip(*cells, strict=True))) + _LINE_END


def _summary_cells(row: SummaryRow) -> list[str]:
    return [
        row.scenario,
        _float_cell(row.fov_deg),
        _float_cell(row.trigger_ttc_s),
        _float_cell(row.reaction_s),
        str(int(row.n_cases)),
        _float_cell(row.avoided_rate),
        _float_cell(row.mitigated_rate),
        _float_cell(row.no_effect_rate),
        _float_cell(row.mean_speed_reduction_mps),
        *row.grid_values,
        row.reaction_model,
        *(text for _, text in row.extra),
    ]


def _parse_float(path: str, line: int, name: str, text: str, *, optional: bool = False
                 ) -> float | None:
    if text == '':
        if optional:
            return None
        raise FormatError(path, 'empty cell', line=line, field=name)
    try:
        value = float(text)
    except ValueError:
        raise FormatError(path, f'not a number: {text!r}', line=line, field=name) from None
    if math.isnan(value):
        raise FormatError(path, 'NaN', line=line, field=name)
    return value


def _writer(handle: IO[str]) -> Any:
    return csv.writer(handle, lineterminator=_LINE_END)


# --------------------------------------------------------------------------- reading

def _read_rows(path: str | os.PathLike[str], columns: Sequence[str], *,
               allow_truncated: bool, extra: list[str] | None = None
               ) -> list[tuple[int, list[str]]]:
    name = os.fspath(path)
    text = read_text(name, what='a CSV file')
    if allow_truncated and not text.endswith(_LINE_END):
        # The last line was cut while being written: it is not a row.
        cut = text.rfind(_LINE_END)
        text = text[:cut + 1] if cut >= 0 else ''
        if not text:
            return []
    if not text:
        raise FormatError(name, 'empty file: no header')
    rows = list(csv.reader(io.StringIO(text, newline='')))
    header = rows[0] if rows else []
    if extra is not None and tuple(header[:len(columns)]) == tuple(columns):
        # Columns after the SPEC ones (summary.csv: injury risks, intervals) are kept.
        extra.extend(header[len(columns):])
        width = len(header)
    elif tuple(header) != tuple(columns):
        raise FormatError(name, f'header {header!r} is not {list(columns)!r}', line=1)
    else:
        width = len(columns)
    out = []
    for index, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != width:
            raise FormatError(name, f'{len(row)} cells, expected {width}', line=index)
        out.append((index, row))
    return out


def _outcome_from_cells(path: str, line: int, row: list[str], header: Sequence[str],
                        reaction_model: str) -> OutcomeRecord:
    cells = dict(zip(header, row, strict=True))
    values: dict[str, Any] = {}
    outcome = cells['outcome']
    if outcome not in OUTCOMES and outcome != NOT_EVALUATED:
        raise FormatError(path, f'unknown outcome {outcome!r} (expected one of '
                          f'{(*OUTCOMES, NOT_EVALUATED)})', line=line, field='outcome')
    unknown = _UNKNOWN_WHEN_NOT_EVALUATED if outcome == NOT_EVALUATED else ()
    for column in _SPEC8_OUTCOME_COLUMNS:
        text = cells[column]
        if column in unknown:
            found = _parse_float(path, line, column, text, optional=True)
            values[column] = math.nan if found is None else found
        elif column in _OUTCOME_FLOATS:
            values[column] = _parse_float(path, line, column, text)
        elif column in _OUTCOME_OPTIONAL:
            values[column] = _parse_float(path, line, column, text, optional=True)
        else:
            values[column] = text
    if outcome == NOT_EVALUATED and not values['reason']:
        raise FormatError(path, 'a not_evaluated row needs its reason (e.g. stalled)',
                          line=line, field='reason')
    if not values['case_id']:
        raise FormatError(path, 'empty case id', line=line, field='case_id')
    if 'probability' in cells:
        values['probability'] = _parse_float(path, line, 'probability', cells['probability'])
    source = cells.get('brake_source', '')
    if source not in ('', 'driver', 'aeb'):
        raise FormatError(path, f'unknown brake source {source!r} (expected driver or aeb)',
                          line=line, field='brake_source')
    values['brake_source'] = source
    keys = [c for c in header if c not in OUTCOME_COLUMNS]
    values['grid_values'] = tuple(cells[c] for c in keys)
    values['reaction_model'] = reaction_model_of(cells, reaction_model)
    return OutcomeRecord(**values)


def reaction_model_of(cells: Mapping[str, str], default: str) -> str:
    """The ``reaction_model`` of a row from its ``--grid`` key cells: a ``driver.model``
    other than ``reaction`` (M11), else ``driver.reaction``, else the run's ``default``."""
    model = cells.get('driver.model', 'reaction')
    if model != 'reaction':
        return model
    return cells.get('driver.reaction', default)


def read_outcomes_csv(path: str | os.PathLike[str], *, allow_truncated: bool = False,
                      reaction_model: str = 'fixed') -> list[OutcomeRecord]:
    """Read an ``outcomes.csv`` written by :func:`write_outcomes_csv` or :class:`OutcomeWriter`.

    The header starts with the SPEC 8 columns; ``probability`` and ``brake_source`` (absent
    in files written before SPEC-models: 1 and derived) and ``--grid`` key columns may follow.

    :param path: the file
    :param allow_truncated: drop a last line that has no line end (a row cut while being
        written, e.g. by SIGINT), and accept an empty file; for resuming a sweep
    :param reaction_model: the run's ``driver.reaction`` (unless a grid column says it)
    :returns: the records in file order, floats exactly as written, None for empty times
    :raises FormatError: wrong header, wrong number of cells, a bad number (line and field)
    """
    name = os.fspath(path)
    added: list[str] = []
    rows = _read_rows(name, _SPEC8_OUTCOME_COLUMNS, allow_truncated=allow_truncated,
                      extra=added)
    header = [*_SPEC8_OUTCOME_COLUMNS, *added]
    return [_outcome_from_cells(name, line, row, header, reaction_model) for line, row in rows]


def read_summary_csv(path: str | os.PathLike[str]) -> list[SummaryRow]:
    """Read a ``summary.csv`` written by :func:`write_summary_csv`.

    :param path: the file
    :raises FormatError: wrong header, wrong number of cells, a bad number (line and field)
    """
    name = os.fspath(path)
    out = []
    extra_names: list[str] = []
    n_spec = len(SUMMARY_COLUMNS)
    rows = _read_rows(name, SUMMARY_COLUMNS, allow_truncated=False, extra=extra_names)
    # SPEC-models M8: grid key columns, reaction_model, then the M6 / M7 columns
    n_keys = extra_names.index('reaction_model') if 'reaction_model' in extra_names else -1
    grid_keys = tuple(extra_names[:n_keys]) if n_keys >= 0 else ()
    n_model = n_spec + n_keys + 1 if n_keys >= 0 else n_spec
    for line, row in rows:
        cells = dict(zip(SUMMARY_COLUMNS, row[:n_spec], strict=True))
        extra = tuple(zip(extra_names[n_model - n_spec:], row[n_model:], strict=True))
        for column, text in extra:
            if _numeric_extra(column):
                _parse_float(name, line, column, text, optional=True)
        floats: dict[str, float | None] = {c: _parse_float(name, line, c, cells[c])
                                           for c in _SUMMARY_FLOATS}
        reaction = _parse_float(name, line, 'reaction_s', cells['reaction_s'], optional=True)
        floats['reaction_s'] = math.nan if reaction is None else reaction
        try:
            n_cases = int(cells['n_cases'])
        except ValueError:
            raise FormatError(name, f'not an integer: {cells["n_cases"]!r}', line=line,
                              field='n_cases') from None
        mean = _parse_float(name, line, 'mean_speed_reduction_mps',
                            cells['mean_speed_reduction_mps'], optional=True)
        out.append(SummaryRow(scenario=cells['scenario'], n_cases=n_cases,
                              mean_speed_reduction_mps=mean, extra=extra,
                              grid_values=tuple(row[n_spec:n_spec + len(grid_keys)]),
                              grid_keys=grid_keys,
                              reaction_model=row[n_model - 1] if n_keys >= 0 else 'fixed',
                              **floats))  # type: ignore[arg-type]
    return out


def _numeric_extra(column: str) -> bool:
    # The M6 / M7 columns are numbers; other added columns (grid keys) may be text.
    return column.startswith('risk_') or column.endswith(('_lo', '_hi', '_mcse'))


# --------------------------------------------------------------------------- writing

class OutcomeWriter:
    """Write ``outcomes.csv`` incrementally: open once, write rows as they come.

    Every :meth:`write` call ends with a flush, so rows already written survive an
    interrupted run. With ``append=True`` an existing file is continued: its header is
    checked and a last row cut in the middle is removed before new rows are added.

    Use as a context manager::

        with OutcomeWriter(out / 'outcomes.csv') as writer:
            for case in cases:
                writer.write(evaluate_case(case, grid))

    :param path: the file
    :param append: continue an existing file instead of replacing it
    :param grid_keys: the ``--grid`` keys (their columns follow the fixed ones)
    """

    def __init__(self, path: str | os.PathLike[str], *, append: bool = False,
                 grid_keys: Sequence[str] = ()):
        self.path = Path(path)
        self.columns = outcome_columns(grid_keys)
        self.rows_written = 0
        self._handle: TextIO | None = None
        self._good_size = 0
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            need_header = True
            if append and self.path.exists() and self.path.stat().st_size > 0:
                self._drop_partial_line()
                need_header = self.path.stat().st_size == 0
            # kept open between writes (closed by close() / the context manager)
            self._handle = open(  # noqa: SIM115
                self.path, 'a' if append else 'w', newline='', encoding='utf-8')
            self._good_size = os.fstat(self._handle.fileno()).st_size
        except OSError as exc:
            raise output_error(self.path, exc) from None
        self._csv = _writer(self._handle)
        if need_header:
            self._flushed(lambda: self._csv.writerow(self.columns))

    def _flushed(self, put: Callable[[], object]) -> None:
        """Run ``put`` and flush; on a disk error (full, gone read-only) cut the file back
        to its last complete row, close it and raise :class:`OutputError` saying so."""
        if self._handle is None:
            raise ValueError(f'{self.path}: writer is closed')
        try:
            put()
            self._handle.flush()
            self._good_size = os.fstat(self._handle.fileno()).st_size
        except OSError as exc:
            handle, self._handle = self._handle, None
            with contextlib.suppress(OSError):
                handle.close()
            with contextlib.suppress(OSError):
                os.truncate(self.path, self._good_size)
            raise output_error(self.path, exc, kept=(
                'the rows written before the error are complete and readable'
                if self._good_size else 'nothing was written')) from None

    def _drop_partial_line(self) -> None:
        with open(self.path, 'rb+') as handle:
            data = handle.read()
            cut = data.rfind(_LINE_END.encode())
            keep = cut + 1 if cut >= 0 else 0
            header = data[:data.find(_LINE_END.encode())] if cut >= 0 else b''
            if keep and header.decode('utf-8', 'replace') != ','.join(self.columns):
                raise FormatError(str(self.path), 'cannot append: the header is not that of '
                                  'outcomes.csv', line=1)
            if keep != len(data):
                handle.truncate(keep)

    @property
    def csv_grid_keys(self) -> int:
        """The number of ``--grid`` key columns of the file."""
        return len(self.columns) - len(OUTCOME_COLUMNS)

    @property
    def prepare_in_workers(self) -> Callable[[OutcomeColumns], object]:
        """Formats columns' rows for this file
        (:meth:`~fcw_ros.core.columns.OutcomeColumns.csv_rows`, kept in them): what an
        engine's worker processes can do before they return the columns."""
        return functools.partial(OutcomeColumns.csv_rows, n_grid_keys=self.csv_grid_keys)

    def write(self, records: Iterable[OutcomeRecord]) -> int:
        """Write records and flush.

        On a disk error the file is cut back to its last complete row (:meth:`_flushed`);
        when ``records`` hold several cases, those of them that still fit are then written
        one case at a time, so the file keeps every whole case that fits, and the error of
        the first case that does not is raised.

        :param records: rows to add, in order
        :returns: the number of rows written by this call
        :raises OutputError: the disk refused the rows (the file ends at a whole row)
        """
        try:
            return self._write(records)
        except OutputError:
            parts = _whole_cases(records) if isinstance(records, Sequence) else []
            if len(parts) < 2:
                raise
        try:   # reopened at its cut-back end, the one handle being closed by the error
            self._handle = open(self.path, 'a', newline='', encoding='utf-8')  # noqa: SIM115
        except OSError as exc:
            raise output_error(self.path, exc) from None
        self._csv = _writer(self._handle)
        return sum(self._write(part) for part in parts)

    def _write(self, records: Iterable[OutcomeRecord]) -> int:
        if self._handle is None:
            raise ValueError(f'{self.path}: writer is closed')
        handle = self._handle
        if isinstance(records, OutcomeColumns):
            text = records.csv_rows(self.csv_grid_keys)
            self._flushed(lambda: handle.write(text))
            count = len(records)
        else:
            rows = [_outcome_cells(record) for record in records]
            self._flushed(lambda: self._csv.writerows(rows))
            count = len(rows)
        self.rows_written += count
        return count

    def close(self) -> None:
        """Flush and close the file (idempotent)."""
        handle, self._handle = self._handle, None
        if handle is not None:
            try:
                handle.close()
            except OSError as exc:
                raise output_error(self.path, exc) from None

    def __enter__(self) -> OutcomeWriter:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


def _whole_cases(records: Sequence[OutcomeRecord]) -> list[Sequence[OutcomeRecord]]:
    """``records`` cut into runs of one case id each (the rows of a case follow each other)."""
    ids = (records.case_ids() if isinstance(records, OutcomeColumns)
           else [record.case_id for record in records])
    starts = [0] + [i for i in range(1, len(ids)) if ids[i] != ids[i - 1]] + [len(ids)]
    return [records[a:b] for a, b in itertools.pairwise(starts) if b > a]


def write_outcomes_csv(path: str | os.PathLike[str], records: Iterable[OutcomeRecord], *,
                       grid_keys: Sequence[str] = ()) -> int:
    """Write a whole ``outcomes.csv`` (SPEC 8 columns in SPEC order, then SPEC-models M8).

    The file is replaced only once complete (:func:`~fcw_ros.core.outputs.atomic_output`):
    on a disk error the earlier file is left as it was.

    :param path: the file (replaced)
    :param records: one per case and combination (and outcome, for a distribution)
    :param grid_keys: the ``--grid`` keys
    :returns: the number of rows
    :raises OutputError: the file cannot be written
    """
    if isinstance(records, OutcomeColumns):
        with atomic_output(path, newline='') as handle:
            _writer(handle).writerow(outcome_columns(grid_keys))
            handle.write(format_outcome_rows(records, len(grid_keys)))
        return len(records)
    rows = [_outcome_cells(record) for record in records]
    with atomic_output(path, newline='') as handle:
        writer = _writer(handle)
        writer.writerow(outcome_columns(grid_keys))
        writer.writerows(rows)
    return len(rows)


def write_summary_csv(path: str | os.PathLike[str], rows: Iterable[SummaryRow]) -> int:
    """Write ``summary.csv`` (SPEC 8 columns, in SPEC order).

    The file is replaced only once complete (:func:`~fcw_ros.core.outputs.atomic_output`):
    on a disk error the earlier file is left as it was.

    :param path: the file (replaced)
    :param rows: e.g. the result of :func:`summarize`
    :returns: the number of rows
    :raises OutputError: the file cannot be written
    """
    rows = list(rows)
    extra = rows[0].extra_columns if rows else ()
    grid_keys = rows[0].grid_keys if rows else ()
    for row in rows:
        if row.extra_columns != extra or row.grid_keys != grid_keys:
            raise ValueError(f'summary rows with different columns: {row.extra_columns} and '
                             f'{extra}')
    count = 0
    with atomic_output(path, newline='') as handle:
        writer = _writer(handle)
        writer.writerow((*summary_columns(grid_keys), *extra))
        for row in rows:
            writer.writerow(_summary_cells(row))
            count += 1
    return count


# --------------------------------------------------------------------------- rates

def _combination(record: OutcomeRecord) -> Combination:
    return (float(record.fov_deg), float(record.trigger_ttc_s), float(record.reaction_s))


def _group_key(record: OutcomeRecord) -> Group:
    fixed = record.reaction_model == 'fixed'
    return (float(record.fov_deg), float(record.trigger_ttc_s),
            float(record.reaction_s) if fixed else None, record.grid_values,
            record.reaction_model)


def _group_order(scenarios: Iterable[str]) -> list[str]:
    present = set(scenarios)
    known = [s for s in SCENARIO_LABELS if s in present]
    return [ALL, *known, *sorted(present.difference(known, {ALL}))]


def summarize(records: Iterable[OutcomeRecord], *,
              curves: Sequence[RiskCurve] = DEFAULT_CURVES,
              grid_keys: Sequence[str] = ()) -> list[SummaryRow]:
    """Rates per group and parameter combination (SPEC 6 and 8).

    Groups are ``'ALL'`` (every case) and each scenario present. For each group and
    combination: ``avoided_rate`` = sum of weight x probability of the avoided rows / sum
    of weight x probability of the group, likewise ``mitigated_rate`` and
    ``no_effect_rate``; ``n_cases`` is the unweighted number of cases;
    ``mean_speed_reduction_mps`` is the **weighted** mean of ``speed_reduction_mps`` over
    the mitigated rows only (sum of w p reduction / sum of w p), None when no row of the
    group is mitigated. A combination is (FOV, trigger, reaction, grid values, reaction
    model); with a reaction distribution the reaction is not part of it (a case then has
    one row per outcome, reason and brake source, SPEC-models M4).
    Sums are exact-rounded (:func:`math.fsum`), so the result does not depend on record order.
    Rows ``not_evaluated`` (a stalled combination) are left out: ``n_cases`` and every rate,
    mean and risk count only evaluated rows, and a combination with no evaluated row has no
    summary row.

    Rows come group by group (``ALL``, then scenarios in the order CN, CF, L, TL, TR,
    OTHER, UNKNOWN, then any other label sorted), and within a group in the order the
    combinations first appear in ``records`` (grid order for the output of a sweep).

    After the SPEC columns each row carries, per injury-risk curve ``s`` (SPEC-models M6,
    :mod:`fcw_ros.core.injury`), ``risk_<s>`` and ``risk_<s>_original``: the weighted
    expected risk with the FCW (0 for an avoided crash) and in the original crash.

    :param records: outcome records, at most one per case and combination (a reaction
        distribution: per case, combination, outcome, reason and brake source)
    :param curves: the injury-risk curves (default: :data:`~fcw_ros.core.injury.DEFAULT_CURVES`)
    :param grid_keys: the ``--grid`` keys of the records' ``grid_values``
    :raises CaseError: a case appears twice for one combination, or has an unknown outcome
    """
    if isinstance(records, OutcomeColumns):
        columns = evaluated(records)
        assert isinstance(columns, OutcomeColumns)   # columns stay columns
        return _summarize_columns(columns, curves, tuple(grid_keys))
    combos: dict[Group, None] = {}
    cells: dict[tuple[str, Group], list[OutcomeRecord]] = {}
    seen: set[tuple[str, Group, str, str, str]] = set()
    scenarios: list[str] = []
    for record in records:
        if record.outcome == NOT_EVALUATED:   # no outcome: in no rate (module docstring)
            continue
        combo = _group_key(record)
        # a fixed reaction has one row per case and combination; a distribution one per
        # outcome, reason and brake source
        key = ((record.case_id, combo, '', '', '') if combo[4] == 'fixed' else
               (record.case_id, combo, record.outcome, record.reason, record.brake_source))
        if key in seen:
            raise CaseError(record.case_id, 'fov_deg/trigger_ttc_s/reaction_s',
                            f'two outcome records for combination {combo[:3]}')
        seen.add(key)
        if record.outcome not in OUTCOMES:
            raise CaseError(record.case_id, 'outcome', f'unknown outcome {record.outcome!r}')
        combos.setdefault(combo, None)
        scenarios.append(record.scenario)
        cells.setdefault((ALL, combo), []).append(record)
        if record.scenario != ALL:
            cells.setdefault((record.scenario, combo), []).append(record)
    rows = []
    for group in _group_order(scenarios):
        for combo in combos:
            members = cells.get((group, combo))
            if members:
                rows.append(_with_risks(_rates(group, combo, members, tuple(grid_keys)),
                                        members, curves))
    return rows


def _codes(values: NDArray[np.float64]) -> NDArray[np.int64]:
    """Equal values (as floats compare: -0.0 == 0.0), equal codes."""
    return np.unique(values, return_inverse=True)[1].reshape(-1).astype(np.int64)


def _joint(codes: Sequence[NDArray[Any]]) -> NDArray[np.int64]:
    """One int64 code per row for a tuple of codes (each >= 0): equal tuples, equal codes."""
    joint = np.zeros(len(codes[0]), dtype=np.int64)
    for part in codes:
        values = np.asarray(part, dtype=np.int64)
        joint = joint * (int(values.max(initial=0)) + 1) + values
    return joint


def _summarize_columns(columns: OutcomeColumns, curves: Sequence[RiskCurve],
                       grid_keys: tuple[str, ...]) -> list[SummaryRow]:
    """:func:`summarize` of columns, the same rows from the same exact-rounded sums
    (:class:`RunningSummary` of one part)."""
    running = RunningSummary(curves, grid_keys)
    running.add(columns)
    return running.rows()


class RunningSummary:
    """:func:`summarize` of outcome rows given part by part, without holding them.

    Rows ``not_evaluated`` are left out, as by :func:`summarize`. Each part
    (:class:`~fcw_ros.core.columns.OutcomeColumns`) is checked as :func:`summarize` checks
    its records (an unknown outcome, a case twice in one
    combination), and its weighted sums are added exactly per combination, scenario,
    road-user group and outcome (:class:`~fcw_ros.core.exact_sums.ExactSums`): the rows
    are those of :func:`summarize` of every row at once, byte for byte, whatever the
    parts. A case's rows must all come in one part (an engine's chunks are whole cases):
    a case split over parts would be counted once per part in ``n_cases``, and a case
    given twice in two parts is not noticed.

    :param curves: the injury-risk curves
    :param grid_keys: the ``--grid`` keys of the records' ``grid_values``
    :param group_of: case id -> its road-user group (e.g. ``VRU-cyclist``), for
        :meth:`rows_of_group`; None: one group
    """

    def __init__(self, curves: Sequence[RiskCurve] = DEFAULT_CURVES,
                 grid_keys: Sequence[str] = (), *,
                 group_of: Callable[[str], str] | None = None):
        from fcw_ros.core.exact_sums import ExactSums  # noqa: PLC0415

        self.curves = tuple(curves)
        self.grid_keys = tuple(grid_keys)
        self._group_of = group_of
        self._sums = ExactSums(2 + 2 * len(self.curves))
        self._combos: dict[Group, int] = {}        # group key -> combination number
        self._first: dict[tuple[int, str], int] = {}   # (combination, group) -> first row
        self._scenarios: dict[str, int] = {}
        self._groups: dict[str, int] = {}
        self._cells: dict[tuple[int, int, int, int], int] = {}
        self._rows: list[int] = []                 # rows per cell
        self._cases: dict[tuple[int, int, int], int] = {}   # cases per (combo, scen, group)
        self._seen = 0

    def add(self, columns: OutcomeColumns, order: NDArray[np.int64] | None = None) -> None:
        """Add the rows of one part.

        :param columns: the rows (whole cases)
        :param order: where each row comes in the run (e.g. case rank * 2**24 + row), for
            the order of the combinations (first appearance); default: after every row
            added so far, in the part's order
        :raises CaseError: as :func:`summarize`
        """
        if order is None:
            order = self._seen + np.arange(len(columns), dtype=np.int64)
        self._seen += len(columns)
        outcome = columns.texts['outcome']
        if NOT_EVALUATED in outcome.values:   # no outcome: in no rate, as in summarize
            rows = np.flatnonzero(outcome.codes != outcome.values.index(NOT_EVALUATED))
            columns, order = columns.take(rows), np.asarray(order)[rows]
        n = len(columns)
        if n == 0:
            return
        f, t = columns.floats, columns.texts
        models = t['reaction_model']
        fixed_code = np.asarray([v == 'fixed' for v in models.values])[models.codes]
        # the combination of each row (_group_key): FOV, trigger, reaction (fixed only),
        # grid values, reaction model; equal floats are one key as in a dict (-0.0 == 0.0)
        parts: list[NDArray[Any]] = [_codes(f['fov_deg']), _codes(f['trigger_ttc_s']),
                                     _codes(np.where(fixed_code, f['reaction_s'], 0.0)),
                                     t['grid_values'].codes, models.codes]
        _, first, local_combo = np.unique(_joint(parts), return_index=True,
                                          return_inverse=True)
        local_combo = local_combo.reshape(-1)
        outcome = t['outcome']
        known = np.asarray([v in OUTCOMES for v in outcome.values] or [True])[outcome.codes]
        # a case twice in one combination (a distribution: with the same outcome, reason
        # and brake source), or an unknown outcome: the first such row raises, as in
        # summarize
        zero = np.zeros(n, dtype=np.int64)
        row_key = _joint([t['case_id'].codes, local_combo,
                          np.where(fixed_code, zero, outcome.codes),
                          np.where(fixed_code, zero, t['reason'].codes),
                          np.where(fixed_code, zero, t['brake_source'].codes)])
        _, once = np.unique(row_key, return_index=True)
        bad = np.ones(n, dtype=bool)
        bad[once] = False
        bad |= ~known
        if bad.any():
            record = columns[int(np.argmax(bad))]
            if known[int(np.argmax(bad))]:
                raise CaseError(record.case_id, 'fov_deg/trigger_ttc_s/reaction_s',
                                f'two outcome records for combination '
                                f'{_group_key(record)[:3]}')
            raise CaseError(record.case_id, 'outcome', f'unknown outcome {record.outcome!r}')
        # combinations, scenarios and groups of the part -> numbers of the run
        combo_number = np.empty(len(first), dtype=np.int64)
        for local, row in enumerate(first.tolist()):
            key = _group_key(columns[row])
            number = self._combos.get(key)
            if number is None:
                if len(self.grid_keys) != len(key[3]):
                    raise CaseError(columns[row].case_id, 'grid_values',
                                    f'{len(key[3])} grid values for the keys '
                                    f'{list(self.grid_keys)}')
                number = self._combos[key] = len(self._combos)
            combo_number[local] = number
        combo = combo_number[local_combo]
        scenario = t['scenario']
        scenario_number = np.asarray([self._scenarios.setdefault(v, len(self._scenarios))
                                      for v in scenario.values] or [0],
                                     dtype=np.int64)[scenario.codes]
        ids = t['case_id']
        if self._group_of is None:
            group = zero
            group_names = [''] * len(ids.values)
        else:
            group_names = [self._group_of(v) for v in ids.values]
            group = np.asarray([self._groups.setdefault(g, len(self._groups))
                                for g in group_names] or [0], dtype=np.int64)[ids.codes]
        outcome_rank = np.asarray([OUTCOMES.index(v) if v in OUTCOMES else 0
                                   for v in outcome.values] or [0],
                                  dtype=np.int64)[outcome.codes]
        # first appearance of each (combination, group) and of each combination
        place = _joint([combo, group])
        by_place = np.argsort(place, kind='stable')
        sorted_place = place[by_place]
        starts = np.flatnonzero(np.r_[True, sorted_place[1:] != sorted_place[:-1]])
        earliest = np.minimum.reduceat(np.asarray(order, dtype=np.int64)[by_place], starts)
        for row, rank in zip(by_place[starts].tolist(), earliest.tolist(), strict=True):
            number = int(combo[row])
            for place_key in ((number, group_names[int(ids.codes[row])]), (number, '')):
                if place_key not in self._first or rank < self._first[place_key]:
                    self._first[place_key] = rank
        # the cells of the run and the exact sums of the part
        local_cell = _joint([combo, scenario_number, group, outcome_rank])
        keys, cell_rows, counts = np.unique(local_cell, return_index=True,
                                            return_counts=True)
        cell_number = np.empty(len(keys), dtype=np.int64)
        for index, row in enumerate(cell_rows.tolist()):
            key4 = (int(combo[row]), int(scenario_number[row]), int(group[row]),
                    int(outcome_rank[row]))
            number = self._cells.get(key4)
            if number is None:
                number = self._cells[key4] = len(self._cells)
                self._rows.append(0)
            cell_number[index] = number
            self._rows[number] += int(counts[index])
        cells = cell_number[np.searchsorted(keys, local_cell)]
        mass = f['weight'] * f['probability']
        kinds = np.asarray(outcome.values, dtype=object)[outcome.codes]
        terms = [mass, mass * f['speed_reduction_mps']]
        if self.curves:
            with_fcw, original = row_risks(self.curves, kinds, f['impact_speed_mps'],
                                           f['original_impact_speed_mps'])
            for index in range(len(self.curves)):
                terms += [mass * with_fcw[:, index], mass * original[:, index]]
        self._sums.add(cells, np.vstack(terms))
        # cases per (combination, scenario, group): a case's rows are in one part
        trio = _joint([combo, scenario_number, group])
        width = int(ids.codes.max(initial=0)) + 1
        pairs = np.unique(trio * width + ids.codes)
        trios, per_trio = np.unique(pairs // width, return_counts=True)
        trio_rows = {int(v): i for i, v in enumerate(trio.tolist())}
        for value, count in zip(trios.tolist(), per_trio.tolist(), strict=True):
            row = trio_rows[value]
            key3 = (int(combo[row]), int(scenario_number[row]), int(group[row]))
            self._cases[key3] = self._cases.get(key3, 0) + int(count)

    @property
    def groups(self) -> list[str]:
        """The road-user groups of the rows added (``group_of``), in order of appearance."""
        return list(self._groups)

    def rows(self) -> list[SummaryRow]:
        """The rows of :func:`summarize` of every row added: group by group (ALL, the
        scenarios), combinations in order of first appearance."""
        return self._rows_of(_group_order(self._scenarios), None)

    def rows_of_group(self, group: str) -> list[SummaryRow]:
        """The ALL rows of the cases of one road-user group (``group_of``): what
        :func:`summarize` of their rows gives for ALL, with scenario ``ALL``."""
        return self._rows_of([ALL], group)

    def _rows_of(self, groups: Sequence[str], road_group: str | None) -> list[SummaryRow]:
        by_combo = {number: key for key, number in self._combos.items()}
        wanted = -1 if road_group is None else self._groups.get(road_group, -2)
        place = '' if road_group is None else road_group
        combos = sorted((rank, combo) for (combo, g), rank in self._first.items()
                        if g == place)
        cells_of: dict[tuple[int, int], list[list[int]]] = {}
        for (combo, scen, group, outcome), number in self._cells.items():
            if wanted not in (-1, group):
                continue
            cells_of.setdefault((combo, scen), [[], [], []])[outcome].append(number)
        cases: dict[tuple[int, int], int] = {}
        for (combo, scen, group), count in self._cases.items():
            if wanted in (-1, group):
                cases[(combo, scen)] = cases.get((combo, scen), 0) + count
        sums = self._sums
        rows = []
        for name in groups:
            scenarios = (list(self._scenarios.values()) if name == ALL else
                         [self._scenarios[name]] if name in self._scenarios else [])
            for _, combo in combos:
                by_outcome_cells: list[list[int]] = [[], [], []]
                n_cases = 0
                for scen in scenarios:
                    found = cells_of.get((combo, scen))
                    if found is not None:
                        for index in range(len(OUTCOMES)):
                            by_outcome_cells[index] += found[index]
                        n_cases += cases.get((combo, scen), 0)
                every = [c for cells in by_outcome_cells for c in cells]
                if not every:
                    continue
                key = by_combo[combo]
                total = sums.total(0, every)
                by_outcome = {o: sums.total(0, by_outcome_cells[i])
                              for i, o in enumerate(OUTCOMES)}
                mitigated = by_outcome_cells[OUTCOMES.index('mitigated')]
                mean = (sums.total(1, mitigated) / by_outcome['mitigated']
                        if any(self._rows[c] for c in mitigated) else None)
                row = SummaryRow(
                    scenario=name, fov_deg=key[0], trigger_ttc_s=key[1],
                    reaction_s=math.nan if key[2] is None else key[2], n_cases=n_cases,
                    grid_values=key[3], grid_keys=self.grid_keys, reaction_model=key[4],
                    avoided_rate=by_outcome['avoided'] / total,
                    mitigated_rate=by_outcome['mitigated'] / total,
                    no_effect_rate=by_outcome['no_effect'] / total,
                    mean_speed_reduction_mps=mean)
                if self.curves:
                    risks: list[tuple[str, float | None]] = []
                    for index, curve in enumerate(self.curves):
                        for column, quantity in ((f'risk_{curve.name}', 2 + 2 * index),
                                                 (f'risk_{curve.name}_original',
                                                  3 + 2 * index)):
                            risks.append((column, math.nan if total <= 0.0 else
                                          sums.total(quantity, every) / total))
                    row = row.with_columns(risks)
                rows.append(row)
        return rows


def _risk_columns(row: SummaryRow, curves: Sequence[RiskCurve], weight: Any,
                  probability: Any, outcome: Any, impact: Any, original_impact: Any
                  ) -> SummaryRow:
    if not curves:
        return row
    with_fcw, original = row_risks(curves, outcome, impact, original_impact)
    # expected_risk of each column, its denominator sum(w p) summed once for all of them
    wp = np.asarray(weight, dtype=np.float64) * np.asarray(probability, dtype=np.float64)
    total = math.fsum(wp.tolist())

    def risk(values: NDArray[np.float64]) -> float:
        if total <= 0.0:
            return math.nan
        return math.fsum((wp * values).tolist()) / total

    columns: list[tuple[str, float | None]] = []
    for index, curve in enumerate(curves):
        columns.append((f'risk_{curve.name}', risk(with_fcw[:, index])))
        columns.append((f'risk_{curve.name}_original', risk(original[:, index])))
    return row.with_columns(columns)


def _with_risks(row: SummaryRow, members: Sequence[OutcomeRecord],
                curves: Sequence[RiskCurve]) -> SummaryRow:
    return _risk_columns(row, curves, [float(r.weight) for r in members],
                         [float(getattr(r, 'probability', 1.0)) for r in members],
                         [r.outcome for r in members],
                         [float(r.impact_speed_mps) for r in members],
                         [float(r.original_impact_speed_mps) for r in members])


def _rates(group: str, combo: Group, members: Sequence[OutcomeRecord],
           grid_keys: tuple[str, ...]) -> SummaryRow:
    # weight x probability: with probability 1.0 the product is the weight, bit for bit
    mass = [float(r.weight) * float(r.probability) for r in members]
    total = math.fsum(mass)
    by_outcome = {o: math.fsum(m for m, r in zip(mass, members, strict=True) if r.outcome == o)
                  for o in OUTCOMES}
    mitigated = [(m, r) for m, r in zip(mass, members, strict=True) if r.outcome == 'mitigated']
    mean = None
    if mitigated:
        mean = (math.fsum(m * float(r.speed_reduction_mps) for m, r in mitigated)
                / by_outcome['mitigated'])
    if len(grid_keys) != len(combo[3]):
        raise CaseError(members[0].case_id, 'grid_values',
                        f'{len(combo[3])} grid values for the keys {list(grid_keys)}')
    return SummaryRow(
        scenario=group, fov_deg=combo[0], trigger_ttc_s=combo[1],
        reaction_s=math.nan if combo[2] is None else combo[2],
        n_cases=len({r.case_id for r in members}), grid_values=combo[3], grid_keys=grid_keys,
        reaction_model=combo[4],
        avoided_rate=by_outcome['avoided'] / total,
        mitigated_rate=by_outcome['mitigated'] / total,
        no_effect_rate=by_outcome['no_effect'] / total,
        mean_speed_reduction_mps=mean,
    )


def evaluated(records: Sequence[OutcomeRecord]) -> Sequence[OutcomeRecord]:
    """The rows that are outcomes: ``records`` without the ``not_evaluated`` ones (the same
    object when there is none; columns stay columns)."""
    if isinstance(records, OutcomeColumns):
        outcome = records.texts['outcome']
        if NOT_EVALUATED not in outcome.values:
            return records
        keep = outcome.codes != outcome.values.index(NOT_EVALUATED)
        return records.take(np.flatnonzero(keep))
    if all(r.outcome != NOT_EVALUATED for r in records):
        return records
    return [r for r in records if r.outcome != NOT_EVALUATED]


def not_evaluated_ids(records: Iterable[OutcomeRecord]) -> dict[str, int]:
    """case id -> its number of ``not_evaluated`` rows (the cases that have any), in
    record order."""
    if isinstance(records, OutcomeColumns):
        outcome = records.texts['outcome']
        if NOT_EVALUATED not in outcome.values:
            return {}
        rows = np.flatnonzero(outcome.codes == outcome.values.index(NOT_EVALUATED))
        records = records.take(rows)
    found: dict[str, int] = {}
    for record in records:
        if record.outcome == NOT_EVALUATED:
            found[record.case_id] = found.get(record.case_id, 0) + 1
    return found


def completed_case_ids(records: Iterable[OutcomeRecord], combinations: Iterable[Combination]
                       ) -> set[str]:
    """Ids of the cases that have a record for every one of ``combinations`` and no
    ``not_evaluated`` row (for resume: a stalled case is run again).

    :param records: e.g. ``read_outcomes_csv(path, allow_truncated=True)``
    :param combinations: ``(fov_deg, trigger_ttc_s, reaction_s)`` of the grid
    """
    wanted = {tuple(float(v) for v in c) for c in combinations}
    found: dict[str, set[Combination]] = {}
    unfinished: set[str] = set()
    for record in records:
        if record.outcome == NOT_EVALUATED:
            unfinished.add(record.case_id)
            continue
        combo = _combination(record)
        if combo in wanted:
            found.setdefault(record.case_id, set()).add(combo)
    return {case_id for case_id, combos in found.items()
            if len(combos) == len(wanted) and case_id not in unfinished}


# --------------------------------------------------------------------------- tables

def best_combinations(rows: Iterable[SummaryRow]) -> dict[str, SummaryRow]:
    """The best combination of each group: highest ``avoided_rate``; ties go to the higher
    ``mitigated_rate``, then to the combination that comes first in ``rows`` (grid order).

    :param rows: summary rows (e.g. from :func:`summarize` or :func:`read_summary_csv`)
    :returns: group -> its best row, groups in the order they appear
    """
    best: dict[str, SummaryRow] = {}
    for row in rows:
        current = best.get(row.scenario)
        if current is None or ((row.avoided_rate, row.mitigated_rate)
                               > (current.avoided_rate, current.mitigated_rate)):
            best[row.scenario] = row
    return best


def _pct(rate: float) -> str:
    return f'{100.0 * rate:.1f}'


def _num(value: float) -> str:
    return '-' if math.isnan(value) else f'{value:g}'   # NaN: a reaction distribution


def _render(header: Sequence[str], body: Sequence[Sequence[str]]) -> list[str]:
    widths = [max(len(r[i]) for r in [header, *body]) for i in range(len(header))]
    lines = ['  '.join(c.ljust(w) if i == 0 else c.rjust(w)
                       for i, (c, w) in enumerate(zip(r, widths, strict=True))).rstrip()
             for r in [header, *body]]
    lines.insert(1, '  '.join('-' * w for w in widths))
    return lines


def format_table1(rows: Sequence[SummaryRow], *, reference_fov_deg: float = 50.0,
                  reference_reaction_s: float = 0.9,
                  label: Callable[[str], str] | None = None) -> str:
    """A plain-text table in the manner of the paper's Table 1.

    Part one: the best combination of each group (:func:`best_combinations`) with its
    avoided / mitigated / no-effect rates in percent. Part two: at FOV
    ``reference_fov_deg`` and reaction ``reference_reaction_s``, avoided / mitigated
    percent per trigger TTC and group (left out if the grid does not hold that pair).

    :param rows: summary rows (e.g. from :func:`summarize`)
    :param reference_fov_deg: FOV of part two (deg)
    :param reference_reaction_s: reaction time of part two (s)
    :param label: optional group -> display name
    """
    name = label or (lambda group: group)
    best = best_combinations(rows)
    body = [[name(group), _num(r.fov_deg), _num(r.trigger_ttc_s), _num(r.reaction_s),
             _pct(r.avoided_rate), _pct(r.mitigated_rate), _pct(r.no_effect_rate),
             str(r.n_cases)] for group, r in best.items()]
    lines = ['Best combination per group (highest avoided rate; ties: mitigated rate, '
             'then grid order)', '']
    lines += _render(['group', 'FOV deg', 'trigger s', 'DR s', 'avoided %', 'mitigated %',
                      'no effect %', 'cases'], body)
    ref = [r for r in rows if math.isclose(r.fov_deg, reference_fov_deg, abs_tol=1e-9)
           and math.isclose(r.reaction_s, reference_reaction_s, abs_tol=1e-9)]
    if ref:
        groups = list(best)
        triggers = list(dict.fromkeys(r.trigger_ttc_s for r in ref))
        cell = {(r.scenario, r.trigger_ttc_s): r for r in ref}
        body = []
        for trigger in triggers:
            line = [_num(trigger)]
            for group in groups:
                r = cell.get((group, trigger))
                line.append('-' if r is None else
                            f'{_pct(r.avoided_rate)} / {_pct(r.mitigated_rate)}')
            body.append(line)
        lines += ['', f'FOV {_num(reference_fov_deg)} deg, DR {_num(reference_reaction_s)} s: '
                  'avoided % / mitigated % per trigger', '']
        lines += _render(['trigger s', *(name(g) for g in groups)], body)
    return '\n'.join(lines) + '\n'


# -- warning-time criteria (e.g. the Euro NCAP FCW criterion: a warning at TTC >= 1.7 s) --
__all__ += ['warning_criterion_counts', 'warning_meets_ttc']


def warning_meets_ttc(warning_time_s: float | None, ttc_s: float, *,
                      tolerance_s: float | None = None) -> bool:
    """Whether a warning comes at a time to collision of at least ``ttc_s``.

    Times are those of outcomes.csv (``warning_time_s``, the original impact at t = 0), so
    the warning meets the criterion when ``warning_time_s <= -ttc_s + tolerance_s``. The
    tolerance (default dt/2) makes the grid sample nearest to ``-ttc_s`` count, whatever its
    float noise; no warning (None) never meets it.

    :param warning_time_s: the warning time (s), None if no warning was issued
    :param ttc_s: the criterion's TTC (s), e.g. 1.7
    :param tolerance_s: accepted lateness (s); None for half the time step ``DT``
    """
    if warning_time_s is None:
        return False
    if tolerance_s is None:
        from fcw_ros.core.case import DT  # noqa: PLC0415
        tolerance_s = 0.5 * DT
    return float(warning_time_s) <= -float(ttc_s) + tolerance_s


def warning_criterion_counts(warning_times_s: Iterable[float | None], ttc_s: float, *,
                             tolerance_s: float | None = None) -> tuple[int, int]:
    """How many of the given warnings come at TTC >= ``ttc_s`` (see
    :func:`warning_meets_ttc`), and how many were given: ``(met, total)``.

    :param warning_times_s: one warning time per run (s), None for a run without warning
    :param ttc_s: the criterion's TTC (s)
    :param tolerance_s: accepted lateness (s); None for half the time step
    """
    met = total = 0
    for value in warning_times_s:
        total += 1
        met += warning_meets_ttc(value, ttc_s, tolerance_s=tolerance_s)
    return met, total
