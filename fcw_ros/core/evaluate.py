# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""One case over a whole parameter grid, and the sweep over many cases.

:func:`evaluate_case` shares work between combinations: detections once per FOV (the line of
sight once for all FOVs), warnings once per FOV and trigger, the counterfactual once per
distinct brake onset. Its records are bit-identical to composing the stage functions
:func:`~fcw_ros.core.sensor.detect` -> :func:`~fcw_ros.core.fcw.warn` ->
:func:`~fcw_ros.core.driver.brake_command` -> :func:`~fcw_ros.core.outcome.evaluate_brake`
per combination, which is what :func:`evaluate_case_by_stages` (and the node graph) does.
"""

from __future__ import annotations

import collections
from collections.abc import Callable, Generator, Iterator, Sequence
from concurrent.futures import Future, ProcessPoolExecutor
import contextlib
from dataclasses import dataclass, fields
import gc
import math
import multiprocessing
import threading
from typing import TYPE_CHECKING

import numpy as np

from fcw_ros.core.case import Case, DT
from fcw_ros.core.driver import (
    brake_command,
    brake_onsets,
    BrakeCommand,
    NOT_DETECTED,
    REASONS,
)
from fcw_ros.core.fcw import TIME_DECIMALS, warn, Warning, warning_times
from fcw_ros.core.models.pipeline import (
    CaseWork,
    effective_decel,
    evaluate_config,
    prefetch_ttc,
    Row,
    sensor_series,
)
from fcw_ros.core.outcome import CaseKinematics, evaluate_brake, no_effect, NOT_EVALUATED, Outcome
from fcw_ros.core.params import ParamGrid
from fcw_ros.core.sensor import detect

if TYPE_CHECKING:
    from fcw_ros.core.columns import OutcomeColumns

__all__ = ['OUTCOME_COLUMNS', 'TTC_BATCH', 'OutcomeRecord', 'ProgressCallback', 'evaluate_case',
           'evaluate_case_by_stages', 'evaluate_cases', 'evaluate_cases_columns',
           'iter_sweep_columns', 'make_record', 'record_row', 'run_sweep', 'tuned_gc']

ProgressCallback = Callable[[int, int], None]


@dataclass(frozen=True)
class OutcomeRecord:
    """One row of ``outcomes.csv`` (SPEC.md section 8 and SPEC-models M8).

    None where a time does not exist. ``probability`` is the share of the combination's
    reaction bins (or draws) in this row (1 for a fixed reaction); ``brake_source`` is
    ``'driver'`` or ``'aeb'``, empty exactly when ``brake_time_s`` is None (left empty with a
    brake time it reads ``'driver'``); ``grid_values`` are the texts of the ``--grid`` key
    values, in axis order; ``reaction_model`` (not a file column) is ``'fixed'`` or the
    value of ``driver.reaction``.
    """

    case_id: str
    scenario: str
    weight: float
    fov_deg: float
    trigger_ttc_s: float
    reaction_s: float
    outcome: str
    reason: str
    warning_time_s: float | None
    brake_time_s: float | None
    original_impact_speed_mps: float
    impact_speed_mps: float
    speed_reduction_mps: float
    probability: float = 1.0
    brake_source: str = ''
    grid_values: tuple[str, ...] = ()
    reaction_model: str = 'fixed'

    def __post_init__(self) -> None:
        if not self.brake_source and self.brake_time_s is not None:
            object.__setattr__(self, 'brake_source', 'driver')

    @classmethod
    def of(cls, case: Case, fov_deg: float, trigger_ttc_s: float, row: Row, *,
           original_impact_speed_mps: float | None = None, grid_values: tuple[str, ...] = (),
           reaction_model: str = 'fixed') -> OutcomeRecord:
        """The record of one row of a combination, from the results of the stages: the
        case, the combination and its :class:`~fcw_ros.core.models.pipeline.Row` (the one
        constructor of the core, the evaluator node and the engines).

        :param original_impact_speed_mps: ``v_orig`` (default: the case's speed at t = 0)
        :param grid_values: the texts of the ``--grid`` values of the row's setting
        :param reaction_model: ``'fixed'`` or the reaction model of the setting
        """
        v_orig = (float(case.car.track.speed[-1]) if original_impact_speed_mps is None
                  else original_impact_speed_mps)
        return cls(case.case_id, case.scenario, case.weight, float(fov_deg),
                   float(trigger_ttc_s), row.reaction_s, row.outcome, row.reason,
                   row.warning_time_s, row.brake_time_s, v_orig, row.impact_speed_mps,
                   row.speed_reduction_mps, row.probability, row.brake_source, grid_values,
                   reaction_model)

    @classmethod
    def not_evaluated(cls, case: Case, fov_deg: float, trigger_ttc_s: float,
                      reaction_s: float | None, reason: str, *,
                      grid_values: tuple[str, ...] = (), reaction_model: str = 'fixed'
                      ) -> OutcomeRecord:
        """The row of a combination that has no outcome (``outcome`` :data:`~fcw_ros.core.
        outcome.NOT_EVALUATED`, ``reason`` e.g. :data:`~fcw_ros.core.outcome.STALLED`): what
        is known of the case and the combination, and nothing else -- no warning or brake
        time, impact speed and speed reduction NaN (empty cells), probability 1 (the whole
        combination), no brake source.

        :param reaction_s: the fixed reaction; None for a reaction distribution (NaN, an
            empty cell: the distribution's rows were never made)
        """
        return cls(case.case_id, case.scenario, case.weight, float(fov_deg),
                   float(trigger_ttc_s), math.nan if reaction_s is None else float(reaction_s),
                   NOT_EVALUATED, reason, None, None, float(case.car.track.speed[-1]),
                   math.nan, math.nan, 1.0, '', grid_values, reaction_model)

    @property
    def is_evaluated(self) -> bool:
        """Whether the row is an outcome (avoided, mitigated or no effect), not a
        combination that was not evaluated (:meth:`not_evaluated`)."""
        return self.outcome != NOT_EVALUATED


#: The fixed columns of outcomes.csv (SPEC 8, then SPEC-models M8); the ``--grid`` key
#: columns follow them.
OUTCOME_COLUMNS = tuple(f.name for f in fields(OutcomeRecord)[:15])


def make_record(case: Case, fov_deg: float, warning: Warning, brake: BrakeCommand,
                outcome: Outcome, *, brake_source: str = '',
                grid_values: tuple[str, ...] = ()) -> OutcomeRecord:
    """The record of one combination from the results of its stages.

    :param case: the case
    :param fov_deg: the FOV of the combination (deg)
    :param warning: its warning
    :param brake: its brake command
    :param outcome: its outcome
    :param brake_source: who braked (``''``: the driver when there is a brake time)
    :param grid_values: the ``--grid`` key values of the combination
    """
    return OutcomeRecord.of(case, fov_deg, warning.trigger_ttc_s, Row(
        brake.reaction_s, outcome.outcome, outcome.reason, warning.warning_time_s,
        brake.brake_time_s, outcome.impact_speed_mps, outcome.speed_reduction_mps, 1.0,
        brake_source), original_impact_speed_mps=outcome.original_impact_speed_mps,
        grid_values=grid_values)


def evaluate_case_by_stages(case: Case, grid: ParamGrid) -> list[OutcomeRecord]:
    """The stage functions composed per combination, as the node graph does (slow, plain).

    :param case: the case
    :param grid: the parameter grid
    :returns: one record per combination, in grid order
    """
    grid.validate()
    records = []
    for fov, trigger, reaction in grid.combinations():
        detections = detect(case, grid.sensor(fov))
        warning = warn(case.t, detections.detected, trigger)
        brake = brake_command(case, warning, reaction, grid.base.brake_decel_mps2)
        records.append(make_record(case, fov, warning, brake, evaluate_brake(case, brake)))
    return records


def evaluate_case(case: Case, grid: ParamGrid) -> list[OutcomeRecord]:
    """Every combination of ``grid`` on one case (SPEC.md sections 2 to 6, SPEC-models).

    With only the paper's models (:meth:`ParamGrid.paper_method`) this is the paper's
    evaluation; otherwise :func:`fcw_ros.core.models.pipeline.evaluate_config` runs every
    point of the model axes, sharing work between them through one
    :class:`~fcw_ros.core.models.pipeline.CaseWork`.

    :param case: the case
    :param grid: the parameter grid
    :returns: one record per combination (a reaction distribution: per combination,
        outcome, reason and brake source), model axes outermost, then grid order
    :raises ParameterError: on an invalid grid
    """
    grid.validate()
    if not grid.paper_method():
        return _evaluate_models(case, grid)
    case_id, scenario, weight = case.case_id, case.scenario, case.weight
    return [OutcomeRecord(case_id, scenario, weight, *row) for row in _paper_rows(case, grid)]


#: One row of :func:`_paper_rows`: fov, trigger, reaction, outcome, reason, warning time,
#: brake time, original impact speed, impact speed, speed reduction (the record's fields
#: after case_id, scenario and weight, in order; probability 1, brake source from the
#: brake time, as :meth:`OutcomeRecord.of` makes them for a fixed reaction).
PaperRow = tuple[float, float, float, str, str, float | None, float | None, float, float, float]


def _paper_rows(case: Case, grid: ParamGrid) -> list[PaperRow]:
    """The paper method (:meth:`ParamGrid.paper_method`) on one case, as plain rows in grid
    order: what :func:`evaluate_case` makes its records of (``grid`` validated)."""
    t = case.t
    # Only samples where some trigger may warn matter: the others are never looked at.
    window = (t >= -max(grid.triggers_s) - 0.5 * DT) & (t < -0.5 * DT)
    base = grid.base
    plan: list[tuple[float, float, float | None, float]] = []   # fov, trigger, t_w, reaction
    driver: list[float] = []
    triggers = [float(trigger) for trigger in grid.triggers_s]   # as warn_many gives them
    series = sensor_series(case, base, grid.fovs_deg, window)
    reactions = grid.reactions_s
    for fov, times in zip(grid.fovs_deg, warning_times(t, series, triggers), strict=True):
        for trigger, warning_time in zip(triggers, times, strict=True):
            plan.extend((fov, trigger, warning_time, reaction) for reaction in reactions)
            # driver_onset, inlined (once per simulation)
            driver.extend([math.nan] * len(reactions) if warning_time is None else
                          [round(warning_time + reaction, TIME_DECIMALS)
                           for reaction in reactions])
    decel = effective_decel(case, base)
    found = brake_onsets(case, np.array(driver), None, NOT_DETECTED, decel=decel)
    onsets = found.onsets.tolist()
    live = found.live.tolist()
    reasons = found.reason.tolist()
    distinct = sorted({onset for onset, runs in zip(onsets, live, strict=True) if runs})
    v_orig = float(case.car.track.speed[-1])
    by_onset: dict[float, Outcome] = {}
    if distinct:
        outcomes = CaseKinematics.of(case).braking_outcomes(distinct, decel)
        by_onset = dict(zip(distinct, outcomes, strict=True))
    rows: list[PaperRow] = []
    without: dict[int, Outcome] = {}   # the no-effect outcome of each reason (one per case)
    for (fov, trigger, warning_time, reaction), onset, runs, reason in zip(
            plan, onsets, live, reasons, strict=True):
        if runs:
            outcome = by_onset[onset]
        else:
            outcome = without.get(reason) or without.setdefault(
                reason, no_effect(REASONS[reason], v_orig))
        rows.append((float(fov), trigger, reaction, outcome.outcome,
                     outcome.reason, warning_time,
                     None if math.isnan(onset) else onset, outcome.original_impact_speed_mps,
                     outcome.impact_speed_mps, outcome.speed_reduction_mps))
    return rows




def evaluate_cases_columns(cases: Sequence[Case], grid: ParamGrid) -> OutcomeColumns:
    """:func:`evaluate_case` over ``cases`` (case order, then grid order), as columns.

    The same values as the records (:class:`~fcw_ros.core.columns.OutcomeColumns`); with
    the paper method no record object is built.

    :param cases: the cases
    :param grid: the parameter grid
    :raises ParameterError: on an invalid grid
    """
    from fcw_ros.core.columns import Coded, OutcomeColumns  # noqa: PLC0415 (imports this)

    grid.validate()
    if not grid.paper_method():
        return OutcomeColumns.from_records(
            [r for records in evaluate_cases(cases, grid) for r in records])
    rows: list[PaperRow] = []
    row_case: list[int] = []
    for index, case in enumerate(cases):
        case_rows = _paper_rows(case, grid)
        rows.extend(case_rows)
        row_case.extend([index] * len(case_rows))
    n = len(rows)
    by_field = list(zip(*rows, strict=True)) if rows else [()] * 10
    case_codes = np.asarray(row_case, dtype=np.int32)
    ids = tuple(case.case_id for case in cases)
    scenarios = Coded.of(case.scenario for case in cases)
    weights = np.asarray([case.weight for case in cases], dtype=np.float64)
    brake = np.asarray(by_field[6], dtype=np.float64)
    floats = {
        'weight': weights[case_codes],
        'fov_deg': np.asarray(by_field[0], dtype=np.float64),
        'trigger_ttc_s': np.asarray(by_field[1], dtype=np.float64),
        'reaction_s': np.asarray(by_field[2], dtype=np.float64),
        'warning_time_s': np.asarray(by_field[5], dtype=np.float64),
        'brake_time_s': brake,
        'original_impact_speed_mps': np.asarray(by_field[7], dtype=np.float64),
        'impact_speed_mps': np.asarray(by_field[8], dtype=np.float64),
        'speed_reduction_mps': np.asarray(by_field[9], dtype=np.float64),
        'probability': np.ones(n),
    }
    texts = {
        'case_id': Coded(ids, case_codes),
        'scenario': scenarios.take(case_codes),
        'outcome': Coded.of(by_field[3]),
        'reason': Coded.of(by_field[4]),
        # OutcomeRecord: 'driver' exactly when there is a brake time (fixed reaction)
        'brake_source': Coded(('', 'driver'), (~np.isnan(brake)).astype(np.int32)),
        'grid_values': Coded(((),), np.zeros(n, dtype=np.int32)),
        'reaction_model': Coded(('fixed',), np.zeros(n, dtype=np.int32)),
    }
    return OutcomeColumns(floats, texts)


#: Cases whose predicted TTC (SPEC-models-2 M9) is computed in one call (evaluate_cases).
TTC_BATCH = 64


def evaluate_cases(cases: Sequence[Case], grid: ParamGrid) -> Iterator[list[OutcomeRecord]]:
    """:func:`evaluate_case` of each case, in order (the same records), with the predicted
    TTC of a model grid computed for :data:`TTC_BATCH` cases at a time
    (:func:`fcw_ros.core.models.pipeline.prefetch_ttc`)."""
    grid.validate()
    if grid.paper_method():
        for case in cases:
            yield evaluate_case(case, grid)
        return
    configs = [setting.config for setting in grid.settings()]
    for start in range(0, len(cases), TTC_BATCH):
        works = [CaseWork(case) for case in cases[start:start + TTC_BATCH]]
        prefetch_ttc(works, configs, grid.triggers_s)
        for work in works:
            yield _evaluate_models(work.case, grid, work)


def _evaluate_models(case: Case, grid: ParamGrid, work: CaseWork | None = None
                     ) -> list[OutcomeRecord]:
    work = CaseWork(case) if work is None else work
    return [OutcomeRecord.of(case, fov, trigger, row, grid_values=setting.values,
                             reaction_model=setting.config.reaction_model)
            for setting in grid.settings()
            for fov, trigger, row in evaluate_config(work, setting.config, grid.fovs_deg,
                                                     grid.triggers_s, grid.reactions_s)]


_GC_LOCK = threading.Lock()
_GC_DEPTH = [0]   # nesting depth of tuned_gc (a list: changed in place)


@contextlib.contextmanager
def tuned_gc(threshold: int = 20_000) -> Iterator[None]:
    """Fewer garbage-collector passes while a sweep allocates millions of small objects.

    The objects alive at the start (the cases, the modules) are frozen out of the
    collector's scans and the first-generation threshold is raised; both are restored
    afterwards. Nothing is left uncollected: cycles are still found, only less often. Nested
    uses are free: only the outermost one changes the settings.

    :param threshold: first-generation threshold while it is active
    """
    with _GC_LOCK:
        _GC_DEPTH[0] += 1
        outermost = _GC_DEPTH[0] == 1
    old = gc.get_threshold()
    if outermost:
        gc.collect()
        gc.freeze()
        gc.set_threshold(threshold, max(old[1], 20), max(old[2], 20))
    try:
        yield
    finally:
        with _GC_LOCK:
            _GC_DEPTH[0] -= 1
        if outermost:
            gc.set_threshold(*old)
            gc.unfreeze()


#: What a worker makes of a task's columns before it returns them (kept in them:
#: :meth:`~fcw_ros.core.columns.OutcomeColumns.prepared`), e.g. the text of outcomes.csv.
Prepare = Callable[['OutcomeColumns'], object]


# What forked workers inherit: the cases and the grid of the running sweep (set in place).
_WORKER_STATE: dict[str, tuple[Sequence[Case], ParamGrid, Prepare | None]] = {}


#: Cases per task of :func:`iter_sweep_columns` at most (a task's columns: about 9,000 rows).
TASK_CASES = 256
#: Tasks per worker of :func:`iter_sweep_columns` under way or finished but not yet taken:
#: the workers go on while the caller writes, and at most this many results wait in memory.
TASKS_AHEAD = 4


def _sweep_chunk(bounds: tuple[int, int]) -> OutcomeColumns:
    cases, grid, prepare = _WORKER_STATE['sweep']
    return _prepared(evaluate_cases_columns(cases[bounds[0]:bounds[1]], grid), prepare)


def _sweep_cases(payload: tuple[Sequence[Case], ParamGrid, Prepare | None]) -> OutcomeColumns:
    cases, grid, prepare = payload
    return _prepared(evaluate_cases_columns(cases, grid), prepare)


def _prepared(columns: OutcomeColumns, prepare: Prepare | None) -> OutcomeColumns:
    if prepare is not None:   # e.g. the rows of outcomes.csv, formatted in the worker
        prepare(columns)
    return columns


def _task_bounds(total: int, workers: int, task_cases: int) -> list[tuple[int, int]]:
    # about 8 tasks per worker for a small run (an even load to the end), at most task_cases
    size = max(1, min(task_cases, -(-total // (8 * max(1, workers)))))
    return [(lo, min(lo + size, total)) for lo in range(0, total, size)]


def iter_sweep_columns(cases: Sequence[Case], grid: ParamGrid, *, workers: int = 1,
                       task_cases: int = TASK_CASES, prepare: Prepare | None = None
                       ) -> Generator[tuple[int, int, OutcomeColumns], None, None]:
    """Evaluate the cases in tasks of consecutive cases; yield ``(lo, hi, columns)`` of
    ``cases[lo:hi]`` task by task, in case order.

    With ``workers > 1`` one pool of processes (forked once where the platform can: they
    inherit the cases) evaluates the tasks, up to :data:`TASKS_AHEAD` per worker ahead of
    the caller, so that the workers go on while the caller writes a result. Closing the
    generator early (``break``, an exception) cancels the tasks not started.

    :param cases: the cases
    :param grid: the grid (validated here)
    :param workers: processes; 1 evaluates in this process
    :param task_cases: cases per task at most
    :param prepare: with workers, called in the worker on each task's columns before they
        are returned (what it makes is kept in them,
        :meth:`~fcw_ros.core.columns.OutcomeColumns.prepared`: e.g. the text of
        outcomes.csv); a module-level function or a partial of one where workers are not
        forked
    """
    grid.validate()
    total = len(cases)
    bounds = _task_bounds(total, workers, task_cases)
    if workers <= 1 or len(bounds) < 2:
        for lo, hi in bounds:
            yield lo, hi, evaluate_cases_columns(cases[lo:hi], grid)
        return
    forked = 'fork' in multiprocessing.get_all_start_methods()
    if forked:   # forked workers inherit the cases: nothing big is pickled on the way in
        _WORKER_STATE['sweep'] = (cases, grid, prepare)
        pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context('fork'))
    else:
        pool = ProcessPoolExecutor(workers)
    pending: collections.deque[tuple[int, int, Future[OutcomeColumns]]] = collections.deque()
    todo = iter(bounds)
    try:
        while True:
            while len(pending) < TASKS_AHEAD * workers:
                task = next(todo, None)
                if task is None:
                    break
                lo, hi = task
                future = (pool.submit(_sweep_chunk, task) if forked else
                          pool.submit(_sweep_cases, (list(cases[lo:hi]), grid, prepare)))
                pending.append((lo, hi, future))
            if not pending:
                return
            lo, hi, future = pending.popleft()
            yield lo, hi, future.result()
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        if forked:
            _WORKER_STATE.clear()


def record_row(record: OutcomeRecord) -> tuple[object, ...]:
    """The record's fields in order, as ``dataclasses.astuple`` gives them, without its
    deep copy (the values are immutable: numbers, strings, a tuple of strings), about 20x
    cheaper per record; ``OutcomeRecord(*row)`` rebuilds the record."""
    return tuple(vars(record).values())


def run_sweep(cases: Sequence[Case], grid: ParamGrid, *, workers: int = 1,
              progress: ProgressCallback | None = None) -> list[OutcomeRecord]:
    """Evaluate every case over the grid.

    :param cases: the cases
    :param grid: the parameter grid
    :param workers: processes to use; 1 runs in this process
    :param progress: called as ``progress(cases_done, cases_total)`` as work completes
    :returns: records in case order, then grid order (the same whatever ``workers``)
    """
    grid.validate()
    total = len(cases)
    records: list[OutcomeRecord] = []
    for _, hi, columns in iter_sweep_columns(cases, grid, workers=workers):
        records.extend(columns.records())
        if progress is not None:
            progress(hi, total)
    return records
