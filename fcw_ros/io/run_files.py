# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The writers of the small files of a run's output directory (their names:
:mod:`fcw_ros.io.results`).

A run (``sweep`` with any engine, ``python -m fcw_ros.core``) leaves, under its output
directory: ``outcomes.csv`` (or the Parquet dataset ``outcomes.parquet/``, written by
:mod:`fcw_ros.io.results`), ``summary.csv`` and, when a case is not a cyclist,
``road_users.csv`` beside it (:func:`write_summary_tables`), ``table1.txt``
(:func:`write_table1`), ``errors.txt`` (:func:`write_errors`), ``run.json``
(:class:`RunRecord`), with the graph engine the MCAP bag ``bag/`` (``bag_2``, ... on each
``--resume``), and with near misses ``conflicts.csv`` and ``nuisance.csv``
(:mod:`fcw_ros.core.conflict`). The evaluator node writes its tables through the same
writers; the report reads ``run.json`` back as a :class:`RunRecord`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import contextlib
from dataclasses import dataclass, field, fields
import importlib.metadata
import json
import os
from pathlib import Path
import platform
from typing import Any

from fcw_ros import __version__
from fcw_ros.core.case import SCENARIO_NAMES
from fcw_ros.core.errors import FcwError, FormatError
from fcw_ros.core.outputs import atomic_output
from fcw_ros.core.results import format_table1, SummaryRow, write_summary_csv
from fcw_ros.core.road_users import write_road_users_beside
from fcw_ros.io.cases import error_record
from fcw_ros.io.results import RUN_FILE

__all__ = ['RunRecord', 'group_label', 'versions', 'write_errors', 'write_summary_tables',
           'write_table1']



def versions() -> dict[str, str]:
    """Versions of fcw_ros, Python and the libraries a run depends on (``run.json``)."""
    out = {'fcw_ros': __version__, 'python': platform.python_version()}
    for dist in ('numpy', 'shapely', 'rosbags', 'mcap', 'rclpy', 'ros-jazzy-rclpy'):
        with contextlib.suppress(importlib.metadata.PackageNotFoundError):
            out[dist] = importlib.metadata.version(dist)
    return out


def group_label(group: str) -> str:
    """A scenario group as Table 1 names it, e.g. ``CN (crossing nearside)``."""
    return group if group == 'ALL' else f'{group} ({SCENARIO_NAMES.get(group, group)})'


def write_errors(path: str | os.PathLike[str], errors: Sequence[FcwError]) -> None:
    """``errors.txt``: one line per rejected case (file:line, case id, field, reason).

    :param path: the file (replaced; empty when there is no error)
    :param errors: the rejected cases
    """
    with atomic_output(path) as handle:
        for error in errors:
            handle.write(f'{error_record(error)}\n')


def write_summary_tables(path: str | os.PathLike[str], rows: Sequence[SummaryRow],
                         vru_types: Mapping[str, str]) -> None:
    """``summary.csv`` (SPEC.md section 8) and, when a case is not a cyclist, the
    ``road_users.csv`` beside it (:mod:`fcw_ros.core.road_users`).

    :param path: the summary file
    :param rows: its rows (e.g. :func:`fcw_ros.core.uncertainty.summarize_with_benefit`)
    :param vru_types: case id -> road-user type, in the order of the outcomes
    """
    write_summary_csv(path, rows)
    write_road_users_beside(path, vru_types)


def write_table1(path: str | os.PathLike[str], rows: Sequence[SummaryRow], *,
                 note: str = '') -> str:
    """``table1.txt``: the Table-1-like text table, groups named (:func:`group_label`);
    empty without rows.

    :param note: text after the table (a blank line between), e.g. that rows were stalled
    :returns: the table's text (the commands print it too)
    """
    table = format_table1(rows, label=group_label) if rows else ''
    if note:
        table = f'{table}\n{note}' if table else note
    with atomic_output(path) as handle:
        handle.write(table)
    return table


@dataclass(frozen=True)
class RunRecord:
    """``run.json``: what was run, written by every run and read back by the report.

    Every key is optional when read (an older or hand-written file); the commands write
    them all (``ci`` only with ``--ci``).

    :ivar source: the data source label, e.g. 'synthetic cases (paper)', 'case file x.csv'
    :ivar synthetic: whether the cases are synthetic (if absent: the label says so)
    :ivar cases_file: the case file or bag of the run
    :ivar n_cases: cases run (crashes, after rejected and duplicate ones)
    :ivar engine: 'core', 'graph' or 'dask'
    :ivar format: 'csv' or 'parquet' (the outcome records)
    :ivar grid: the grid's lists (``fovs_deg``, ``triggers_s``, ``reactions_s``) and
        ``combinations``
    :ivar models: ``keys`` (every SPEC-models key -> its value), ``grid`` (the axes),
        ``changed`` (the keys away from the default): ``ParamGrid.describe_keys``
    :ivar counts: cases, resumed, run, finished, invalid, missing, bad_input, records,
        stalled (cases with ``not_evaluated`` rows, stream engine), stalled_rows (those
        rows; in ``records`` too, in no rate), simulations_expected, messages_recorded
    :ivar bad_cases: the rejected cases, one line each
    :ivar n_rejected: their number
    :ivar classified_unknown: ``UNKNOWN`` cases classified from their trajectories
    :ivar invalid_cases: case id -> why the evaluation refused it
    :ivar missing_cases: ids of the cases without outcomes (first 1000)
    :ivar interrupted: the run was stopped (SIGINT, SIGTERM)
    :ivar stalled: the graph gave up waiting (``--stall-timeout``), or a stream stage did
        not answer a step in time (``--step-timeout``)
    :ivar stream: the stream engine's options and steps, or empty
    :ivar bag: the MCAP bag of the run (graph engine), or None
    :ivar timings: seconds of loading, running, writing; cases per second
    :ivar versions: name -> version (:func:`versions`)
    :ivar created: ISO 8601 time, UTC
    :ivar command: the command line
    :ivar note: what the run says about its data (a fallback data set)
    :ivar injury_risk: the injury-risk curves of the risk columns
    :ivar ci: the ``--ci`` bootstrap (replicates, seed, level, method), or empty
    :ivar extrapolation: the national counts of ``--extrapolate`` (file, source, year, notes,
        casualties, caveat; SPEC-models-2 M12), or empty
    """

    source: str | None = None
    synthetic: bool | None = None
    cases_file: str | None = None
    n_cases: int | None = None
    engine: str | None = None
    format: str | None = None
    grid: Mapping[str, Any] = field(default_factory=dict)
    models: Mapping[str, Any] = field(default_factory=dict)
    counts: Mapping[str, Any] = field(default_factory=dict)
    bad_cases: Sequence[str] = ()
    n_rejected: int | None = None
    classified_unknown: int | None = None
    invalid_cases: Mapping[str, str] = field(default_factory=dict)
    missing_cases: Sequence[str] = ()
    interrupted: bool | None = None
    stalled: bool | None = None
    stream: Mapping[str, Any] = field(default_factory=dict)
    bag: str | None = None
    timings: Mapping[str, Any] = field(default_factory=dict)
    versions: Mapping[str, Any] = field(default_factory=dict)
    created: str | None = None
    command: str | None = None
    note: str | None = None
    injury_risk: Sequence[Mapping[str, Any]] = ()
    ci: Mapping[str, Any] = field(default_factory=dict)
    extrapolation: Mapping[str, Any] = field(default_factory=dict)

    @property
    def is_synthetic(self) -> bool:
        """``synthetic``, or when absent whether the source label says 'synthetic'."""
        if self.synthetic is not None:
            return self.synthetic
        return 'synthetic' in (self.source or '').lower()

    @property
    def keys(self) -> Mapping[str, Any]:
        """Every SPEC-models key -> its value in the run (``models.keys``; {} if absent)."""
        keys = self.models.get('keys')
        return keys if isinstance(keys, Mapping) else {}

    def to_json(self) -> dict[str, Any]:
        """The JSON object (keys in field order; ``ci``, ``stream`` and ``extrapolation``
        left out when empty)."""
        out: dict[str, Any] = {}
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name in _LEFT_OUT_WHEN_EMPTY and not value:
                continue
            if isinstance(value, tuple):
                value = list(value)
            out[item.name] = value
        return out

    def write(self, path: str | os.PathLike[str]) -> None:
        """Write ``run.json`` (replaced whole; no NaN)."""
        with atomic_output(path) as handle:
            handle.write(json.dumps(self.to_json(), indent=2, allow_nan=False) + '\n')

    @classmethod
    def from_json(cls, raw: Any, *, where: str = RUN_FILE) -> RunRecord:
        """The record of a parsed ``run.json`` object (unknown keys are ignored).

        :raises FormatError: not an object, or a key of the wrong type (named)
        """
        if not isinstance(raw, Mapping):
            raise FormatError(where, 'expected a JSON object')
        values: dict[str, Any] = {}
        for item in fields(cls):
            kinds = _KINDS[item.name]
            value = raw.get(item.name)
            if value is None:
                continue
            if not isinstance(value, kinds) or (isinstance(value, bool) and bool not in kinds):
                raise FormatError(where, f'expected {" or ".join(k.__name__ for k in kinds)}',
                                  field=item.name)
            values[item.name] = tuple(value) if isinstance(value, list) else value
        return cls(**values)

    @classmethod
    def read(cls, path: str | os.PathLike[str]) -> RunRecord:
        """Read ``run.json``; a missing file gives an empty record.

        :raises FormatError: the file exists but is not a JSON object of these keys
        """
        path = Path(path)
        if not path.exists():
            return cls()
        try:
            raw = json.loads(path.read_text(encoding='utf-8'))
        except (OSError, ValueError) as exc:
            raise FormatError(str(path), f'not readable JSON ({exc})') from None
        return cls.from_json(raw, where=str(path))


_KINDS: dict[str, tuple[type, ...]] = {
    'source': (str,), 'synthetic': (bool,), 'cases_file': (str,), 'n_cases': (int,),
    'engine': (str,), 'format': (str,), 'grid': (Mapping,), 'models': (Mapping,),
    'counts': (Mapping,), 'bad_cases': (list,), 'n_rejected': (int,),
    'classified_unknown': (int,), 'invalid_cases': (Mapping,), 'missing_cases': (list,),
    'interrupted': (bool,), 'stalled': (bool,), 'stream': (Mapping,), 'bag': (str,),
    'timings': (Mapping,), 'versions': (Mapping,), 'created': (str,), 'command': (str,),
    'note': (str,), 'injury_risk': (list,), 'ci': (Mapping,),
    'extrapolation': (Mapping,)}
"""The JSON type of each :class:`RunRecord` key (an int key refuses a bool)."""

_LEFT_OUT_WHEN_EMPTY = frozenset({'ci', 'stream', 'extrapolation'})
"""Keys written only when a run has them (``--ci``, ``--engine stream``, ``--extrapolate``)."""
