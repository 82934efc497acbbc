# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""One run, whatever starts it: the cases through an engine into the files of a run.

``sweep`` (every engine) and ``python -m fcw_ros.core`` hand their loaded cases
(:class:`~fcw_ros.app.loading.DataSet`), the grid and a :class:`RunSettings` to a
:class:`RunOutputs`, which owns everything the run leaves in its output directory:

1. :meth:`RunOutputs.start`: the directory made, an earlier run's files removed (unless
   resuming), ``errors.txt``, and the near misses' ``conflicts.csv`` / ``nuisance.csv``;
2. :meth:`RunOutputs.resume`: the finished cases of an interrupted run kept (another
   grid's outcomes are refused; a case with a ``not_evaluated`` row, stalled, is not
   finished: its rows are dropped), the cases left to run;
3. :meth:`RunOutputs.run`: the engine, its records into ``outcomes.csv`` (or the Parquet
   dataset) as they come, through a sink that notes whether they came in case order;
4. :meth:`RunOutputs.finish`: the outcomes in case order, ``summary.csv`` and
   ``road_users.csv``, ``table1.txt``, and ``run.json`` as a
   :class:`~fcw_ros.io.run_files.RunRecord`. The tables count evaluated rows only
   (:func:`fcw_ros.core.results.evaluated`); run.json's ``counts`` and a line under
   table1.txt say how many rows were stalled.

The commands only parse, load, print and choose the exit status.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
import contextlib
import dataclasses
from dataclasses import dataclass, field
import datetime
import functools
from pathlib import Path
import time
from typing import Any

from fcw_ros.app.core_cli import resume_records
from fcw_ros.app.layout import canonical, open_outcomes, OrderedSink, prepare_fresh
from fcw_ros.app.loading import DataSet
from fcw_ros.core.case import Case, VRU_TYPES
from fcw_ros.core.columns import join_records
from fcw_ros.core.conflict import write_conflict_tables
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.params import ParamGrid
from fcw_ros.core.results import RunningSummary, SummaryRow, write_outcomes_csv
from fcw_ros.core.road_users import (
    has_other_road_users,
    road_user_types,
    vru_group_of,
    VRU_GROUP_PREFIX,
)
from fcw_ros.core.uncertainty import BenefitOptions, summarize_with_benefit
from fcw_ros.engines.base import Engine, EngineResult, Job, ProgressFn, StopFn
from fcw_ros.io.results import (
    ERRORS_FILE,
    outcomes_path,
    read_outcomes_parquet,
    resume_parquet,
    rewrite_in_order,
    RUN_FILE,
    summarize_parquet,
    SUMMARY_FILE,
    TABLE_FILE,
)
from fcw_ros.io.run_files import (
    RunRecord,
    versions,
    write_errors,
    write_summary_tables,
    write_table1,
)

__all__ = ['RunOutputs', 'RunResult', 'RunSettings']

#: ids of missing cases listed in run.json (the count is always there)
MISSING_LISTED = 1000


@dataclass
class RunSettings:
    """How a run writes.

    :param out_dir: the output directory
    :param engine: the engine's name, for run.json
    :param fmt: ``'csv'`` (outcomes.csv) or ``'parquet'`` (outcomes.parquet/)
    :param resume: keep the finished cases of an earlier run in ``out_dir``
    :param benefit: injury-risk curves and ``--ci`` of summary.csv
    :param command: the command line, for run.json
    :param source_label: overrides the data source label of run.json
    :param timings: seconds so far (e.g. ``load_s``), for run.json
    :param stream: the stream engine's options for run.json (``external``, ``realtime``,
        ``step_timeout_s``, ``outcomes_may_depend_on_load``); empty for the other engines
    """

    out_dir: Path
    engine: str
    fmt: str = 'csv'
    resume: bool = False
    benefit: BenefitOptions = field(default_factory=BenefitOptions)
    command: str = ''
    source_label: str | None = None
    timings: dict[str, float] = field(default_factory=dict)
    stream: dict[str, Any] = field(default_factory=dict)


@dataclass
class RunResult:
    """What a run did (its files are written).

    :ivar records: every outcome record in case order (``csv`` only; empty for Parquet)
    :ivar rows: the rows of summary.csv
    :ivar table: the text of table1.txt
    :ivar n_resumed: cases kept from the earlier run
    :ivar finished: ids of the cases with outcomes (kept and run)
    :ivar missing: ids of the cases without outcomes, in case order (the stalled ones too)
    :ivar engine: what the engine returned
    :ivar record: run.json
    """

    records: Sequence[OutcomeRecord]
    rows: list[SummaryRow]
    table: str
    n_resumed: int
    finished: set[str]
    missing: list[str]
    engine: EngineResult
    record: RunRecord

    @property
    def interrupted(self) -> bool:
        return self.engine.interrupted

    @property
    def stalled(self) -> bool:
        return self.engine.stalled

    @property
    def stalled_cases(self) -> list[str]:
        """The cases with ``not_evaluated`` rows (reason ``stalled``), in run order."""
        return list(self.engine.stalled_cases)

    @property
    def invalid(self) -> dict[str, str]:
        return dict(self.engine.invalid)


def _with_road_user_groups(running: RunningSummary) -> list[SummaryRow]:
    """The rows of summary.csv from a running summary: those of
    :func:`~fcw_ros.core.uncertainty.summarize_with_benefit` without ``--ci`` and
    ``--extrapolate`` (the ``VRU-<type>`` groups after the others, in the order of
    :func:`~fcw_ros.core.road_users.vru_groups`)."""
    rows = running.rows()
    present = running.groups
    known = [VRU_GROUP_PREFIX + t for t in VRU_TYPES]
    for group in [g for g in known if g in present] + sorted(set(present).difference(known)):
        rows += [dataclasses.replace(row, scenario=group)
                 for row in running.rows_of_group(group)]
    return rows


class RunOutputs:
    """The output directory of one run and every file in it (module docstring).

    :param data: the cases (crashes; near misses in ``data.conflicts``), in run order
    :param grid: the grid, models applied and validated
    :param settings: where and how to write
    """

    def __init__(self, data: DataSet, grid: ParamGrid, settings: RunSettings):
        self.data = data
        self.grid = grid
        self.settings = settings
        self.out_dir = Path(settings.out_dir)
        self.keys = grid.axis_keys
        self.outcomes = outcomes_path(self.out_dir, settings.fmt)
        self.order = [case.case_id for case in data.cases]
        self._kept: Sequence[OutcomeRecord] = []
        self._done_before: set[str] = set()
        self._kept_rows = 0
        self._todo: Sequence[Case] = data.cases
        self._running: RunningSummary | None = None
        self._road_users: dict[str, str] | None = None

    # ------------------------------------------------------------------ 1. start

    def start(self) -> None:
        """Make the directory, remove an earlier run's files (unless resuming), write
        ``errors.txt`` and the tables of the near misses."""
        self.out_dir.mkdir(parents=True, exist_ok=True)
        if not self.settings.resume:
            prepare_fresh(self.out_dir)
        write_errors(self.out_dir / ERRORS_FILE, self.data.errors)
        if self.data.conflicts:   # warnings only, in their own tables (core.conflict)
            write_conflict_tables(self.out_dir, self.data.conflicts, self.grid)

    # ------------------------------------------------------------------ 2. resume

    def resume(self) -> Sequence[Case]:
        """With ``resume``: keep the complete cases of the earlier outcomes (outcomes.csv is
        rewritten with them only: no half case, no cut line, no case with a stalled row --
        those are run again; the kept rows are written back byte for byte).

        :returns: the cases left to run, in run order
        :raises FormatError: the earlier outcomes hold a combination of another grid
        """
        if self.settings.resume and self.settings.fmt == 'csv' and self.outcomes.exists():
            self._kept = canonical(resume_records(self.outcomes, self.data.cases, self.grid),
                                   self.order)
            write_outcomes_csv(self.outcomes, self._kept, grid_keys=self.keys)
            self._done_before = {r.case_id for r in self._kept}
            self._kept_rows = len(self._kept)
        elif self.settings.resume and self.settings.fmt == 'parquet':
            self._done_before, self._kept_rows = resume_parquet(self.outcomes, self.data.cases,
                                                                self.grid)
        if self._done_before:
            self._todo = [c for c in self.data.cases if c.case_id not in self._done_before]
        return self._todo

    @property
    def n_resumed(self) -> int:
        return len(self._done_before)

    # ------------------------------------------------------------------ 3. run

    @contextlib.contextmanager
    def sink(self) -> Iterator[OrderedSink]:
        """The outcome writer (appending after the kept cases), closed on leaving."""
        last_kept = max((i for i, case_id in enumerate(self.order)
                         if case_id in self._done_before), default=-1)
        with open_outcomes(self.outcomes, append=True, fmt=self.settings.fmt,
                           grid_keys=self.keys) as writer:
            ordered = OrderedSink(writer, self.order, after=last_kept,
                                  summary=self._running_summary())
            self._running = ordered.summary
            yield ordered

    def _vru_types(self) -> dict[str, str]:
        if self._road_users is None:
            self._road_users = road_user_types(self.data.cases)
        return self._road_users

    def _running_summary(self) -> RunningSummary | None:
        """The summary gathered from the rows as they are written, for a Parquet dataset
        (summary.csv then needs no pass over it): without ``--ci`` and ``--extrapolate``
        (which need every row at once) and without rows kept from an earlier run."""
        benefit = self.settings.benefit
        if (self.settings.fmt != 'parquet' or benefit.ci is not None
                or benefit.national is not None or self._kept_rows):
            return None
        vru_types = self._vru_types()
        return RunningSummary(benefit.curves, self.keys, group_of=(
            functools.partial(vru_group_of, vru_types=vru_types)
            if has_other_road_users(vru_types) else None))

    def run(self, make_engine: Callable[[], Engine], *, progress: ProgressFn | None = None,
            stop: StopFn | None = None) -> RunResult:
        """Run the cases left (no engine is made when none is left), then :meth:`finish`.

        :param make_engine: builds the engine (called only when there is a case to run)
        :param progress: called with the number of cases finished in this run
        :param stop: polled by the engine; True stops it (the finished cases are written)
        :raises FcwError: from the engine or a writer (``OutputError``: a full disk; the
            rows written stay)
        """
        start = time.perf_counter()
        with self.sink() as sink:
            if self._todo:
                result = make_engine().run(
                    Job(self._todo, self.grid, keep_records=self.settings.fmt == 'csv'), sink,
                    progress=progress, stop=stop)
            else:   # --resume with every case finished: nothing to run, no new bag_N
                result = EngineResult([], set())
            written = getattr(sink.writer, 'rows_written', 0)
        self.settings.timings['run_s'] = time.perf_counter() - start
        return self.finish(result, in_order=sink.in_order, rows_written=int(written))

    # ------------------------------------------------------------------ 4. finish

    def _summary(self, result: EngineResult, *, in_order: bool
                 ) -> tuple[Sequence[OutcomeRecord], list[SummaryRow]]:
        vru_types = self._vru_types()
        benefit = self.settings.benefit
        base = self.grid.base

        def summary_of(records: Sequence[OutcomeRecord]) -> list[Any]:
            return summarize_with_benefit(records, benefit, models=base, grid_keys=self.keys,
                                          vru_types=vru_types)

        records: Sequence[OutcomeRecord]
        if self.settings.fmt == 'csv':
            records = canonical(join_records(self._kept, result.records), self.order)
            if not in_order:
                write_outcomes_csv(self.outcomes, records, grid_keys=self.keys)
            rows = summary_of(records)
        else:                   # the dataset: in case order on disk, summarised from it
            records = []
            if not in_order:
                rewrite_in_order(self.outcomes, self.order)
            if self._running is not None:   # gathered as the rows were written
                rows = _with_road_user_groups(self._running)
            elif benefit.ci is None:      # one combination at a time: bounded memory
                rows = summarize_parquet(self.outcomes, summary_of, group_of=lambda r: (
                    r.scenario, vru_group_of(r.case_id, vru_types)))
            else:                       # the bootstrap resamples cases over every row
                rows = summary_of(read_outcomes_parquet(self.outcomes))
        write_summary_tables(self.out_dir / SUMMARY_FILE, rows, vru_types)
        return records, rows

    def finish(self, result: EngineResult, *, in_order: bool = True,
               rows_written: int = 0) -> RunResult:
        """Write the tables and run.json of the run's records.

        :param result: what the engine returned (its records, with ``csv``)
        :param in_order: whether the records reached the outcome writer in case order
        :param rows_written: rows the outcome writer got in this run
        """
        start = time.perf_counter()
        if result.notes:   # what the engine saw that the user should know, beside the errors
            with open(self.out_dir / ERRORS_FILE, 'a', encoding='utf-8') as errors_file:
                errors_file.writelines(f'{note}\n' for note in result.notes)
        records, rows = self._summary(result, in_order=in_order)
        self.settings.timings['write_s'] = time.perf_counter() - start
        finished = self._done_before | result.finished_ids
        missing = [case_id for case_id in self.order if case_id not in finished]
        record = self._record(result, finished, missing, self._kept_rows + rows_written)
        record.write(self.out_dir / RUN_FILE)
        table = write_table1(self.out_dir / TABLE_FILE, rows, note=_stalled_note(result))
        return RunResult(records, rows, table, self.n_resumed, finished, missing, result,
                         record)

    def _record(self, result: EngineResult, finished: set[str], missing: list[str],
                n_records: int) -> RunRecord:
        data, grid, settings = self.data, self.grid, self.settings
        expected, invalid = len(data.cases), dict(result.invalid)
        seconds = result.seconds
        return RunRecord(
            source=settings.source_label or data.source,
            synthetic=data.synthetic,
            cases_file=data.path or None,
            n_cases=expected,
            engine=settings.engine,
            format=settings.fmt,
            grid={'fovs_deg': list(grid.fovs_deg), 'triggers_s': list(grid.triggers_s),
                  'reactions_s': list(grid.reactions_s), 'combinations': len(grid)},
            models=grid.describe_keys(),
            counts={
                'cases': expected, 'resumed': self.n_resumed, 'run': len(self._todo),
                'finished': len(finished), 'invalid': len(invalid), 'missing': len(missing),
                'bad_input': len(data.errors), 'records': n_records,
                'stalled': len(result.stalled_cases), 'stalled_rows': result.stalled_rows,
                'simulations_expected': (expected - len(invalid)) * len(grid),
                'messages_recorded': result.messages,
            },
            bad_cases=[str(e) for e in data.errors],
            n_rejected=len(data.errors),
            classified_unknown=data.classified,
            invalid_cases=invalid,
            missing_cases=missing[:MISSING_LISTED],
            interrupted=result.interrupted,
            stalled=result.stalled,
            stream=({**settings.stream, 'steps': result.steps,
                     'steps_per_s': result.steps / seconds if seconds else None,
                     'notes': len(result.notes)} if settings.stream else {}),
            bag=result.bag,
            timings={**settings.timings, 'engine_s': seconds,
                     'cases_per_s': len(result.finished_ids) / seconds if seconds > 0 else None},
            versions=versions(),
            created=datetime.datetime.now(datetime.UTC).isoformat(timespec='seconds'),
            command=settings.command,
            note=data.note,
            **settings.benefit.run_info(),
        )


def _stalled_note(result: EngineResult) -> str:
    """The line under table1.txt when rows were stalled (empty otherwise)."""
    if not result.stalled_rows:
        return ''
    return (f'{result.stalled_rows} row(s) of {len(result.stalled_cases)} case(s) were not '
            'evaluated (outcome not_evaluated, reason stalled: a stage did not answer in '
            'time) and are in no rate above; sweep --resume runs those cases again.\n')
