# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Exact sums part by part (fcw_ros.core.exact_sums) and the summary gathered chunk by chunk
(fcw_ros.core.results.RunningSummary): compared with math.fsum and with summarize() of the
records, never with numbers of their own."""

from __future__ import annotations

from dataclasses import replace
import itertools
import math
from pathlib import Path

import numpy as np
import pytest

from fcw_ros.core.columns import OutcomeColumns
from fcw_ros.core.evaluate import evaluate_case, evaluate_cases_columns
from fcw_ros.core.exact_sums import ExactSums
from fcw_ros.core.models import build_keys
from fcw_ros.core.params import PAPER_GRID
from fcw_ros.core.results import RunningSummary, summarize, write_summary_csv
from fcw_ros.core.testing import generate_cases

CASES = [replace(case, weight=0.25 + 0.5 * (i % 3), scenario=('CN', 'CF', 'L')[i % 3])
         for i, case in enumerate(generate_cases(15, seed=11))]


@pytest.mark.parametrize('kind', ['normal', 'wide', 'tiny', 'special'])
def test_exact_sums_are_fsum_in_any_split(kind: str) -> None:
    rng = np.random.default_rng(len(kind))
    for _ in range(30):
        n, cells_n = int(rng.integers(1, 2000)), int(rng.integers(1, 12))
        shape = (3, n)
        if kind == 'normal':
            values = rng.normal(size=shape)
        elif kind == 'wide':      # exponents over most of the float range
            values = rng.normal(size=shape) * 10.0 ** rng.integers(-300, 300, size=shape)
        elif kind == 'tiny':      # down to subnormals
            values = np.abs(rng.normal(size=shape)) * np.exp(-rng.uniform(0, 740, size=shape))
        else:
            values = rng.choice([0.0, -0.0, 5e-324, -5e-324, 1e-310, 0.1, 0.2, 0.3, 1e300],
                                size=shape)
        cells = rng.integers(0, cells_n, size=n)
        sums = ExactSums(3)
        cut = int(rng.integers(0, n + 1))
        sums.add(cells[:cut], values[:, :cut])
        sums.add(cells[cut:], values[:, cut:])
        for quantity in range(3):
            for group in ([0], list(range(cells_n)), list(range(1, cells_n, 2))):
                want = math.fsum(values[quantity][np.isin(cells, group)].tolist())
                got = sums.total(quantity, group)
                assert got == want and math.copysign(1, got) == math.copysign(1, want)


def test_exact_sums_refuse_what_fsum_cannot_sum() -> None:
    sums = ExactSums(1)
    with pytest.raises(ValueError, match='not finite'):
        sums.add(np.array([0]), np.array([[math.inf]]))
    with pytest.raises(ValueError, match='shape'):
        sums.add(np.array([0, 1]), np.array([[1.0]]))
    assert sums.total(0, [0, 5]) == 0.0


def _parts(columns: OutcomeColumns, case_bounds: list[int]) -> list[OutcomeColumns]:
    # whole cases per part: the rows of cases [a, b) are contiguous in case order
    ids = columns.case_ids()
    starts = [i for i, case_id in enumerate(ids) if i == 0 or ids[i - 1] != case_id]
    starts.append(len(ids))
    return [columns.take(np.arange(starts[a], starts[b]))
            for a, b in itertools.pairwise(case_bounds) if a < b]


@pytest.mark.parametrize('sets', [[], ['driver.reaction=normal:1.0,0.3', 'system=fcw+aeb']])
def test_running_summary_of_parts_is_the_summary_of_the_records(tmp_path: Path,
                                                                sets: list[str]) -> None:
    grid = PAPER_GRID.with_keys(*build_keys(sets=sets)) if sets else PAPER_GRID
    records = [r for case in CASES for r in evaluate_case(case, grid)]
    columns = evaluate_cases_columns(CASES, grid)
    write_summary_csv(tmp_path / 'records.csv', summarize(records))
    for bounds in ([0, 15], [0, 1, 2, 9, 15], [0, 7, 8, 15]):
        running = RunningSummary()
        for part in _parts(columns, bounds):
            running.add(part)
        write_summary_csv(tmp_path / 'parts.csv', running.rows())
        assert (tmp_path / 'parts.csv').read_bytes() == (tmp_path / 'records.csv').read_bytes()


def test_parts_out_of_order_keep_the_order_of_the_run(tmp_path: Path) -> None:
    records = [r for case in CASES for r in evaluate_case(case, PAPER_GRID)]
    columns = evaluate_cases_columns(CASES, PAPER_GRID)
    rank = {case.case_id: i for i, case in enumerate(CASES)}
    running = RunningSummary()
    for part in reversed(_parts(columns, [0, 4, 10, 15])):
        order = np.asarray([rank[c] for c in part.case_ids()]) * 2**24 + np.arange(len(part))
        running.add(part, order)
    write_summary_csv(tmp_path / 'records.csv', summarize(records))
    write_summary_csv(tmp_path / 'parts.csv', running.rows())
    assert (tmp_path / 'parts.csv').read_bytes() == (tmp_path / 'records.csv').read_bytes()


def test_rows_of_a_road_user_group_are_the_summary_of_its_cases(tmp_path: Path) -> None:
    group_of = {case.case_id: ('VRU-cyclist' if i % 2 else 'VRU-pedestrian')
                for i, case in enumerate(CASES)}
    columns = evaluate_cases_columns(CASES, PAPER_GRID)
    running = RunningSummary(group_of=group_of.__getitem__)
    for part in _parts(columns, [0, 5, 15]):
        running.add(part)
    for group in ('VRU-cyclist', 'VRU-pedestrian'):
        members = [r for case in CASES if group_of[case.case_id] == group
                   for r in evaluate_case(case, PAPER_GRID)]
        want = [row for row in summarize(members) if row.scenario == 'ALL']
        write_summary_csv(tmp_path / 'want.csv', want)
        write_summary_csv(tmp_path / 'got.csv', running.rows_of_group(group))
        assert (tmp_path / 'got.csv').read_bytes() == (tmp_path / 'want.csv').read_bytes()
    assert running.rows_of_group('VRU-ptw') == []
