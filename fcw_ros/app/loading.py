# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The cases of a run, for the commands that compose the packages (``sweep``,
``python -m fcw_ros.core``): case files and bags through the io readers, the default
synthetic population of :mod:`fcw_ros.data`, and the trajectory classifier of
:mod:`fcw_ros.data.classify` for ``UNKNOWN`` cases.

The core never imports this module (nor io nor data); the commands hand it the cases.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
import functools
from pathlib import Path
import sys
from typing import Any, overload

from fcw_ros.app.core_cli import apply_classifier, Classifier
from fcw_ros.core.case import Case
from fcw_ros.core.errors import FcwError

__all__ = ['DataSet', 'RepeatedCases', 'cached_store', 'cases_are_synthetic', 'classify_unknown',
           'data_set', 'default_classifier', 'drop_duplicates', 'load_data', 'read_bag_cases',
           'source_label']


@dataclass
class DataSet:
    """The cases of a run, where they come from, and the bad ones."""

    cases: list[Case]
    source: str
    path: str
    synthetic: bool
    errors: list[FcwError] = field(default_factory=list)
    note: str = ''
    classified: int = 0
    conflicts: list[Case] = field(default_factory=list)
    """The near misses (``kind: conflict``): run for their warnings only, never in
    :attr:`cases` (see :mod:`fcw_ros.core.conflict`)."""
    warnings: list[Any] = field(default_factory=list)
    """Plausibility warnings of the reader (:class:`fcw_ros.io.plausibility.LoadWarning`)."""


def _bundled_bags() -> list[Path]:
    """The sample scenario bags, the paper-population sample first (the fallback data)."""
    here = Path(__file__).resolve().parent
    dirs = [here.parent / 'bags', Path(sys.prefix) / 'share' / 'fcw_ros' / 'bags']
    found: list[Path] = []
    for directory in dirs:
        if directory.is_dir():
            found.extend(sorted(directory.glob('*.mcap'),
                                key=lambda path: (path.name != 'paper_sample.mcap', path.name)))
    return found


def load_data(cases_path: str | None = None, bag_path: str | None = None,
              **read_options: Any) -> DataSet:
    """The cases of a run: a case file, a bag, or the project's default data.

    Default (neither given): the paper-like synthetic population of ``fcw_ros.data``
    (``ensure_default_population``) when it exists; else the first sample bag in
    ``bags/``; else 50 cases of the core's seeded test generator. Every fallback says so
    in :attr:`DataSet.note`.

    :param read_options: passed to :func:`fcw_ros.io.read.read_cases` for a given path
        (:func:`fcw_ros.io.read.reader_options`)
    :raises FormatError: when the file cannot be read at all
    """
    from fcw_ros.io.read import read_cases as load_case_source  # noqa: PLC0415

    path = cases_path or bag_path
    if path:
        return data_set(load_case_source(path, **read_options), str(path))
    made: Path | None = None
    try:
        from fcw_ros.data.generate import ensure_default_population  # noqa: PLC0415
    except ImportError:
        pass
    else:
        made = ensure_default_population()
    if made is not None:
        where = str(cached_store(made))
        result = load_case_source(where)
        return DataSet(list(result.cases), 'synthetic paper-like population (fcw_ros.data)',
                       where, True, list(result.errors))
    bags = _bundled_bags()
    if bags:
        result = read_bag_cases(bags[0])
        return DataSet(list(result.cases), f'sample bag {bags[0].name} (synthetic)',
                       str(bags[0]), True, list(result.errors),
                       note='fcw_ros.data.ensure_default_population is not available; '
                            f'using the sample bag {bags[0]}')
    from fcw_ros.core.testing import generate_cases  # noqa: PLC0415

    cases = generate_cases(50, seed=0)
    return DataSet(cases, 'synthetic test cases (fcw_ros.core.testing, seed 0)',
                   'fcw_ros.core.testing', True,
                   note='no default population and no sample bag: using 50 generated '
                        'test cases')


def cached_store(jsonl: Path) -> Path:
    """The case store beside a cached JSON Lines file, written from it when missing or older.

    The default population is generated once as fcw-case/1 JSON Lines (the exchange
    format) and kept beside it as a case store (:mod:`fcw_ros.io.store`), which loads
    several times faster; the store is rewritten whenever the JSON Lines file is newer.

    :param jsonl: the cached ``.jsonl`` / ``.jsonl.gz`` file
    :returns: the store, or ``jsonl`` itself when the store cannot be written there
    """
    from fcw_ros.io.cases import load_cases  # noqa: PLC0415
    from fcw_ros.io.store import STORE_SUFFIX, write_store  # noqa: PLC0415

    name = jsonl.name.removesuffix('.gz').removesuffix('.jsonl')
    store = jsonl.with_name(name + STORE_SUFFIX)
    try:
        if store.exists() and store.stat().st_mtime_ns >= jsonl.stat().st_mtime_ns:
            return store
        loaded = load_cases(jsonl)
        if loaded.errors:      # never cache a partial population
            return jsonl
        write_store(store, loaded.cases)
    except OSError:
        return jsonl
    return store


def _is_synthetic(case: Case) -> bool:
    """Generated cases say so: ``meta.synthetic``, a ``SYN-`` id, or a synthetic source."""
    return (bool(case.meta.get('synthetic')) or case.case_id.startswith('SYN-')
            or 'synthetic' in str(case.meta.get('source', '')).lower())


def cases_are_synthetic(cases: Sequence[Case]) -> bool:
    """Whether every case says it is generated (``meta.synthetic``, a ``SYN-`` id, or a
    ``meta.source`` naming it synthetic): a run on them is labelled synthetic everywhere.

    Any one of the three marks is enough: a generated case that only carries its id or its
    source still is one, and calling real data synthetic is the safer of the two mistakes.
    """
    return bool(cases) and all(_is_synthetic(case) for case in cases)


def source_label(path: str, cases: Sequence[Case], synthetic: bool) -> str:
    """The data source label of ``run.json`` (``--source`` overrides it).

    Synthetic cases: 'synthetic cases (POPULATION)' from their ``meta.population``, else
    'synthetic cases from FILE'; others: 'case file FILE' ('cases given in memory' without
    a file).
    """
    name = Path(path).name if path else ''
    if synthetic:
        populations = sorted({str(case.meta['population']) for case in cases
                              if 'population' in case.meta})
        if populations:
            return f'synthetic cases ({", ".join(populations)})'
        return f'synthetic cases from {name}' if name else 'synthetic cases'
    return f'case file {name}' if name else 'cases given in memory'


def data_set(result: Any, path: str) -> DataSet:
    """The :class:`DataSet` of what a reader returned (a :class:`~fcw_ros.io.cases.LoadResult`):
    crashes and near misses apart, the synthetic mark and the label of the source.

    :param result: has ``cases``, ``errors`` and (optional) ``warnings``
    :param path: the case file or bag read ('' for cases given in memory)
    """
    from fcw_ros.core.conflict import split_kinds  # noqa: PLC0415

    synthetic = cases_are_synthetic(result.cases)
    crashes, conflicts = split_kinds(result.cases)
    return DataSet(crashes, source_label(path, result.cases, synthetic), path, synthetic,
                   list(result.errors), conflicts=conflicts,
                   warnings=list(getattr(result, 'warnings', [])))


def read_bag_cases(path: Path) -> Any:
    from fcw_ros.io.bag import read_scenarios  # noqa: PLC0415

    return read_scenarios(path)


def drop_duplicates(data: DataSet) -> None:
    from fcw_ros.core.errors import CaseError  # noqa: PLC0415

    seen: set[str] = set()
    kept = []
    for case in data.cases:
        if case.case_id in seen:
            data.errors.append(CaseError(case.case_id, 'case_id', 'duplicate case id; the '
                                         'later one is skipped', source=data.path))
            continue
        seen.add(case.case_id)
        kept.append(case)
    data.cases = kept


def default_classifier(traffic: str = 'right') -> Classifier:
    """The trajectory classifier of :mod:`fcw_ros.data.classify` for UNKNOWN cases.

    :param traffic: ``'right'`` or ``'left'``-hand traffic
    """
    from fcw_ros.data.classify import classify_case  # noqa: PLC0415

    return functools.partial(classify_case, traffic=traffic)


def classify_unknown(data: DataSet, *, traffic: str = 'right', enabled: bool = True,
                     classify: Classifier | None = None) -> int:
    """Label the ``UNKNOWN`` cases of ``data`` from their trajectories (in place).

    :param data: the loaded cases
    :param traffic: driving side
    :param enabled: False keeps every label (``--no-classify``)
    :param classify: the classifier (default: :func:`default_classifier` of ``traffic``)
    :returns: the number of cases classified (also in :attr:`DataSet.classified`)
    """
    n_unknown = sum(1 for c in data.cases if c.scenario == 'UNKNOWN')
    data.classified = 0
    if not enabled:
        return 0
    if n_unknown:
        data.cases = apply_classifier(data.cases, classify or default_classifier(traffic))
        data.classified = n_unknown
    if any(c.scenario == 'UNKNOWN' for c in data.conflicts):
        # near misses are grouped by scenario too (nuisance.csv); not counted above
        data.conflicts = apply_classifier(data.conflicts, classify or default_classifier(traffic))
    return data.classified


class RepeatedCases(Sequence[Case]):
    """``cases`` repeated ``times`` times, each copy with its own id (``<id>~r<k>``).

    For throughput and memory studies (bench/, the 10^6-row test): the copies share the
    arrays of the originals (no copy made) and are built when indexed, so a sequence of
    millions of cases takes the memory of the originals. Their outcomes are those of the
    originals: repeating adds rows, not information.
    """

    def __init__(self, cases: Sequence[Case], times: int):
        self.cases = list(cases)
        self.times = int(times)

    def __len__(self) -> int:
        return len(self.cases) * self.times

    def _one(self, index: int) -> Case:
        k, i = divmod(index, len(self.cases))
        base = self.cases[i]
        if k == 0:
            return base
        # dataclasses.replace(base, case_id=...) without its per-field work (0.7 against
        # 5.5 us a copy): every field but the id is the original's, already validated
        copy = object.__new__(type(base))
        copy.__dict__.update(vars(base))
        copy.__dict__['case_id'] = f'{base.case_id}~r{k}'
        return copy

    @overload
    def __getitem__(self, index: int) -> Case: ...

    @overload
    def __getitem__(self, index: slice) -> list[Case]: ...

    def __getitem__(self, index: int | slice) -> Case | list[Case]:
        if isinstance(index, slice):
            return [self._one(i) for i in range(*index.indices(len(self)))]
        if index < 0:
            index += len(self)
        if not 0 <= index < len(self):
            raise IndexError(index)
        return self._one(index)
