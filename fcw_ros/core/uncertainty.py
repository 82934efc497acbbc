# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Confidence intervals of every rate of summary.csv (SPEC-models M7).

``--ci B,SEED``: a 95 % percentile bootstrap over **cases**, resampled with replacement
within each scenario (a stratified bootstrap: every replicate keeps the number of cases of
each scenario; case weights are kept). For each group (ALL and each scenario) and each
parameter combination, the rate of replicate b is

    sum_i c_bi * num_i / sum_i c_bi * den_i,

where c_bi is how often case i is drawn in replicate b, num_i the case's weight x
probability over the rows of the outcome (or x risk, for an injury risk) and den_i its
weight x probability. The interval is the 2.5th and 97.5th percentile of the B replicates
(numpy's default linear interpolation); columns ``<rate>_lo`` and ``<rate>_hi``.

The whole computation is two matrix products per scenario, (B x n_s draw counts) @ (n_s x
combinations*rates) -- the per-case outcome matrix is built once -- so B = 1000 over the
paper's grid and population takes well under a second (bench/bench_report.py).

Where the driver reaction is integrated by Monte Carlo (``driver.integration mc:N,SEED``),
each rate also gets ``<rate>_mcse``, its Monte Carlo standard error: with x_i a case's value
(share of its N draws with the outcome, or its mean risk) and v_i the variance of the
per-draw value over the case's rows, MCSE = sqrt(sum_i w_i^2 v_i / N) / sum_i w_i. The
variance of the risk within one row (draws merged into one row have one mean impact speed)
is not known from outcomes.csv, so the risk MCSE is a lower bound.
"""

from __future__ import annotations

from collections.abc import Callable, Hashable, Mapping, Sequence
import dataclasses
from dataclasses import dataclass
import math
import re
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from fcw_ros.core.injury import curves_as_json, DEFAULT_CURVES, load_curves, RiskCurve, row_risks
from fcw_ros.core.national import avoided_columns, column_names, load_national, NationalCounts
from fcw_ros.core.outcome import NOT_EVALUATED
from fcw_ros.core.results import evaluated, summarize, SummaryRow
from fcw_ros.core.road_users import vru_groups

__all__ = ['ALL', 'RATE_COLUMNS', 'BenefitOptions', 'CiSpec', 'OutcomeMatrix',
           'add_ci_arguments', 'benefit_from_args', 'bootstrap_intervals', 'ci_column_names',
           'ci_from_args', 'interval_columns', 'mc_draws_of', 'mc_standard_errors',
           'normal_width', 'parse_ci', 'rate_names', 'record_key', 'replicate_sums', 'row_key',
           'summarize_with_benefit', 'with_intervals', 'with_national']

ALL = 'ALL'
RATE_COLUMNS = ('avoided_rate', 'mitigated_rate', 'no_effect_rate')
_OUTCOMES = ('avoided', 'mitigated', 'no_effect')
LEVEL = 0.95


class _Row(Protocol):
    # What an outcome record must have (fcw_ros.core.evaluate.OutcomeRecord has it).
    @property
    def case_id(self) -> str: ...
    @property
    def scenario(self) -> str: ...
    @property
    def weight(self) -> float: ...
    @property
    def outcome(self) -> str: ...
    @property
    def impact_speed_mps(self) -> float: ...
    @property
    def original_impact_speed_mps(self) -> float: ...
    @property
    def fov_deg(self) -> float: ...
    @property
    def trigger_ttc_s(self) -> float: ...
    @property
    def reaction_s(self) -> float: ...


def record_key(record: Any) -> Hashable:
    """The combination of an outcome row as summary.csv groups it: FOV, trigger, reaction
    (None for a reaction distribution), ``--grid`` values, reaction model."""
    model = getattr(record, 'reaction_model', 'fixed')
    return (float(record.fov_deg), float(record.trigger_ttc_s),
            float(record.reaction_s) if model == 'fixed' else None,
            tuple(getattr(record, 'grid_values', ())), model)


def row_key(row: SummaryRow) -> Hashable:
    """The same key of a summary row (see :func:`record_key`)."""
    return (float(row.fov_deg), float(row.trigger_ttc_s),
            float(row.reaction_s) if row.reaction_model == 'fixed' else None,
            tuple(row.grid_values), row.reaction_model)


_paper_combination = record_key


@dataclass(frozen=True)
class CiSpec:
    """``--ci B,SEED``: bootstrap replicates and the seed of their generator."""

    replicates: int
    seed: int


def parse_ci(text: str) -> CiSpec:
    """Parse ``B,SEED`` (B >= 2 replicates, SEED >= 0 an integer).

    :raises ValueError: naming the value and what is allowed
    """
    match = re.fullmatch(r'\s*(\d+)\s*,\s*(\d+)\s*', text)
    if not match:
        raise ValueError(f'--ci {text!r}: expected B,SEED (two integers, e.g. 1000,1)')
    replicates, seed = int(match.group(1)), int(match.group(2))
    if replicates < 2:
        raise ValueError(f'--ci {text!r}: B must be at least 2 replicates')
    return CiSpec(replicates, seed)


def add_ci_arguments(parser: Any) -> None:
    """Add ``--ci B,SEED`` and ``--injury-risk FILE`` to an argparse parser (``python -m
    fcw_ros.core``, ``sweep``); :func:`benefit_from_args` reads them."""
    parser.add_argument(
        '--injury-risk', metavar='FILE', default=None,
        help='YAML file of injury-risk curves (risk = 1/(1+exp(-(b0+b1 v))), v impact speed '
             'in km/h) replacing the default cyclist curves in summary.csv (risk_<s> '
             'columns; layout in docs/report.md)')
    parser.add_argument(
        '--ci', metavar='B,SEED', default=None,
        help='95 %% percentile bootstrap intervals of every rate of summary.csv: B replicates '
             'over cases, resampled within each scenario, numpy generator seeded with SEED; '
             'adds the columns <rate>_lo and <rate>_hi (and <rate>_mcse with driver.integration '
             'mc). Default: no intervals')
    parser.add_argument(
        '--extrapolate', metavar='FILE.yaml', default=None,
        help='annual national casualties per severity (overall or per scenario, with source '
             'and year; layout in docs/models.md, M12): summary.csv gains '
             'avoided_per_year_<s> (with _lo, _hi under --ci). Default: none')


def ci_from_args(args: Any) -> CiSpec | None:
    """The :class:`CiSpec` of parsed arguments (None without ``--ci``).

    :raises ValueError: a bad ``--ci`` value
    """
    text = getattr(args, 'ci', None)
    return None if text is None else parse_ci(str(text))


@dataclass(frozen=True)
class BenefitOptions:
    """The injury-risk curves and the ``--ci`` bootstrap of a run."""

    curves: tuple[RiskCurve, ...] = DEFAULT_CURVES
    ci: CiSpec | None = None
    national: NationalCounts | None = None

    def run_info(self) -> dict[str, Any]:
        """What run.json records of them: ``injury_risk`` (the curves), ``ci`` and
        ``extrapolation`` (the ``--extrapolate`` file, SPEC-models-2 M12)."""
        info: dict[str, Any] = {'injury_risk': curves_as_json(self.curves)}
        if self.national is not None:
            info['extrapolation'] = self.national.run_info()
        if self.ci is not None:
            info['ci'] = {'replicates': self.ci.replicates, 'seed': self.ci.seed,
                          'level': LEVEL, 'method': 'percentile bootstrap over cases, '
                          'stratified by scenario'}
        return info


def benefit_from_args(args: Any) -> BenefitOptions:
    """The :class:`BenefitOptions` of parsed arguments.

    :raises ValueError: a bad ``--ci`` value
    :raises FormatError: a bad ``--injury-risk`` file (file and field named)
    """
    path = getattr(args, 'injury_risk', None)
    curves = DEFAULT_CURVES if path is None else load_curves(path)
    extrapolate = getattr(args, 'extrapolate', None)
    national = None if extrapolate is None else load_national(extrapolate, curves)
    return BenefitOptions(curves, ci_from_args(args), national)


def mc_draws_of(models: Any) -> int | None:
    """N of ``driver.integration mc:N,SEED`` in a model configuration (None: no draws)."""
    text = str(getattr(models, 'driver_integration', 'exact') or 'exact')
    match = re.fullmatch(r'mc:(\d+),\d+', text.replace(' ', ''))
    return int(match.group(1)) if match else None


def summarize_with_benefit(records: Sequence[Any], options: BenefitOptions, *,
                           models: Any = None, grid_keys: Sequence[str] = (),
                           vru_types: Mapping[str, str] | None = None) -> list[SummaryRow]:
    """summary.csv rows of a run: :func:`fcw_ros.core.results.summarize` with the run's
    curves, and with ``--ci`` the M7 columns (``<rate>_mcse`` too where the model
    configuration draws reactions by Monte Carlo).

    :param vru_types: ``case_id -> Case.vru_type``; when a case is not a cyclist, the rows
        end with one group per road-user type present, ``VRU-<type>`` (the ``ALL`` rows of
        that type's cases, in the order cyclist, pedestrian, ptw); cyclists only (or None):
        no such group, the rows of SPEC 8 alone (:func:`fcw_ros.core.road_users.vru_groups`)

    Rows ``not_evaluated`` (stalled) are left out of every group, rate and interval.
    """
    records = evaluated(records)
    rows = _summary_rows(records, options, models, grid_keys)
    if options.national is not None and rows:
        rows = with_national(rows, records, options.national, curves=options.curves,
                             ci=options.ci)
    blank = ([(name, None) for name in column_names(options.national, options.curves,
                                                    ci=options.ci is not None)]
             if options.national is not None else [])
    for group, members in vru_groups(records, vru_types):
        rows += [dataclasses.replace(row, scenario=group).with_columns(blank)
                 for row in _summary_rows(members, options, models, grid_keys)
                 if row.scenario == ALL]
    return rows


def with_national(rows: Sequence[SummaryRow], records: Sequence[_Row],
                  national: NationalCounts, *, curves: Sequence[RiskCurve] = DEFAULT_CURVES,
                  ci: CiSpec | None = None) -> list[SummaryRow]:
    """Summary rows with the M12 columns ``avoided_per_year_<s>`` (``_lo``, ``_hi`` with
    ``ci``) appended (:mod:`fcw_ros.core.national`; the VRU-<type> groups get empty cells)."""
    matrix = OutcomeMatrix(records, curves)
    columns = avoided_columns(matrix, national, curves, ci)
    names = column_names(national, curves, ci=ci is not None)
    return [row.with_columns(columns.get((row.scenario, row_key(row)))
                             or [(name, None) for name in names]) for row in rows]


def _summary_rows(records: Sequence[Any], options: BenefitOptions, models: Any,
                  grid_keys: Sequence[str]) -> list[SummaryRow]:
    rows = summarize(records, curves=options.curves, grid_keys=grid_keys)
    if options.ci is None or not rows:
        return rows
    return with_intervals(rows, records, options.ci, curves=options.curves,
                          mc_draws=mc_draws_of(models))


def rate_names(curves: Sequence[RiskCurve] = DEFAULT_CURVES) -> list[str]:
    """Every rate of summary.csv: the three outcome rates, then each risk and its original."""
    names = list(RATE_COLUMNS)
    for curve in curves:
        names += [f'risk_{curve.name}', f'risk_{curve.name}_original']
    return names


def ci_column_names(curves: Sequence[RiskCurve] = DEFAULT_CURVES, *, mcse: bool = False
                    ) -> list[str]:
    """The M7 columns in file order: ``<rate>_lo``, ``<rate>_hi`` (``<rate>_mcse``) per rate."""
    names = []
    for rate in rate_names(curves):
        names += [f'{rate}_lo', f'{rate}_hi'] + ([f'{rate}_mcse'] if mcse else [])
    return names


class OutcomeMatrix:
    """Per case and combination: the numerators and denominator of every rate.

    ``num[i, k, m]`` = sum over the rows of case i at combination k of weight x probability x
    (indicator of outcome m, or risk m); ``den[i, k]`` = sum of weight x probability;
    ``second[i, k, m]`` the same sum of probability x value^2 (for Monte Carlo errors).

    :param records: outcome rows (``probability`` is read where present, else 1); a
        ``not_evaluated`` row (stalled) is left out
    :param curves: injury-risk curves
    :param combination: the key of a row's combination (default :func:`record_key`, as
        summary.csv groups rows)
    """

    def __init__(self, records: Sequence[_Row], curves: Sequence[RiskCurve] = DEFAULT_CURVES,
                 *, combination: Callable[[Any], Hashable] = _paper_combination):
        self.curves = tuple(curves)
        self.rates = rate_names(self.curves)
        if any(record.outcome == NOT_EVALUATED for record in records):
            records = [record for record in records if record.outcome != NOT_EVALUATED]
        case_index: dict[str, int] = {}
        combo_index: dict[Hashable, int] = {}
        scenario_of: list[str] = []
        rows_case = np.empty(len(records), dtype=np.int64)
        rows_combo = np.empty(len(records), dtype=np.int64)
        weight = np.empty(len(records))
        probability = np.empty(len(records))
        for n, record in enumerate(records):
            case = case_index.setdefault(record.case_id, len(case_index))
            if case == len(scenario_of):
                scenario_of.append(record.scenario)
            rows_case[n] = case
            rows_combo[n] = combo_index.setdefault(combination(record), len(combo_index))
            weight[n] = float(record.weight)
            probability[n] = float(getattr(record, 'probability', 1.0))
        outcome = np.array([record.outcome for record in records], dtype=object)
        with_fcw, original = row_risks(self.curves, outcome,
                                       [float(r.impact_speed_mps) for r in records],
                                       [float(r.original_impact_speed_mps) for r in records])
        values = np.empty((len(records), len(self.rates)))
        for m, name in enumerate(_OUTCOMES):
            values[:, m] = outcome == name
        values[:, 3::2] = with_fcw
        values[:, 4::2] = original
        self.case_ids = list(case_index)
        self.scenarios = scenario_of
        self.combinations = list(combo_index)
        n_cases, n_combos = len(case_index), len(combo_index)
        flat = rows_case * n_combos + rows_combo
        wp = weight * probability
        self.den = np.bincount(flat, weights=wp, minlength=n_cases * n_combos).reshape(
            n_cases, n_combos)
        num = np.zeros((n_cases * n_combos, len(self.rates)))
        second = np.zeros((n_cases * n_combos, len(self.rates)))
        np.add.at(num, flat, wp[:, None] * values)
        np.add.at(second, flat, probability[:, None] * values * values)
        self.num: npt.NDArray[np.float64] = num.reshape(n_cases, n_combos, len(self.rates))
        self.second: npt.NDArray[np.float64] = second.reshape(n_cases, n_combos,
                                                              len(self.rates))
        self.probability = np.bincount(flat, weights=probability,
                                       minlength=n_cases * n_combos).reshape(n_cases, n_combos)
        self.weight = np.zeros(n_cases)
        self.weight[rows_case] = weight

    def groups(self) -> list[tuple[str, npt.NDArray[np.int64]]]:
        """``(group, case indices)``: ALL, then each scenario (sorted; order of the file's
        rows is the business of summary.csv, which is keyed by name)."""
        scenarios = np.array(self.scenarios, dtype=object)
        out = [(ALL, np.arange(len(self.scenarios), dtype=np.int64))]
        for name in sorted(set(self.scenarios)):
            out.append((name, np.flatnonzero(scenarios == name).astype(np.int64)))
        return out


def bootstrap_intervals(matrix: OutcomeMatrix, spec: CiSpec, *, level: float = LEVEL,
                        differences: Sequence[tuple[str, str, str]] = (),
                        reductions: Sequence[tuple[str, str, str]] = ()
                        ) -> dict[tuple[str, Hashable], dict[str, float | None]]:
    """Stratified percentile bootstrap intervals of every rate (see the module docstring).

    :param matrix: the per-case outcome matrix
    :param spec: replicates and seed (the same seed gives the same intervals)
    :param level: the coverage (0.95: the 2.5th and 97.5th percentiles)
    :param differences: ``(name, a, b)``: also the interval of rate a - rate b (computed per
        replicate, e.g. the risk reduction ``risk_mais3_original - risk_mais3``), as
        ``<name>_lo`` / ``<name>_hi``; the draws, and so every other interval, are unchanged
    :param reductions: ``(name, a, b)``: the same for the relative reduction 1 - a / b (e.g.
        of a risk against its original)
    :returns: (group, combination) -> {``<rate>_lo``: .., ``<rate>_hi``: ..}; None where a
        replicate has no weight (a rate that does not exist)
    """
    n_combos, n_rates = len(matrix.combinations), len(matrix.rates)
    per_group = replicate_sums(matrix, spec)
    tail = 100.0 * (1.0 - level) / 2.0
    out: dict[tuple[str, Hashable], dict[str, float | None]] = {}
    for name, sums in per_group.items():
        cube = sums.reshape(spec.replicates, n_combos, n_rates + 1)
        den = cube[:, :, n_rates]
        present: npt.NDArray[np.bool_] = np.asarray(
            (matrix.den[_members(matrix, name)] > 0).any(axis=0))
        with np.errstate(invalid='ignore', divide='ignore'):
            rates = cube[:, :, :n_rates] / den[:, :, None]
        names = list(matrix.rates)
        if differences or reductions:
            index = {rate: m for m, rate in enumerate(matrix.rates)}
            extra = [rates[:, :, index[a]] - rates[:, :, index[b]] for _, a, b in differences]
            with np.errstate(invalid='ignore', divide='ignore'):
                extra += [1.0 - rates[:, :, index[a]] / rates[:, :, index[b]]
                          for _, a, b in reductions]
            rates = np.concatenate([rates, np.stack(extra, axis=2)], axis=2)
            names += [d[0] for d in (*differences, *reductions)]
        valid: npt.NDArray[np.bool_] = np.asarray((den > 0).all(axis=0))
        low, high = np.percentile(rates, [tail, 100.0 - tail], axis=0)
        for k, combo in enumerate(matrix.combinations):
            if not present[k]:
                continue
            cells: dict[str, float | None] = {}
            ok = bool(valid[k])
            for m, rate in enumerate(names):
                cells[f'{rate}_lo'] = float(low[k, m]) if ok else None
                cells[f'{rate}_hi'] = float(high[k, m]) if ok else None
            out[(name, combo)] = cells
    return out


def replicate_sums(matrix: OutcomeMatrix, spec: CiSpec) -> dict[str, npt.NDArray[np.float64]]:
    """The bootstrap replicates of every group: ``group -> (B, combinations * (rates + 1))``,
    per replicate and combination the resampled sums of the rate numerators (``num``) and,
    last, of the denominator (``den``); ALL is the sum of the scenarios' replicates (the
    draws of :func:`bootstrap_intervals`, which computes its intervals from these)."""
    rng = np.random.default_rng(spec.seed)
    n_combos, n_rates = len(matrix.combinations), len(matrix.rates)
    width = n_combos * (n_rates + 1)
    stacked = np.concatenate([matrix.num, matrix.den[:, :, None]], axis=2).reshape(-1, width)
    total = np.zeros((spec.replicates, width))
    per_group: dict[str, npt.NDArray[np.float64]] = {}
    for name, members in matrix.groups()[1:]:
        n = members.size
        # Draw counts of each case in each replicate: B x n multinomial(n, 1/n).
        counts = rng.multinomial(n, np.full(n, 1.0 / n), size=spec.replicates)
        sums = counts.astype(np.float64) @ stacked[members]
        per_group[name] = sums
        total += sums
    per_group[ALL] = total
    return per_group


def _members(matrix: OutcomeMatrix, group: str) -> npt.NDArray[np.int64]:
    for name, members in matrix.groups():
        if name == group:
            return members
    raise KeyError(group)


def mc_standard_errors(matrix: OutcomeMatrix, draws: int
                       ) -> dict[tuple[str, Hashable], dict[str, float | None]]:
    """Monte Carlo standard error of every rate (``<rate>_mcse``) for N = ``draws`` draws per
    case and combination (see the module docstring).

    :raises ValueError: draws < 1
    """
    if draws < 1:
        raise ValueError(f'Monte Carlo draws must be >= 1, not {draws}')
    with np.errstate(invalid='ignore', divide='ignore'):
        prob = matrix.probability[:, :, None]
        mean = np.where(prob > 0, matrix.num / (matrix.weight[:, None, None] * prob), 0.0)
        second = np.where(prob > 0, matrix.second / prob, 0.0)
    variance = np.clip(second - mean * mean, 0.0, None)
    weighted = (matrix.weight[:, None, None] ** 2) * variance / draws
    out: dict[tuple[str, Hashable], dict[str, float | None]] = {}
    for name, members in matrix.groups():
        weight_sum = (matrix.weight[members, None] * (matrix.den[members] > 0)).sum(axis=0)
        error = np.sqrt(weighted[members].sum(axis=0))
        for k, combo in enumerate(matrix.combinations):
            if weight_sum[k] <= 0:
                continue
            out[(name, combo)] = {f'{rate}_mcse': float(error[k, m] / weight_sum[k])
                                  for m, rate in enumerate(matrix.rates)}
    return out


def interval_columns(matrix: OutcomeMatrix, spec: CiSpec, *, mc_draws: int | None = None
                     ) -> dict[tuple[str, Hashable], list[tuple[str, float | None]]]:
    """The M7 columns of every (group, combination), in :func:`ci_column_names` order.

    :param matrix: the per-case outcome matrix
    :param spec: ``--ci`` replicates and seed
    :param mc_draws: N of ``driver.integration mc:N,SEED``; None when no draws were used
    """
    intervals = bootstrap_intervals(matrix, spec)
    errors = mc_standard_errors(matrix, mc_draws) if mc_draws is not None else {}
    names = ci_column_names(matrix.curves, mcse=mc_draws is not None)
    out = {}
    for key, cells in intervals.items():
        merged = {**cells, **errors.get(key, {})}
        out[key] = [(name, merged.get(name)) for name in names]
    return out


def with_intervals(rows: Sequence[SummaryRow], records: Sequence[_Row], spec: CiSpec, *,
                   curves: Sequence[RiskCurve] = DEFAULT_CURVES, mc_draws: int | None = None,
                   combination: Callable[[Any], Hashable] = _paper_combination,
                   row_combination: Callable[[SummaryRow], Hashable] | None = None
                   ) -> list[SummaryRow]:
    """Summary rows with the M7 columns appended (``python -m fcw_ros.core --ci``, ``sweep
    --ci``, the report).

    :param rows: the rows of :func:`fcw_ros.core.results.summarize` (or read back)
    :param records: the outcome rows they summarise
    :param spec: replicates and seed
    :param curves: the injury-risk curves of the rows' risk columns
    :param mc_draws: N of ``driver.integration mc:N,SEED`` (adds ``<rate>_mcse``)
    :param combination: key of a record's combination; ``row_combination`` the same key of
        a summary row (default: :func:`record_key` / :func:`row_key`)
    """
    matrix = OutcomeMatrix(records, curves, combination=combination)
    columns = interval_columns(matrix, spec, mc_draws=mc_draws)
    names = ci_column_names(curves, mcse=mc_draws is not None)
    key_of = row_combination or row_key
    out = []
    for row in rows:
        cells = columns.get((row.scenario, key_of(row)))
        out.append(row.with_columns(cells if cells is not None
                                    else [(name, None) for name in names]))
    return out


def normal_width(p: float, n: int) -> float:
    """Width 2 x 1.96 sqrt(p (1 - p) / n) of the normal-approximation 95 % interval of a share
    p of n equally weighted cases (what a bootstrap interval should come close to)."""
    return 2.0 * 1.96 * math.sqrt(p * (1.0 - p) / n)
