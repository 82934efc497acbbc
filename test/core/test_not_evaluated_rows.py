# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Rows ``not_evaluated`` (reason ``stalled``, the stream engine's stalled combinations)
through every reader and writer of outcomes: CSV and Parquet round trips with their empty
cells, the summary and its intervals counting evaluated rows only, and resume dropping the
case of such a row (docs/stream.md section 6)."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import pytest

from fcw_ros.app.core_cli import resume_records
from fcw_ros.core.case import Case
from fcw_ros.core.columns import OutcomeColumns
from fcw_ros.core.errors import FormatError
from fcw_ros.core.evaluate import OutcomeRecord, run_sweep
from fcw_ros.core.models.axes import build_keys
from fcw_ros.core.params import ParamGrid
from fcw_ros.core.results import (
    completed_case_ids,
    evaluated,
    not_evaluated_ids,
    OutcomeWriter,
    read_outcomes_csv,
    summarize,
    write_outcomes_csv,
)
from fcw_ros.core.uncertainty import BenefitOptions, CiSpec, summarize_with_benefit
from fcw_ros.data.generate import iter_cases

GRID = ParamGrid(fovs_deg=(50.0, 70.0), triggers_s=(2.0,), reactions_s=(0.6, 1.2))


@pytest.fixture(scope='module')
def cases() -> list[Case]:
    return list(iter_cases('paper', 6, 7))


@pytest.fixture(scope='module')
def core(cases: list[Case]) -> list[OutcomeRecord]:
    return run_sweep(cases, GRID)


def with_stalled(records: list[OutcomeRecord], cases: list[Case], case_index: int,
                 from_row: int) -> list[OutcomeRecord]:
    """The records with case ``case_index``'s rows from its ``from_row``-th on replaced by
    stalled rows (as the stream engine writes a case stalled there)."""
    case = cases[case_index]
    out: list[OutcomeRecord] = []
    seen = 0
    for record in records:
        seen += record.case_id == case.case_id
        out.append(OutcomeRecord.not_evaluated(case, record.fov_deg, record.trigger_ttc_s,
                                               record.reaction_s, 'stalled')
                   if record.case_id == case.case_id and seen > from_row else record)
    return out


def same(a: OutcomeRecord, b: OutcomeRecord) -> bool:
    """Equal records, NaN equal to NaN."""
    for field in dataclasses.fields(OutcomeRecord):
        x, y = getattr(a, field.name), getattr(b, field.name)
        if isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y):
            continue
        if x != y:
            return False
    return True


def test_csv_round_trip_with_empty_cells(tmp_path: Path, cases: list[Case],
                                         core: list[OutcomeRecord]) -> None:
    rows = with_stalled(core, cases, 2, 1)
    path = tmp_path / 'outcomes.csv'
    write_outcomes_csv(path, rows)
    lines = path.read_text().splitlines()
    stalled = [line for line in lines if ',not_evaluated,' in line]
    assert len(stalled) == 3
    assert stalled[0] == (f'{cases[2].case_id},{cases[2].scenario},'
                          f'{cases[2].weight!r},50.0,2.0,1.2,not_evaluated,stalled,,,'
                          f'{float(cases[2].car.track.speed[-1])!r},,,1.0,')
    back = read_outcomes_csv(path)
    assert len(back) == len(rows) and all(same(a, b) for a, b in zip(back, rows, strict=True))
    # the columnar writer and the incremental writer write the same bytes
    columns = tmp_path / 'columns.csv'
    write_outcomes_csv(columns, OutcomeColumns.from_records(rows))
    appended = tmp_path / 'appended.csv'
    with OutcomeWriter(appended) as writer:
        writer.write(rows[:5])
        writer.write(OutcomeColumns.from_records(rows[5:]))
    assert columns.read_bytes() == path.read_bytes() == appended.read_bytes()


def test_a_distribution_row_has_no_reaction(tmp_path: Path, cases: list[Case]) -> None:
    row = OutcomeRecord.not_evaluated(cases[0], 50.0, 2.0, None, 'stalled',
                                      grid_values=('lognormal:0.9,0.3',),
                                      reaction_model='lognormal:0.9,0.3')
    path = tmp_path / 'outcomes.csv'
    write_outcomes_csv(path, [row], grid_keys=('driver.reaction',))
    assert path.read_text().splitlines()[1].split(',')[5:8] == ['', 'not_evaluated', 'stalled']
    (back,) = read_outcomes_csv(path)
    assert math.isnan(back.reaction_s) and back.reaction_model == 'lognormal:0.9,0.3'


def test_reading_still_refuses_empty_numbers_of_an_outcome(tmp_path: Path,
                                                           core: list[OutcomeRecord]) -> None:
    path = tmp_path / 'outcomes.csv'
    write_outcomes_csv(path, core[:1])
    header, line = path.read_text().splitlines()
    cells = line.split(',')
    cells[11] = ''                                 # impact speed of an evaluated row
    path.write_text(f'{header}\n{",".join(cells)}\n')
    with pytest.raises(FormatError, match='impact_speed_mps'):
        read_outcomes_csv(path)
    cells[6], cells[7] = 'not_evaluated', ''       # no outcome, but no reason either
    path.write_text(f'{header}\n{",".join(cells)}\n')
    with pytest.raises(FormatError, match='reason'):
        read_outcomes_csv(path)


def test_the_summary_counts_evaluated_rows_only(cases: list[Case],
                                                core: list[OutcomeRecord]) -> None:
    rows = with_stalled(core, cases, 2, 1)
    kept = [r for r in rows if r.outcome != 'not_evaluated']
    assert len(kept) == len(rows) - 3
    assert evaluated(rows) == kept and evaluated(kept) is kept
    assert not_evaluated_ids(rows) == {cases[2].case_id: 3}
    assert summarize(rows) == summarize(kept)
    assert summarize(OutcomeColumns.from_records(rows)) == summarize(kept)
    by_combo = {(r.scenario, r.combination): r.n_cases for r in summarize(rows)}
    assert by_combo[('ALL', (50.0, 2.0, 0.6))] == len(cases)        # evaluated there
    assert by_combo[('ALL', (70.0, 2.0, 0.6))] == len(cases) - 1    # stalled there
    ci = BenefitOptions(ci=CiSpec(40, 3))
    assert summarize_with_benefit(rows, ci) == summarize_with_benefit(kept, ci)
    assert summarize_with_benefit(OutcomeColumns.from_records(rows), ci) == \
        summarize_with_benefit(kept, ci)


def test_resume_drops_a_case_with_a_stalled_row(tmp_path: Path, cases: list[Case],
                                                core: list[OutcomeRecord]) -> None:
    rows = with_stalled(core, cases, 2, 3)     # one stalled row, three evaluated ones
    path = tmp_path / 'outcomes.csv'
    write_outcomes_csv(path, rows)
    ids = {c.case_id for c in cases}
    assert completed_case_ids(rows, GRID.combinations()) == ids - {cases[2].case_id}
    assert resume_records(path, cases, GRID) == [r for r in core
                                                 if r.case_id != cases[2].case_id]


def test_resume_with_models_drops_a_case_with_a_stalled_row(tmp_path: Path,
                                                            cases: list[Case]) -> None:
    grid = GRID.with_keys(*build_keys(sets=('driver.reaction=lognormal:0.9,0.3',))).validate()
    core = run_sweep(cases[:3], grid)
    stalled = [r for r in core if r.case_id != cases[1].case_id or r.fov_deg == 50.0]
    stalled.append(OutcomeRecord.not_evaluated(cases[1], 70.0, 2.0, None, 'stalled',
                                               grid_values=core[0].grid_values,
                                               reaction_model=core[0].reaction_model))
    path = tmp_path / 'outcomes.csv'
    keys = grid.axis_keys
    write_outcomes_csv(path, stalled, grid_keys=keys)
    kept = resume_records(path, cases[:3], grid)
    assert {r.case_id for r in kept} == {cases[0].case_id, cases[2].case_id}


def test_parquet_round_trip_resume_and_summary(tmp_path: Path, cases: list[Case],
                                               core: list[OutcomeRecord]) -> None:
    pytest.importorskip('pyarrow')
    from fcw_ros.io.results import (
        ParquetOutcomeWriter,
        read_outcomes_parquet,
        resume_parquet,
        summarize_parquet,
    )

    rows = with_stalled(core, cases, 0, 0)     # the first case stalled from its first row
    path = tmp_path / 'outcomes.parquet'
    with ParquetOutcomeWriter(path) as writer:
        writer.write(rows)
    back = read_outcomes_parquet(path)
    assert all(same(a, b) for a, b in zip(back, rows, strict=True))
    kept = [r for r in rows if r.outcome != 'not_evaluated']
    assert summarize_parquet(path) == summarize(kept)
    ids, n_rows = resume_parquet(path, cases, GRID)
    assert ids == {c.case_id for c in cases[1:]} and n_rows == len(kept)
    assert read_outcomes_parquet(path) == kept
