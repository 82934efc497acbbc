# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The output directory of a run: the writer its outcome records go to (in case order or
not), the bag of each ``--resume``, and the files of an earlier run removed before a fresh
one. The files and their names: :mod:`fcw_ros.io.run_files`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
import os
from pathlib import Path
import shutil
from typing import Any

import numpy as np

from fcw_ros.core.columns import OutcomeColumns
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.results import OutcomeWriter, RunningSummary
from fcw_ros.core.road_users import ROAD_USERS_FILE
from fcw_ros.engines.base import RecordSink
from fcw_ros.io.results import (
    ERRORS_FILE,
    open_outcome_writer,
    OUTCOMES_FILE,
    OUTCOMES_PARQUET,
    ParquetOutcomeWriter,
    RUN_FILE,
    SUMMARY_FILE,
    TABLE_FILE,
)

__all__ = ['BAG_NAME', 'OrderedSink', 'canonical', 'next_bag', 'open_outcomes', 'prepare_fresh']

BAG_NAME = 'bag'


def open_outcomes(path: str | os.PathLike[str], *, append: bool = False,
                  fmt: str = 'csv', grid_keys: Sequence[str] = ()
                  ) -> OutcomeWriter | ParquetOutcomeWriter:
    """The writer of a run's outcome records: ``outcomes.csv`` (flushed after each
    write) or the Parquet dataset ``outcomes.parquet/`` (:mod:`fcw_ros.io.results`).

    :param path: the file or dataset directory
    :param append: continue what is there (``--resume``)
    :param fmt: ``'csv'`` or ``'parquet'``
    :param grid_keys: the ``--grid`` model keys (one column each)
    """
    return open_outcome_writer(path, fmt, append=append, grid_keys=grid_keys)


class OrderedSink:
    """Passes records on to a writer and notes whether they came in case order.

    :param writer: the outcome writer
    :param order: the case ids in the order of the run
    :param after: the rank of the last case already in the file (-1 for none)
    """

    def __init__(self, writer: RecordSink, order: Sequence[str], *, after: int = -1,
                 summary: RunningSummary | None = None):
        self.writer = writer
        self._rank = {case_id: i for i, case_id in enumerate(order)}
        self._last = after
        self.in_order = True
        self.summary = summary

    def write(self, records: Sequence[OutcomeRecord], /) -> int:
        self._note(records.case_ids() if isinstance(records, OutcomeColumns)
                   else (record.case_id for record in records))
        self._tally(records)
        return self.writer.write(records)

    def _tally(self, records: Sequence[OutcomeRecord]) -> None:
        """Add the rows to :attr:`summary` (if any), in the order of the run."""
        if self.summary is None or not len(records):
            return
        columns = OutcomeColumns.from_records(records)
        ids = columns.texts['case_id']
        rank = np.asarray([self._rank.get(v, len(self._rank)) for v in ids.values],
                          dtype=np.int64)[ids.codes]
        self.summary.add(columns, rank * (1 << 24) + np.arange(len(columns), dtype=np.int64))

    def _note(self, case_ids: Iterable[str]) -> None:
        """Follow the cases as they come (a run of one id is one case): the first one that
        does not come after the last one seen ends :attr:`in_order`."""
        if not self.in_order:
            return
        last_id = ''
        for case_id in case_ids:
            if case_id != last_id:
                last_id = case_id
                rank = self._rank.get(case_id, len(self._rank))
                if rank <= self._last:
                    self.in_order = False
                    return
                self._last = rank

    @property
    def table_keys(self) -> tuple[str, ...] | None:
        """The grid keys of the Arrow tables the writer takes
        (:func:`fcw_ros.io.results.records_table`), or None when it takes records only."""
        if callable(getattr(self.writer, 'write_table', None)):
            return tuple(getattr(self.writer, 'grid_keys', ()))
        return None

    @property
    def prepare(self) -> Callable[[OutcomeColumns], object] | None:
        """What worker processes can make of the rows for the writer before they return
        them (the writer's ``prepare_in_workers``: the text of outcomes.csv, an Arrow
        table of the Parquet dataset), or None."""
        prepare = getattr(self.writer, 'prepare_in_workers', None)
        return prepare if callable(prepare) else None

    def write_table(self, table: Any, case_ids: Sequence[str], /) -> int:
        """Pass on an Arrow table of the records of ``case_ids`` (whole cases, in the
        table's order) to a writer that takes tables (:attr:`table_keys` not None)."""
        self._note(case_ids)
        if self.summary is not None:
            from fcw_ros.io.results import table_columns  # noqa: PLC0415

            self._tally(table_columns(table))
        return int(self.writer.write_table(table))  # type: ignore[attr-defined]


def canonical(records: Sequence[OutcomeRecord], order: Sequence[str]
              ) -> Sequence[OutcomeRecord]:
    """Records in case order (stable: grid order within a case); columns stay columns."""
    rank = {case_id: i for i, case_id in enumerate(order)}
    if isinstance(records, OutcomeColumns):   # columns stay columns
        ids = records.texts['case_id']
        by_code = np.asarray([rank.get(v, len(rank)) for v in ids.values] or [0])
        ranks = by_code[ids.codes]
        if ranks.size < 2 or bool(np.all(ranks[1:] >= ranks[:-1])):
            return records
        return records.take(np.argsort(ranks, kind='stable'))
    return sorted(records, key=lambda r: rank.get(r.case_id, len(rank)))


def next_bag(out_dir: Path, resume: bool) -> Path:
    """The bag directory of this run: ``bag``, or the first free ``bag_N`` on resume."""
    if not resume:
        return out_dir / BAG_NAME
    n = 2
    while (out_dir / f'{BAG_NAME}_{n}').exists():
        n += 1
    return out_dir / f'{BAG_NAME}_{n}'


def prepare_fresh(out_dir: Path) -> None:
    """Remove the outputs of an earlier run in ``out_dir`` (only files the sweep writes)."""
    for name in (OUTCOMES_FILE, SUMMARY_FILE, RUN_FILE, ERRORS_FILE, TABLE_FILE,
                 ROAD_USERS_FILE):
        (out_dir / name).unlink(missing_ok=True)
    dataset = out_dir / OUTCOMES_PARQUET
    if dataset.is_dir() and all(p.name.startswith(('part-', '.part-'))
                                for p in dataset.iterdir()):
        shutil.rmtree(dataset)
    for bag in [out_dir / BAG_NAME, *out_dir.glob(f'{BAG_NAME}_*')]:
        # a bag, or the parts of one that graph workers left unjoined (a killed sweep)
        if bag.is_dir() and ((bag / 'metadata.yaml').exists() or any(bag.glob('*.mcap'))
                             or any(bag.glob('part_*/*.mcap'))):
            shutil.rmtree(bag)
