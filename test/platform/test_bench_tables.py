# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The performance tables of README.md and bench/README.md are what the committed results
file (bench/results/latest.json) gives: ``python bench/tables.py`` writes them from it, so
a figure changes only with the results it came from."""

from __future__ import annotations

import copy
import importlib.util
import json
from pathlib import Path
import sys

ROOT = Path(__file__).resolve().parents[2]


def _tables():   # bench/ is not a package: load bench/tables.py as a module
    spec = importlib.util.spec_from_file_location('bench_tables', ROOT / 'bench' / 'tables.py')
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules['bench_tables'] = module
    spec.loader.exec_module(module)
    return module


def test_readme_tables_are_the_results_file() -> None:
    tables = _tables()
    figures = json.loads((ROOT / 'bench' / 'results' / 'latest.json').read_text())['figures']
    for path, names in tables.FILES.items():
        text = path.read_text()
        assert tables.updated(text, figures, names) == text, (
            f'{path.relative_to(ROOT)}: its performance table is not the one '
            'bench/results/latest.json gives: run python bench/tables.py')
    assert tables.main(['--check']) == 0


def test_every_row_names_its_command_and_follows_the_results() -> None:
    tables = _tables()
    figures = json.loads((ROOT / 'bench' / 'results' / 'latest.json').read_text())['figures']
    table = tables.render('summary', figures)
    rows = [line for line in table.splitlines()[2:] if line.startswith('|')]
    assert len(rows) == len([k for k in figures if k in (
        'core', 'graph', 'core_cli', 'reference', 'bag', 'floor', 'startup', 'memory',
        'models', 'report', 'loading', 'scale', 'stream')])
    assert all(line.count('`') >= 2 for line in rows)   # a command in every row
    for key, entry in figures.items():
        assert entry['command'] and entry['commit'] and entry['measured'], key
    # another value in the results file gives another table
    changed = copy.deepcopy(figures)
    changed['core']['value'] = figures['core']['value'] + 1.0
    assert tables.render('summary', changed) != table
