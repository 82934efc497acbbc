# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Where a run's outcome records are written and read back: CSV or a Parquet dataset.

``outcomes.csv`` (SPEC.md section 8, :class:`~fcw_ros.core.results.OutcomeWriter`) is the
default and suits runs that fit in memory. ``outcomes.parquet/`` (``--format parquet``) is
a Parquet dataset for large runs: the writer keeps at most one row group
(:data:`ROW_GROUP_ROWS` records) in memory and writes each full row group as a part file
of its own (``part-000000.parquet``, ...; written under a temporary name and renamed, so a
part on disk is always whole), and the summary is computed from the dataset one
parameter combination at a time, so memory stays bounded whatever the number of rows.
Columns and values are those of ``outcomes.csv``; reading either gives the same records.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Iterable, Iterator, Sequence
import contextlib
import dataclasses
import functools
from operator import attrgetter
import os
from pathlib import Path
import shutil
from types import TracebackType
from typing import Any

import numpy as np

from fcw_ros.core.case import Case
from fcw_ros.core.columns import Coded, FLOAT_COLUMNS, OPTIONAL_COLUMNS, OutcomeColumns
from fcw_ros.core.errors import FormatError
from fcw_ros.core.evaluate import OUTCOME_COLUMNS, OutcomeRecord
from fcw_ros.core.outcome import NOT_EVALUATED
from fcw_ros.core.params import ParamGrid
from fcw_ros.core.results import (
    OutcomeWriter,
    reaction_model_of,
    read_outcomes_csv,
    summarize,
    SummaryRow,
)

__all__ = ['ERRORS_FILE', 'FORMATS', 'OUTCOMES_FILE', 'OUTCOMES_PARQUET', 'ParquetOutcomeWriter',
           'prepared_table',
           'RUN_FILE', 'SUMMARY_FILE', 'TABLE_FILE',
           'ROW_GROUP_ROWS', 'outcomes_path', 'open_outcome_writer', 'read_outcomes',
           'read_outcomes_parquet', 'records_table', 'resume_parquet', 'rewrite_in_order',
           'summarize_parquet', 'table_columns']

FORMATS = ('csv', 'parquet')
# The files of a run directory: written by sweep and python -m fcw_ros.core, read by the
# report (the one list of their names).
OUTCOMES_FILE = 'outcomes.csv'
OUTCOMES_PARQUET = 'outcomes.parquet'
SUMMARY_FILE = 'summary.csv'
RUN_FILE = 'run.json'
ERRORS_FILE = 'errors.txt'
TABLE_FILE = 'table1.txt'
ROW_GROUP_ROWS = 100_000
"""Records per row group (and part file) of the Parquet dataset: about 10 MB in memory
before it is written; 10^7 simulations make 100 parts."""
_COMBO = ('fov_deg', 'trigger_ttc_s', 'reaction_s')


def outcomes_path(out_dir: str | os.PathLike[str], fmt: str = 'csv') -> Path:
    """The outcome file (CSV) or dataset directory (Parquet) of a run directory."""
    if fmt not in FORMATS:
        raise FormatError(str(out_dir), f'unknown results format {fmt!r} (one of {FORMATS})')
    return Path(out_dir) / (OUTCOMES_FILE if fmt == 'csv' else OUTCOMES_PARQUET)


def _arrow() -> tuple[Any, Any]:
    import pyarrow as pa  # type: ignore[import-untyped]  # noqa: PLC0415 (Parquet only)
    import pyarrow.parquet as pq  # type: ignore[import-untyped]  # noqa: PLC0415

    return pa, pq


@functools.lru_cache(maxsize=32)
def _schema(grid_keys: tuple[str, ...] = ()) -> Any:
    """The Arrow schema of the records: the fixed columns of outcomes.csv typed from the
    fields of :class:`~fcw_ros.core.evaluate.OutcomeRecord` (strings; float64, nullable
    where a time may not exist), then one string column per ``--grid`` key."""
    pa, _ = _arrow()
    types = {f.name: str(f.type) for f in dataclasses.fields(OutcomeRecord)}
    columns = []
    for name in OUTCOME_COLUMNS:
        kind = types[name]
        if kind.startswith('str'):
            columns.append(pa.field(name, pa.string(), nullable=False))
        elif kind.startswith('float'):
            columns.append(pa.field(name, pa.float64(), nullable='None' in kind))
        else:  # pragma: no cover - a new column type needs its Parquet type here
            raise TypeError(f'OutcomeRecord.{name}: no Parquet type for {kind}')
    columns.extend(pa.field(key, pa.string(), nullable=False) for key in grid_keys)
    return pa.schema(columns)


def records_table(records: Sequence[OutcomeRecord], grid_keys: Sequence[str] = ()) -> Any:
    """The records as an Arrow table of the dataset's schema (:func:`_schema`): the
    columns of outcomes.csv, then one per ``--grid`` key (from ``grid_values``)."""
    pa, _ = _arrow()
    if isinstance(records, OutcomeColumns):
        return _columns_table(records, tuple(grid_keys))
    columns: dict[str, list[Any]] = {name: [getattr(r, name) for r in records]
                                     for name in OUTCOME_COLUMNS}
    for i, key in enumerate(grid_keys):
        columns[key] = [r.grid_values[i] for r in records]
    return pa.Table.from_pydict(columns, schema=_schema(tuple(grid_keys)))


def prepared_table(columns: OutcomeColumns, grid_keys: Sequence[str] = ()) -> Any:
    """:func:`records_table` of columns, made once and kept in them
    (:meth:`~fcw_ros.core.columns.OutcomeColumns.prepared`)."""
    keys = tuple(grid_keys)
    return columns.prepared(('arrow', keys), lambda rows: _columns_table(rows, keys))


def _columns_table(records: OutcomeColumns, grid_keys: tuple[str, ...]) -> Any:
    """:func:`records_table` of columns: the same table, from the arrays."""
    pa, _ = _arrow()
    schema = _schema(grid_keys)
    arrays = []
    for name in OUTCOME_COLUMNS:
        if name in records.floats:
            values = records.floats[name]
            mask = np.isnan(values) if name in OPTIONAL_COLUMNS else None
            arrays.append(pa.array(values, type=pa.float64(), mask=mask))
        else:
            coded = records.texts[name]
            arrays.append(pa.array(list(coded.values), type=pa.string()).take(coded.codes))
    grid = records.texts['grid_values']
    for i in range(len(grid_keys)):
        table = pa.array([v[i] for v in grid.values], type=pa.string())
        arrays.append(table.take(grid.codes))
    return pa.Table.from_arrays(arrays, schema=schema)


def _parts(path: Path) -> list[Path]:
    return sorted(path.glob('part-*.parquet')) if path.is_dir() else []


class ParquetOutcomeWriter:
    """Write outcome records into a Parquet dataset directory, one row group at a time.

    :param path: the dataset directory (created)
    :param append: keep the parts already there (``--resume``) and add new ones
    :param row_group_rows: records per row group and part file
    :param grid_keys: the ``--grid`` keys (their columns follow the fixed ones)
    """

    def __init__(self, path: str | os.PathLike[str], *, append: bool = False,
                 row_group_rows: int = ROW_GROUP_ROWS, grid_keys: Sequence[str] = ()):
        self.path = Path(path)
        self.row_group_rows = max(1, int(row_group_rows))
        self.rows_written = 0
        if self.path.exists() and not self.path.is_dir():
            raise FormatError(str(self.path), 'exists and is not a Parquet dataset directory')
        if not append and self.path.exists():
            shutil.rmtree(self.path)
        self.path.mkdir(parents=True, exist_ok=True)
        for stale in self.path.glob('.part-*.tmp'):     # a part cut by a hard kill
            stale.unlink()
        existing = _parts(self.path)
        self._next = int(existing[-1].stem.split('-')[1]) + 1 if existing else 0
        self._tables: list[Any] = []     # Arrow tables not yet written, in order
        self._held = 0                     # their rows
        self.grid_keys = tuple(grid_keys)
        self._schema = _schema(self.grid_keys)
        self._closed = False

    def write(self, records: Iterable[OutcomeRecord]) -> int:
        """Add records; every full row group is written out at once.

        :returns: the number of records added by this call
        """
        if self._closed:
            raise ValueError(f'{self.path}: writer is closed')
        rows: Sequence[OutcomeRecord] = (records if isinstance(records, OutcomeColumns)
                                         else list(records))
        step = self.row_group_rows       # columns built a row group at a time, not all at once
        if isinstance(rows, OutcomeColumns) and len(rows) <= step:   # made in a worker?
            return self.write_table(prepared_table(rows, self.grid_keys))
        return sum(self.write_table(records_table(rows[lo:lo + step], self.grid_keys))
                   for lo in range(0, len(rows), step))

    @property
    def prepare_in_workers(self) -> Callable[[OutcomeColumns], object]:
        """Builds the Arrow table of columns for this dataset (:func:`prepared_table`,
        kept in them): what an engine's worker processes can do before they return the
        columns, so that this process only writes."""
        return functools.partial(prepared_table, grid_keys=self.grid_keys)

    def write_table(self, table: Any) -> int:
        """Add the records of an Arrow table made by :func:`records_table` with this
        writer's grid keys (the dask engine's workers build them, so the client only
        writes); every full row group is written out at once.

        :returns: the number of records added by this call
        :raises FormatError: the table's schema is not this writer's
        """
        if self._closed:
            raise ValueError(f'{self.path}: writer is closed')
        if not table.schema.equals(self._schema):
            raise FormatError(str(self.path), f'records table with columns '
                              f'{table.column_names} is not of this dataset')
        if table.num_rows:
            self._tables.append(table)
            self._held += table.num_rows
        while self._held >= self.row_group_rows:
            self._flush(self.row_group_rows)
        self.rows_written += table.num_rows
        return int(table.num_rows)

    def _flush(self, rows: int) -> None:
        """Write the first ``rows`` held rows (all of them when fewer) as one part."""
        if not self._held:
            return
        pa, pq = _arrow()
        held = pa.concat_tables(self._tables)
        rows = min(rows, held.num_rows)
        part, rest = held.slice(0, rows), held.slice(rows)
        self._tables = [rest] if rest.num_rows else []
        self._held = rest.num_rows
        final = self.path / f'part-{self._next:06d}.parquet'
        tmp = self.path / f'.part-{self._next:06d}.tmp'
        pq.write_table(part, tmp, row_group_size=rows, compression='zstd')
        os.replace(tmp, final)
        self._next += 1

    def close(self) -> None:
        """Write the records still buffered (idempotent)."""
        if self._closed:
            return
        self._closed = True
        self._flush(self._held)

    def __enter__(self) -> ParquetOutcomeWriter:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def open_outcome_writer(path: str | os.PathLike[str], fmt: str = 'csv', *,
                        append: bool = False, grid_keys: Sequence[str] = ()
                        ) -> OutcomeWriter | ParquetOutcomeWriter:
    """The writer of a run's records: ``outcomes.csv`` or the Parquet dataset.

    :param path: from :func:`outcomes_path`
    :param fmt: ``'csv'`` or ``'parquet'``
    :param append: continue what is there (``--resume``)
    :param grid_keys: the ``--grid`` keys (their columns follow the fixed ones)
    """
    if fmt == 'parquet':
        return ParquetOutcomeWriter(path, append=append, grid_keys=grid_keys)
    return OutcomeWriter(path, append=append, grid_keys=grid_keys)


def _records(table: Any) -> list[OutcomeRecord]:
    """Records of a table of the dataset (as :func:`~fcw_ros.core.results.read_outcomes_csv`
    makes them: ``grid_values`` from the key columns, ``reaction_model`` from
    ``driver.reaction`` when it is one)."""
    names = list(table.column_names)
    if names[:len(OUTCOME_COLUMNS)] != list(OUTCOME_COLUMNS):
        raise FormatError('outcomes.parquet', f'columns {names} are not those of outcomes')
    fixed = [table.column(name).to_pylist() for name in OUTCOME_COLUMNS]
    keys = names[len(OUTCOME_COLUMNS):]
    if not keys:
        return [OutcomeRecord(*row) for row in zip(*fixed, strict=True)]
    grid_values = list(zip(*(table.column(k).to_pylist() for k in keys), strict=True))
    return [OutcomeRecord(**dict(zip(OUTCOME_COLUMNS, row, strict=True)),
                          grid_values=values,
                          reaction_model=reaction_model_of(dict(zip(keys, values, strict=True)),
                                                           'fixed'))
            for row, values in zip(zip(*fixed, strict=True), grid_values, strict=True)]


def table_columns(table: Any) -> OutcomeColumns:
    """The records of an Arrow table of the dataset (:func:`records_table`) as columns:
    the same values, no record built (with ``--grid`` key columns: through the records).

    :raises FormatError: the table does not have the dataset's columns
    """
    return _columns(table)


def _columns(table: Any) -> OutcomeColumns:
    """:func:`_records` of a table as columns: the same values, no record built (with
    ``--grid`` key columns: through the records)."""
    names = list(table.column_names)
    if names[:len(OUTCOME_COLUMNS)] != list(OUTCOME_COLUMNS):
        raise FormatError('outcomes.parquet', f'columns {names} are not those of outcomes')
    if names[len(OUTCOME_COLUMNS):]:
        return OutcomeColumns.from_records(_records(table))
    n = table.num_rows
    floats = {}
    texts = {}
    for name in OUTCOME_COLUMNS:
        column = table.column(name)
        if name in FLOAT_COLUMNS:   # a null (a time that does not exist) becomes NaN
            floats[name] = np.asarray(column.to_numpy(zero_copy_only=False), dtype=np.float64)
        else:
            coded = column.combine_chunks().dictionary_encode()
            texts[name] = Coded(tuple(coded.dictionary.to_pylist()),
                                np.asarray(coded.indices.to_numpy(zero_copy_only=False),
                                           dtype=np.int32))
    texts['grid_values'] = Coded(((),), np.zeros(n, dtype=np.int32))
    texts['reaction_model'] = Coded(('fixed',), np.zeros(n, dtype=np.int32))
    return OutcomeColumns(floats, texts)


def _tables(path: Path, columns: Sequence[str] | None = None,
            filters: Any = None) -> Iterator[Any]:
    _, pq = _arrow()
    for part in _parts(path):
        try:
            yield pq.read_table(part, columns=list(columns) if columns else None,
                                filters=filters)
        except (OSError, ValueError) as exc:
            raise FormatError(str(part), f'not a readable Parquet part ({exc})') from None


def read_outcomes_parquet(path: str | os.PathLike[str]) -> list[OutcomeRecord]:
    """Every record of a Parquet dataset, in the order written.

    :raises FormatError: a part that cannot be read, or a dataset with other columns
    """
    records: list[OutcomeRecord] = []
    for table in _tables(Path(path)):
        records.extend(_records(table))
    return records


def read_outcomes(run: str | os.PathLike[str]) -> list[OutcomeRecord] | None:
    """The records of a run directory (``outcomes.csv`` or ``outcomes.parquet/``), or of
    such a file or dataset given directly; None when there is none."""
    path = Path(run)
    if path.is_dir() and not _parts(path):
        if (path / OUTCOMES_FILE).exists():
            return read_outcomes_csv(path / OUTCOMES_FILE)
        path = path / OUTCOMES_PARQUET
    if _parts(path):
        return read_outcomes_parquet(path)
    if path.is_file():
        return read_outcomes_csv(path)
    return None


def _combinations(path: Path) -> dict[tuple[float, float, float], int]:
    """The parameter combinations of a dataset, in the order they first appear, with
    their number of rows."""
    seen: dict[tuple[float, float, float], int] = {}
    for table in _tables(path, _COMBO):
        columns = [table.column(name).to_numpy() for name in _COMBO]
        for combo in zip(*(c.tolist() for c in columns), strict=True):
            seen[combo] = seen.get(combo, 0) + 1
    return seen


PASS_ROWS = 2_000_000
"""Rows held (as Arrow columns) per pass of :func:`summarize_parquet`: about 250 MB."""


def summarize_parquet(path: str | os.PathLike[str],
                      summary_of: Callable[[Sequence[OutcomeRecord]], list[SummaryRow]]
                      = summarize, *,
                      group_of: Callable[[OutcomeRecord], Hashable] = attrgetter('scenario')
                      ) -> list[SummaryRow]:
    """The summary rows of a Parquet dataset, equal to ``summary_of(all records)``.

    The combinations are taken a few at a time (as many as hold :data:`PASS_ROWS` rows;
    all of them when the dataset is that small): one pass over the dataset keeps their
    rows, in file order, as Arrow columns; then each combination's records are built and
    summarised by ``summary_of`` (default :func:`~fcw_ros.core.results.summarize`; any
    function whose rows of one combination depend only on that combination's records,
    i.e. not a bootstrap over cases), and dropped. The rows are put in its order (group
    by group, combinations in the order they first appear). Memory: the Arrow rows of one
    pass and the records of one combination.

    :param group_of: what sets a record's groups in ``summary_of`` beside its scenario
        (e.g. its road-user type, for the ``VRU-`` groups); one record of each value asks
        ``summary_of`` for the group order
    """
    pa, _ = _arrow()
    import pyarrow.compute as pc  # type: ignore[import-untyped]  # noqa: PLC0415

    path = Path(path)
    cells: dict[tuple[str, tuple[float, float, float]], SummaryRow] = {}
    first_of_group: dict[Hashable, OutcomeRecord] = {}
    counts = _combinations(path)
    combos = list(counts)
    batches: list[list[tuple[float, float, float]]] = [[]]
    held = 0
    for combo in combos:
        if batches[-1] and held + counts[combo] > PASS_ROWS:
            batches.append([])
            held = 0
        batches[-1].append(combo)
        held += counts[combo]
    seen_cases: set[str] = set()
    for batch in batches:
        pieces: dict[tuple[float, float, float], list[Any]] = {c: [] for c in batch}
        for table in _tables(path):
            columns = [table.column(name) for name in _COMBO]
            for combo in batch:
                mask = pc.and_(pc.and_(pc.equal(columns[0], pa.scalar(combo[0])),
                                       pc.equal(columns[1], pa.scalar(combo[1]))),
                               pc.equal(columns[2], pa.scalar(combo[2])))
                pieces[combo].append(table.filter(mask))
        for combo in batch:
            members = OutcomeColumns.concat([_columns(piece) for piece in pieces.pop(combo)])
            # a record's group depends on its case alone: one record per case not seen yet
            ids = members.texts['case_id']
            _, first_rows = np.unique(ids.codes, return_index=True)
            new = [row for row in first_rows.tolist()
                   if ids.values[ids.codes[row]] not in seen_cases]
            for record in members.take(np.asarray(new, dtype=np.intp)).records():
                if record.outcome == NOT_EVALUATED:   # in no group: not its first record
                    continue
                seen_cases.add(record.case_id)
                first_of_group.setdefault(group_of(record), record)
            for row in summary_of(members):
                cells[(row.scenario, combo)] = row
            del members
    # the group order of summarize (ALL, the known scenarios, then others sorted), asked
    # of one real record per group
    order = list(dict.fromkeys(row.scenario
                               for row in summary_of(list(first_of_group.values()))))
    return [cells[(group, combo)] for group in order for combo in combos
            if (group, combo) in cells]


def resume_parquet(path: str | os.PathLike[str], cases: Sequence[Case],
                   grid: ParamGrid) -> tuple[set[str], int]:
    """Keep the complete cases of an interrupted Parquet run (as
    :func:`fcw_ros.app.core_cli.resume_records` does for CSV).

    Rows of cases not complete for ``grid`` (or not among ``cases``), and of cases with a
    ``not_evaluated`` (stalled) row, are dropped: the dataset is rewritten without them (one
    table of the kept rows, in their order).

    :returns: the ids of the kept cases and the number of rows kept
    :raises FormatError: the dataset holds a combination that is not in ``grid``
    """
    pa, pq = _arrow()
    import pyarrow.compute as pc  # noqa: PLC0415

    path = Path(path)
    if not _parts(path):
        return set(), 0
    wanted = set(grid.combinations())
    foreign = [c for c in _combinations(path) if c not in wanted]
    if foreign:
        fov, trigger, reaction = foreign[0]
        raise FormatError(str(path), f'cannot resume: combination FOV {fov:g} / trigger '
                          f'{trigger:g} / DR {reaction:g} is not in the grid of this run '
                          '(remove the dataset or run without --resume)')
    tables = list(_tables(path, ('case_id', 'outcome', *_COMBO)))
    complete: set[str] = set()
    if tables:
        both = pa.concat_tables(tables)
        unfinished = set(both.filter(pc.equal(both.column('outcome'), NOT_EVALUATED))
                         .column('case_id').to_pylist())
        pairs = both.group_by(['case_id', *_COMBO]).aggregate([])
        counts = pairs.group_by('case_id').aggregate([('fov_deg', 'count')])
        complete = {case_id for case_id, n in zip(counts.column('case_id').to_pylist(),
                                                  counts.column('fov_deg_count').to_pylist(),
                                                  strict=True)
                    if n == len(wanted) and case_id not in unfinished}
    complete &= {c.case_id for c in cases}
    ids_column = [t.column('case_id') for t in tables]
    del tables
    keep = pa.array(sorted(complete), type=pa.string())
    n_rows = sum(len(column) for column in ids_column)
    kept_rows = sum(pc.sum(pc.is_in(column, value_set=keep)).as_py() or 0
                    for column in ids_column)
    if kept_rows != n_rows:
        tables = [t.filter(pc.is_in(t.column('case_id'), value_set=keep))
                  for t in _tables(path)]
        merged = pa.concat_tables(tables) if tables else None
        tmp = path.with_name(f'.{path.name}.resume.tmp')
        if tmp.exists():
            shutil.rmtree(tmp)
        tmp.mkdir()
        if merged is not None and merged.num_rows:
            pq.write_table(merged, tmp / 'part-000000.parquet',
                           row_group_size=ROW_GROUP_ROWS, compression='zstd')
        old = path.with_name(f'.{path.name}.old')
        with contextlib.suppress(FileNotFoundError):
            shutil.rmtree(old)
        os.replace(path, old)
        os.replace(tmp, path)
        shutil.rmtree(old)
    return complete, kept_rows


def rewrite_in_order(path: str | os.PathLike[str], order: Sequence[str]) -> None:
    """Rewrite a Parquet dataset with its records in case order (stable within a case).

    Only needed when an engine delivered cases out of order (the graph); the core and
    dask engines write in case order. Reads every record into memory.
    """
    path = Path(path)
    rank = {case_id: i for i, case_id in enumerate(order)}
    records = sorted(read_outcomes_parquet(path),
                     key=lambda r: rank.get(r.case_id, len(rank)))
    with ParquetOutcomeWriter(path) as writer:
        writer.write(records)
