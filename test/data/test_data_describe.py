# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The Markdown tables of docs/data.md (python -m fcw_ros.data.describe)."""

from __future__ import annotations

import pytest

from fcw_ros.data import describe
from fcw_ros.data.population import generate_population


def test_describe_counts_every_scenario() -> None:
    cases = generate_population(60, 3)
    text = describe.describe(cases)
    rows = {line.split('|')[1].strip(): line for line in text.splitlines()
            if line.startswith('| ') and line.split('|')[2].strip().isdigit()}
    assert set(rows) == {'CN', 'CF', 'L', 'TL', 'TR', 'OTHER', 'ALL'}
    assert rows['ALL'].split('|')[2].strip() == '60'
    assert rows['CN'].split('|')[2].strip() == '20'  # 33 % of 60 by largest remainder


def test_sweep_table_sets_ours_beside_the_paper() -> None:
    table = describe.sweep_table(generate_population(18, 5))
    lines = table.splitlines()
    assert lines[0].startswith('| scenario |')
    cn = next(line for line in lines if line.startswith('| CN |'))
    assert '| 81 / 7 |' in cn and '| 51 / 15 |' in cn and '| 11-81 |' in cn


def test_main_prints_the_confusion_matrix(capsys: pytest.CaptureFixture[str]) -> None:
    assert describe.main(['--population', 'euro_ncap', '--count', '12']) == 0
    out = capsys.readouterr().out
    assert 'SYNTHETIC' in out and '| label \\ classified |' in out
