# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``report`` executable: figures, tables, report.md and a self-contained report.html
from a sweep's output directory (summary.csv, outcomes.csv, optional run.json).

Every number shown comes from summary.csv (rates, means) or outcomes.csv (scenario mix,
impact-speed distribution); the paper's numbers (SPEC.md section 9) are labelled as the
paper's and shown only beside a combination our grid holds.
"""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from dataclasses import dataclass, field
from datetime import datetime, UTC
import math
from pathlib import Path
import sys
from typing import Any

import fcw_ros
from fcw_ros.core.case import DT
from fcw_ros.core.errors import FormatError
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.outputs import atomic_output, check_output_dir, check_output_file
from fcw_ros.core.results import evaluated, not_evaluated_ids, read_summary_csv, SummaryRow
from fcw_ros.core.road_users import read_road_users_csv, road_users_beside, ROAD_USERS_FILE
from fcw_ros.core.uncertainty import CiSpec, parse_ci
from fcw_ros.io.results import read_outcomes, RUN_FILE, SUMMARY_FILE
from fcw_ros.io.run_files import RunRecord
from fcw_ros.process.exits import add_cli_arguments, EXIT_OK, run_main
from fcw_ros.report import benefit as bf, euro_ncap as encap, figures, style
from fcw_ros.report.document import (
    BulletList,
    Document,
    Heading,
    Image,
    Para,
    Table,
    to_html,
    to_markdown,
)
from fcw_ros.report.tables import (
    check_summary,
    combo_key,
    GROUP_NAMES,
    PAPER_ALL_POINTS,
    PAPER_AVOIDANCE_RANGE,
    PAPER_BEST,
    PAPER_BEST_COMBINATION,
    PAPER_FOV50_DR09,
    PAPER_FOV50_DR09_FOV,
    PAPER_FOV50_DR09_REACTION,
    PAPER_LABEL,
    PAPER_MITIGATION_RANGE,
    PAPER_N_CASES,
    PAPER_SCENARIO_MIX,
    pct,
    scenario_mix,
    SummaryTable,
)

FIGURES_DIR = 'figures'
MD_FILE = 'report.md'
HTML_FILE = 'report.html'


@dataclass
class ReportFiles:
    """What :func:`write_report` wrote."""

    markdown: Path
    html: Path | None
    figures: dict[str, Path] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)


def _combo(entry_or_combo: SummaryRow | Sequence[float]) -> str:
    combo = (entry_or_combo.combination if isinstance(entry_or_combo, SummaryRow)
             else entry_or_combo)
    return (f'FOV {style.fmt_value(combo[0])} / FCW {style.fmt_value(combo[1])} s / '
            f'DR {style.fmt_value(combo[2])} s')


def _mps(value: float | None) -> str:
    return '-' if value is None else f'{value:.2f}'


def _paper_pct(value: float | None) -> str:
    return '-' if value is None else f'{value:.0f}'


def _group_label(group: str) -> str:
    name = GROUP_NAMES.get(group, group)
    return name if group == 'ALL' else f'{group} ({name})'


def parameter_effects(table: SummaryTable, group: str) -> dict[str, float | None]:
    """Mean change of the avoidance rate (points of %) from the lowest to the highest value of
    each parameter, averaged over the combinations of the two others (None if the grid has a
    single value of it)."""
    axes = {'fov': table.fovs, 'trigger': table.triggers, 'reaction': table.reactions}
    effects: dict[str, float | None] = {}
    for position, name in enumerate(axes):
        values = axes[name]
        if len(values) < 2:
            effects[name] = None
            continue
        others = [v for i, v in enumerate(axes.values()) if i != position]
        deltas = []
        for a in others[0]:
            for b in others[1]:
                def at(value: float, a: float = a, b: float = b,
                       position: int = position) -> SummaryRow | None:
                    combo = [a, b]
                    combo.insert(position, value)
                    return table.get(group, combo)
                low, high = at(values[0]), at(values[-1])
                if low is not None and high is not None:
                    deltas.append(100.0 * (high.avoided_rate - low.avoided_rate))
        effects[name] = sum(deltas) / len(deltas) if deltas else None
    return effects


def build_document(table: SummaryTable, outcomes: Sequence[OutcomeRecord] | None,
                   run: RunRecord, figure_paths: dict[str, Path], *,
                   label: str | None, synthetic: bool,
                   euro_ncap: encap.EuroNcapRuns | None = None,
                   benefit: bf.Benefit | None = None,
                   not_evaluated: dict[str, int] | None = None) -> tuple[Document, list[str]]:
    """The report's content (independent of its Markdown or HTML form).

    :param label: the data source label (None if unknown)
    :param synthetic: whether the cases are synthetic (adds a warning box)
    :param euro_ncap: the Euro NCAP runs of outcomes.csv (adds their section); None to
        find them in ``outcomes``
    :param benefit: injury risks and intervals (:func:`fcw_ros.report.benefit.prepare`);
        None for the rates only
    :param not_evaluated: case id -> its rows of outcomes.csv that are ``not_evaluated``
        (stalled; left out of ``outcomes`` and of every number): the data source section
        says so (default: those of ``outcomes``, which are then left out here)
    """
    if outcomes is not None:
        if not_evaluated is None:
            not_evaluated = not_evaluated_ids(outcomes)
        outcomes = evaluated(outcomes)
    if euro_ncap is None and outcomes is not None:
        euro_ncap = encap.euro_ncap_runs(outcomes)
    title = 'FCW effectiveness for car-to-cyclist crashes: sweep report'
    doc = Document(f'{title} (SYNTHETIC data)' if synthetic else title)
    profile = paper_profile(run, benefit)
    # The paper's numbers only beside a run of its profile, and never for the Euro NCAP
    # test geometry (its report shows the protocol's criterion instead).
    report = _Report(table, outcomes, run, figure_paths, label, synthetic, euro_ncap, benefit,
                     profile, compare=profile and euro_ncap is None,
                     not_evaluated=dict(not_evaluated or {}))
    warnings: list[str] = []
    for section in _SECTIONS:
        warnings += section(doc, report)
    return doc, warnings


@dataclass(frozen=True)
class _Report:
    """What the sections of the report read (the arguments of :func:`build_document`)."""

    table: SummaryTable
    outcomes: Sequence[OutcomeRecord] | None
    run: RunRecord
    figure_paths: dict[str, Path]
    label: str | None
    synthetic: bool
    euro_ncap: encap.EuroNcapRuns | None
    benefit: bf.Benefit | None
    profile: bool
    compare: bool
    not_evaluated: dict[str, int] = field(default_factory=dict)


def _models_section(doc: Document, report: _Report) -> list[str]:
    """The run's models when they are not the paper's profile (first screen)."""
    run, benefit, profile = report.run, report.benefit, report.profile
    if not profile:
        doc.add(Heading(1, "Models of this run: not the paper's profile"))
        doc.add(Para('This run changed models or parameters the paper keeps fixed '
                     '(SPEC-models keys). Its rates are therefore NOT comparable with the '
                     "paper's, and no paper number is shown beside them.", 'note'))
        doc.add(BulletList(model_facts(run, benefit)))
        if benefit is not None and benefit.grid_keys:
            doc.add(Para('Figures 5 / 6, the heatmaps and the tables by FOV, trigger and '
                         'reaction show the first value of every --grid axis ('
                         + ', '.join(f'{k} = {v}' for k, v in zip(
                             benefit.grid_keys, benefit.rows[0].grid_values, strict=True))
                         + '); the best combination, the sensitivity figure and the appendix '
                         'cover every value.', 'small'))
    return []


def _source_section(doc: Document, report: _Report) -> list[str]:
    """Data source and the facts of the run."""
    (table, run, label, synthetic, euro_ncap) = (
        report.table, report.run, report.label, report.synthetic, report.euro_ncap)
    all_n = table.n_cases('ALL') if 'ALL' in table.groups else sum(
        table.n_cases(g) for g in table.scenarios)
    warnings: list[str] = []
    doc.add(Heading(1, 'Data source'))
    if label:
        doc.add(Para(f'Data source: {label}.'))
    else:
        doc.add(Para('Data source: not stated (no run.json with a "source" label, and no '
                     '--source given).', 'note'))
        warnings.append('data source unknown')
    if synthetic:
        doc.add(Para('SYNTHETIC DATA: these cases were generated, they are not reconstructed '
                     'real accidents. The rates below describe the generated population and '
                     'are no estimate of real-world FCW effectiveness.', 'note'))
    facts = [f'cases: {all_n}', f'parameter combinations: '
             f'{len({e.combination for e in table.entries})} ({len(table.fovs)} FOV x '
             f'{len(table.triggers)} trigger x {len(table.reactions)} reaction)',
             'FOV values (half-angle, deg): ' + ', '.join(map(style.fmt_value, table.fovs)),
             'FCW trigger TTC (s): ' + ', '.join(map(style.fmt_value, table.triggers)),
             'driver reaction DR (s): ' + ', '.join(map(style.fmt_value, table.reactions))]
    for key, unit in (('sensor.range_m', ' m'), ('brake.decel_mps2', ' m/s^2'),
                      ('sensor.visibility', ''), ('sensor.mount_x', ' m'),
                      ('sensor.mount_y', ' m')):
        if key in run.keys:
            value = run.keys[key]
            text = f'{value:.4g}' if isinstance(value, float) else str(value)
            facts.append(f'{key}: {text}{unit}')
    if euro_ncap is not None:
        facts.append('recognised data set: SYNTHETIC Euro NCAP '
                     f'{encap.scenario_kinds(euro_ncap.tests)} test geometry '
                     f'({euro_ncap.n_euro_ncap} of {euro_ncap.n_cases} cases have its '
                     'SYN-ENCAP-<test>-... ids; see the Euro NCAP section)')
    if run.cases_file:
        facts.append(f'case file: {run.cases_file}')
    if run.n_rejected:
        facts.append(f'cases rejected by validation (not in these results): {run.n_rejected}')
        warnings.append(f'{run.n_rejected} case(s) rejected by the sweep')
    if report.not_evaluated:
        n_rows, n_cases = sum(report.not_evaluated.values()), len(report.not_evaluated)
        doc.add(Para(f'INCOMPLETE RUN: {n_rows} row(s) of outcomes.csv, of {n_cases} case(s), '
                     'are not evaluated (outcome not_evaluated, reason stalled: a stage of '
                     'the stream engine did not answer in time). They are in no number of '
                     'this report; sweep --resume runs those cases again.', 'note'))
        warnings.append(f'{n_rows} not_evaluated (stalled) row(s) left out')
    if run.engine:
        facts.append(f'engine: {run.engine}')
    if run.created:
        facts.append(f'sweep run: {run.created}')
    if run.command:
        facts.append(f'command: {run.command}')
    if run.versions:
        facts.append('versions: ' + ', '.join(f'{k} {v}' for k, v in run.versions.items()))
    facts.append(f'report: fcw_ros {fcw_ros.__version__}, '
                 f'{datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC")}')
    doc.add(BulletList(facts))
    doc.add(Para(f'Numbers marked "paper" are the published results of {PAPER_LABEL}; '
                 'they are shown only beside the same parameter combination of this run. '
                 "The paper's cases are not public, so agreement is not expected unless "
                 'this run used the same cases.', 'small'))
    return warnings


def _glance_section(doc: Document, report: _Report) -> list[str]:
    """The best combination per scenario and the effect of each parameter."""
    table, benefit = report.table, report.benefit
    doc.add(Heading(1, 'At a glance: best combination per scenario'))
    rows = []
    for group in table.groups:
        best = table.best(group)
        if best is None:
            continue
        rows.append([_group_label(group), str(best.n_cases), style.fmt_value(best.fov_deg),
                     style.fmt_value(best.trigger_ttc_s), style.fmt_value(best.reaction_s),
                     pct(best.avoided_rate), pct(best.mitigated_rate),
                     pct(best.no_effect_rate), _mps(best.mean_speed_reduction_mps),
                     bf.ci_text(best, 'avoided_rate'), bf.ci_text(best, 'mitigated_rate'),
                     bf.ci_text(best, 'no_effect_rate'),
                     *([', '.join(f'{k} = {v}' for k, v in zip(best.grid_keys, best.grid_values,
                                                              strict=True))]
                       if best.grid_keys else [])])
    doc.add(Table(['group', 'cases', 'FOV (deg)', 'FCW (s)', 'DR (s)', 'avoided %',
                   'mitigated %', 'no effect %', 'mean speed reduction (m/s)',
                   'avoided % 95 % CI', 'mitigated % 95 % CI', 'no effect % 95 % CI',
                   *(['grid values'] if table.entries and table.entries[0].grid_keys
                     else [])], rows,
                  caption='Combination with the highest avoided rate (ties: higher '
                          'mitigated rate, then first in grid order), as the sweep prints '
                          'it; rates weighted, from summary.csv',
                  left=(0,)))
    if benefit is not None:
        doc.add(Para('; '.join(benefit.notes) + '.', 'small'))
    rows = []
    for group in table.groups:
        effects = parameter_effects(table, group)
        rows.append([_group_label(group)] + [
            '-' if effects[k] is None else f'{effects[k]:+.1f}'
            for k in ('fov', 'trigger', 'reaction')])
    def span(values: Sequence[float], unit: str) -> str:
        return f'{style.fmt_value(values[0])} -> {style.fmt_value(values[-1])} {unit}'
    doc.add(Table(['group', 'FOV ' + span(table.fovs, 'deg'),
                   'FCW trigger ' + span(table.triggers, 's (later -> earlier warning)'),
                   'DR ' + span(table.reactions, 's')],
                  rows,
                  caption='Mean change of the avoidance rate (points of %) from the lowest to '
                          'the highest value of each parameter, the others held fixed',
                  left=(0,)))
    return []


def _mix_section(doc: Document, report: _Report) -> list[str]:
    """The scenario mix beside the paper's."""
    outcomes = report.outcomes
    if outcomes is not None:
        mix = scenario_mix(outcomes)
        doc.add(Heading(1, 'Scenario mix'))
        doc.add(Table(['scenario', 'cases', 'share % (weighted)',
                       f'paper share % (n = {PAPER_N_CASES})'],
                      [[_group_label(s), str(n), pct(share),
                        _paper_pct(PAPER_SCENARIO_MIX.get(s))] for s, (n, share) in mix.items()],
                      left=(0,)))
    return []


def _euro_ncap_part(doc: Document, report: _Report) -> list[str]:
    """The Euro NCAP section, or why it cannot be shown."""
    figure_paths, label, euro_ncap = report.figure_paths, report.label, report.euro_ncap
    warnings: list[str] = []
    if euro_ncap is not None:
        warnings += _euro_ncap_section(doc, euro_ncap, figure_paths)
    elif encap.names_euro_ncap(label):
        doc.add(Heading(1, 'Euro NCAP test geometry'))
        doc.add(Para('The data source names the Euro NCAP set, but no case id of '
                     'outcomes.csv has the form SYN-ENCAP-<test>-<impact %>-<car km/h> '
                     '(or outcomes.csv is missing): the FCW criterion per test cannot be '
                     'shown.', 'note'))
        warnings.append('Euro NCAP source without Euro NCAP case ids')
    return warnings


def _figure5_section(doc: Document, report: _Report) -> list[str]:
    """All cases: mitigation against avoidance (paper Figure 5)."""
    table, figure_paths, compare = report.table, report.figure_paths, report.compare
    doc.add(Heading(1, 'All cases: mitigation against avoidance (paper Figure 5)'))
    _figure(doc, figure_paths, 'scatter_ALL', 'mitigation vs avoidance, all cases',
            'Each point is one parameter combination. Colour: FOV (marker size '
            'shrinks as the FOV widens, so coinciding points show as concentric '
            'rings); marker: FCW trigger TTC; fill: reaction time (darker = '
            'faster). The no-effect rate is 100 % minus avoided minus mitigated '
            "(grey dotted lines). Stars: the paper's published results, joined by "
            "a black dotted line to this run's point of the same combination.")
    rows = []
    for combo, (p_avoided, p_mitigated) in PAPER_ALL_POINTS.items():
        entry = table.get('ALL', combo)
        if entry is None or not compare:
            continue
        rows.append([_combo(combo), pct(entry.avoided_rate), pct(entry.mitigated_rate),
                     _paper_pct(p_avoided), _paper_pct(p_mitigated),
                     bf.ci_text(entry, 'avoided_rate'), bf.ci_text(entry, 'mitigated_rate')])
    if rows:
        doc.add(Table(['combination', 'avoided %', 'mitigated %', 'paper avoided %',
                       'paper mitigated %', 'avoided % 95 % CI', 'mitigated % 95 % CI'], rows,
                      caption='All cases: this run beside the paper at the combinations it '
                              'reports', left=(0,)))
    return []


def _figure(doc: Document, figure_paths: dict[str, Path], key: str, alt: str,
            caption: str = '') -> None:
    """The figure ``key`` with its alternative text and caption, if it was drawn."""
    if key in figure_paths:
        doc.add(Image(figure_paths[key], alt, caption))


def _group_figures(doc: Document, figure_paths: dict[str, Path], kind: str,
                   groups: Sequence[str], alt: str, *, headings: bool = False) -> None:
    """The figure ``KIND_GROUP`` of each group that has one (under its heading)."""
    for group in groups:
        key = f'{kind}_{group}'
        if key in figure_paths:
            if headings:
                doc.add(Heading(2, _group_label(group)))
            doc.add(Image(figure_paths[key], f'{alt}, {group}'))


def _figure6_section(doc: Document, report: _Report) -> list[str]:
    """Per scenario: mitigation against avoidance (paper Figure 6)."""
    table, figure_paths = report.table, report.figure_paths
    doc.add(Heading(1, 'Per scenario: mitigation against avoidance (paper Figure 6)'))
    _group_figures(doc, figure_paths, 'scatter', table.scenarios, 'mitigation vs avoidance',
                   headings=True)
    return []


def _table1_section(doc: Document, report: _Report) -> list[str]:
    """Best combinations (paper Table 1) and the ranges over the grid."""
    table, compare = report.table, report.compare
    doc.add(Heading(1, 'Best combinations (paper Table 1)'))
    scen = [s for s in table.scenarios]
    header = ['', 'rate', *scen]
    rows = []
    best_row = ['this run: best combination', 'FOV / FCW / DR']
    avoided_row = ['this run: best combination', 'avoided %']
    mitigated_row = ['this run: best combination', 'mitigated %']
    for s in scen:
        best = table.best(s)
        best_row.append('-' if best is None else
                        '/'.join(style.fmt_value(v) for v in best.combination))
        avoided_row.append('-' if best is None else pct(best.avoided_rate))
        mitigated_row.append('-' if best is None else pct(best.mitigated_rate))
    rows += [best_row, avoided_row, mitigated_row]
    rows.append(['this run: best combination', 'avoided % 95 % CI']
                + [bf.ci_text(table.best(s), 'avoided_rate') for s in scen])
    rows.append(['this run: best combination', 'mitigated % 95 % CI']
                + [bf.ci_text(table.best(s), 'mitigated_rate') for s in scen])
    paper_combo = _combo(PAPER_BEST_COMBINATION)
    if compare and any(table.get(s, PAPER_BEST_COMBINATION) is not None for s in scen):
        ours = [table.get(s, PAPER_BEST_COMBINATION) for s in scen]
        rows.append([f'this run: {paper_combo}', 'avoided %']
                    + [pct(e.avoided_rate) if e else '-' for e in ours])
        rows.append([f'this run: {paper_combo}', 'mitigated %']
                    + [pct(e.mitigated_rate) if e else '-' for e in ours])
        rows.append([f'paper: {paper_combo}', 'avoided %']
                    + [_paper_pct(PAPER_BEST[s][0]) if s in PAPER_BEST else '-' for s in scen])
        rows.append([f'paper: {paper_combo}', 'mitigated %']
                    + [_paper_pct(PAPER_BEST[s][1]) if s in PAPER_BEST else '-' for s in scen])
    doc.add(Table(header, rows, caption='Best combination per scenario', left=(0, 1)))

    fov50 = [(t, [table.get(s, (PAPER_FOV50_DR09_FOV, t, PAPER_FOV50_DR09_REACTION))
                  for s in scen]) for t in table.triggers]
    if compare and any(e is not None for _, entries in fov50 for e in entries):
        rows = []
        for trigger, entries in fov50:
            rows.append([f'this run: FCW {style.fmt_value(trigger)} s', 'avoided %']
                        + [pct(e.avoided_rate) if e else '-' for e in entries])
            rows.append([f'this run: FCW {style.fmt_value(trigger)} s', 'mitigated %']
                        + [pct(e.mitigated_rate) if e else '-' for e in entries])
            rows.append([f'this run: FCW {style.fmt_value(trigger)} s', 'avoided % 95 % CI']
                        + [bf.ci_text(e, 'avoided_rate') for e in entries])
        lowest = []
        for i in range(len(scen)):
            values = [row.avoided_rate for _, entries in fov50 if (row := entries[i]) is not None]
            lowest.append(pct(min(values)) if values else '-')
        rows.append(['this run: lowest over FCW triggers', 'avoided %', *lowest])
        rows.append(['paper: all FCW triggers', 'avoided %']
                    + [_paper_pct(PAPER_FOV50_DR09[s][0]) if s in PAPER_FOV50_DR09 else '-'
                       for s in scen])
        rows.append(['paper: all FCW triggers', 'mitigated %']
                    + [_paper_pct(PAPER_FOV50_DR09[s][1]) if s in PAPER_FOV50_DR09 else '-'
                       for s in scen])
        doc.add(Table(header, rows,
                      caption=f'FOV {style.fmt_value(PAPER_FOV50_DR09_FOV)} deg, DR '
                              f'{style.fmt_value(PAPER_FOV50_DR09_REACTION)} s, every FCW '
                              'trigger (the paper gives one value for all triggers)',
                      left=(0, 1)))

    rows = []
    for s in (scen if compare else []):
        avoid = table.rate_range(s, 'avoided_rate')
        mitig = table.rate_range(s, 'mitigated_rate')
        p_avoid = PAPER_AVOIDANCE_RANGE.get(s)
        p_mitig = PAPER_MITIGATION_RANGE.get(s)
        rows.append([_group_label(s),
                     f'{pct(avoid[0])} - {pct(avoid[1])}' if avoid else '-',
                     f'{p_avoid[0]:.0f} - {p_avoid[1]:.0f}' if p_avoid else '-',
                     f'{pct(mitig[0])} - {pct(mitig[1])}' if mitig else '-',
                     f'{p_mitig[0]:.0f} - {p_mitig[1]:.0f}' if p_mitig else '-'])
    if rows:
        doc.add(Table(['scenario', 'avoided % (min - max)', 'paper avoided %',
                       'mitigated % (min - max)', 'paper mitigated %'], rows,
                      caption="Ranges over the whole grid (the paper's over its 36 "
                              'combinations)', left=(0,)))
    return []


def _heatmap_section(doc: Document, report: _Report) -> list[str]:
    """Avoidance over FOV and FCW trigger, per reaction time."""
    table, figure_paths = report.table, report.figure_paths
    doc.add(Heading(1, 'Avoidance over FOV and FCW trigger, per reaction time'))
    _group_figures(doc, figure_paths, 'heatmap', table.groups, 'avoidance heatmap')
    return []


def _speed_section(doc: Document, report: _Report) -> list[str]:
    """Impact-speed reduction of mitigated cases; the injury-risk sections."""
    table, outcomes, run, benefit = report.table, report.outcomes, report.run, report.benefit
    figure_paths, synthetic = report.figure_paths, report.synthetic
    warnings: list[str] = []
    doc.add(Heading(1, 'Impact-speed reduction of mitigated cases'))
    if outcomes is None:
        doc.add(Para('outcomes.csv not found: no distribution of impact speeds.', 'note'))
        warnings.append('outcomes.csv missing')
    else:
        _figure(doc, figure_paths, 'speed_reduction', 'impact-speed reduction')
        stats = figures.speed_reduction_stats(
            outcomes, vru_types=benefit.vru_types if benefit is not None else None)
        doc.add(Table(['scenario', 'mitigated simulations', 'mean (m/s)', 'median (m/s)',
                       'quartiles (m/s)', 'mean (km/h)'],
                      [[_group_label(g), str(int(s['n'])), f'{s["mean"]:.2f}',
                        f'{s["median"]:.2f}', f'{s["q1"]:.2f} - {s["q3"]:.2f}',
                        f'{s["mean"] * figures.MPS_TO_KMH:.1f}'] for g, s in stats.items()],
                      caption='Mitigated simulations of every combination pooled (weighted)',
                      left=(0,)))

    if benefit is not None:
        warnings += _benefit_sections(doc, table, outcomes, benefit, figure_paths)
    _national_section(doc, table, run, synthetic=synthetic)
    return warnings


def _appendix_section(doc: Document, report: _Report) -> list[str]:
    """Appendix: every combination (summary.csv)."""
    table, benefit = report.table, report.benefit
    doc.add(Heading(1, 'Appendix: every combination (summary.csv)'))
    risks = list(benefit.curves) if benefit is not None else []
    for group in table.groups:
        rows = [[style.fmt_value(e.fov_deg), style.fmt_value(e.trigger_ttc_s),
                 style.fmt_value(e.reaction_s), *e.grid_values, str(e.n_cases),
                 pct(e.avoided_rate),
                 pct(e.mitigated_rate), pct(e.no_effect_rate),
                 _mps(e.mean_speed_reduction_mps), bf.ci_text(e, 'avoided_rate'),
                 bf.ci_text(e, 'mitigated_rate'), bf.ci_text(e, 'no_effect_rate')]
                + [cell for c in risks for cell in (
                    pct(e.value(f'risk_{c.name}_original')), pct(e.value(f'risk_{c.name}')),
                    bf.ci_text(e, f'risk_{c.name}'))]
                for e in table.of_group(group)]
        keys = list(table.entries[0].grid_keys) if table.entries else []
        doc.add(Table(['FOV (deg)', 'FCW (s)', 'DR (s)', *keys, 'cases', 'avoided %',
                       'mitigated %', 'no effect %', 'mean speed reduction (m/s)',
                       'avoided % 95 % CI',
                       'mitigated % 95 % CI', 'no effect % 95 % CI']
                      + [h for c in risks for h in (
                          f'{c.label} risk % original', f'{c.label} risk % with FCW',
                          f'{c.label} risk % 95 % CI')],
                      rows, caption=f'{_group_label(group)}', left=()))
    return []


def _check_section(doc: Document, report: _Report) -> list[str]:
    """summary.csv checked against outcomes.csv."""
    table, outcomes, benefit = report.table, report.outcomes, report.benefit
    warnings: list[str] = []
    doc.add(Heading(1, 'Consistency check'))
    if outcomes is None:
        doc.add(Para('summary.csv could not be checked: outcomes.csv is missing.'))
    else:
        check = check_summary(table, outcomes,
                              vru_types=benefit.vru_types if benefit is not None else None)
        if check.ok:
            doc.add(Para(f'summary.csv agrees with the rates recomputed from outcomes.csv '
                         f'({check.n_compared} rates compared).'))
        else:
            doc.add(Para(f'summary.csv DISAGREES with outcomes.csv in '
                         f'{len(check.mismatches)} place(s); first: '
                         f'{check.mismatches[0] if check.mismatches else "nothing compared"}',
                         'note'))
            warnings.append('summary.csv disagrees with outcomes.csv')
        if check.unchecked:
            doc.add(Para(f'Not checked: the groups {", ".join(check.unchecked)} (no '
                         f'{ROAD_USERS_FILE} beside summary.csv to give the road user of '
                         'each case); their impact-speed distribution is not drawn either.',
                         'note'))
            warnings.append(f'{ROAD_USERS_FILE} missing: road-user groups not checked')
    return warnings


#: The sections of the report, in order: each adds its part to the document and returns
#: its warnings.
_SECTIONS = (_models_section, _source_section, _glance_section, _mix_section, _euro_ncap_part,
             _figure5_section, _figure6_section, _table1_section, _heatmap_section,
             _speed_section, _appendix_section, _check_section)


def _changed_models(run: RunRecord) -> tuple[dict[str, object], dict[str, object]]:
    """(keys set to a non-paper value, grid axes) of run.json ``models``: the sweep writes
    ``{keys, grid, changed}``; a plain key -> value mapping is read as all changed."""
    models = dict(run.models)
    if 'changed' in models or 'keys' in models:
        changed = models.get('changed') or {}
        grid = models.get('grid') or {}
        return (dict(changed) if isinstance(changed, dict) else {},
                dict(grid) if isinstance(grid, dict) else {})
    return models, {}


def paper_profile(run: RunRecord, benefit: bf.Benefit | None) -> bool:
    """Whether the run used the paper's models (no SPEC-models key changed from its
    default and no ``--grid`` axis in run.json ``models``, no ``--grid`` key column in
    summary.csv): only then is it compared with the paper, at the combinations the paper
    reports."""
    changed, grid = _changed_models(run)
    return not changed and not grid and not (benefit is not None and benefit.grid_keys)


def model_facts(run: RunRecord, benefit: bf.Benefit | None) -> list[str]:
    """The models and values of a non-paper run, for the first screen."""
    changed, grid = _changed_models(run)
    facts = [f'{key} = {value}' for key, value in changed.items()]
    keys = list(benefit.grid_keys) if benefit is not None else []
    for key in keys:
        assert benefit is not None
        values = sorted({dict(zip(r.grid_keys, r.grid_values, strict=True)).get(key, '')
                         for r in benefit.rows})
        facts.append(f'{key} (grid axis): ' + ', '.join(values))
    for key, axis in grid.items():
        if key not in keys:
            shown = ', '.join(map(str, axis)) if isinstance(axis, list) else str(axis)
            facts.append(f'{key} (grid axis): {shown}')
    return facts or ['(not recorded in run.json)']


def _benefit_sections(doc: Document, table: SummaryTable,
                      outcomes: Sequence[OutcomeRecord] | None, benefit: bf.Benefit,
                      figure_paths: dict[str, Path]) -> list[str]:
    """Injury risk, expected injuries avoided, impact-speed distributions, risk reduction
    over FOV and trigger, sensitivity of the avoidance rate."""
    warnings: list[str] = []
    doc.add(Heading(1, 'Injury risk and expected injuries avoided'))
    if not benefit.curves:
        doc.add(Para('No injury risk: summary.csv has no risk columns and outcomes.csv is '
                     'missing.', 'note'))
        warnings.append('no injury risk')
    else:
        doc.add(Para('Risk of a cyclist injury of at least the given severity as a logistic '
                     'function of the impact speed v (km/h): risk = 1 / (1 + exp(-(b0 + b1 v)))'
                     '; an avoided crash has risk 0. Expected risk of a group = sum of weight x '
                     'probability x risk / sum of weight x probability (summary.csv columns '
                     'risk_<s> and risk_<s>_original). Expected injuries avoided per 100 '
                     'crashes = 100 x (original risk - risk with FCW). The curves below are '
                     'approximations fitted to published anchor points (docs/report.md, '
                     '"Injury risk"); they are not a validated injury model.'))
        doc.add(Table(['severity', 'b0', 'b1 (per km/h)', '10 % at (km/h)', '50 % at (km/h)',
                       'source'],
                      [[c.label, f'{c.b0:.4f}', f'{c.b1:.5f}',
                        '-' if math.isnan(c.b1) else f'{c.speed_at(0.1):.1f}',
                        '-' if math.isnan(c.b1) else f'{c.speed_at(0.5):.1f}', c.source]
                       for c in benefit.curves],
                      caption='Injury-risk curves used (also in run.json, injury_risk)',
                      left=(0, 5)))
        _figure(doc, figure_paths, 'injuries_avoided', 'expected injuries avoided',
                'Expected injuries avoided per 100 crashes of each group, per '
                'severity, at the best and worst combination of all cases (and the '
                "paper's reference FOV 50 / FCW 2.0 s / DR 0.9 s when run); "
                'whiskers: 95 % bootstrap interval of the reduction.')
        rows = []
        for group, selection, combo, severity, value, low, high in bf.injuries_rows(
                table, benefit):
            curve = benefit.curve(severity)
            entry = table.get(group, combo)
            weight = benefit.weight.get(group)
            rows.append([_group_label(group), f'{selection}: {_combo(combo)}',
                         curve.label if curve else severity,
                         pct(entry.value(f'risk_{severity}_original') if entry else None),
                         pct(entry.value(f'risk_{severity}') if entry else None),
                         f'{value:.1f}',
                         '-' if low is None or high is None else f'{low:.1f} - {high:.1f}',
                         '-' if weight is None else f'{weight * value / 100.0:.1f}'])
        doc.add(Table(['group', 'combination', 'severity', 'original risk %',
                       'risk with FCW %', 'avoided per 100 crashes', '95 % CI',
                       'expected injuries avoided in these cases (weighted)'], rows,
                      caption='Expected injuries avoided per scenario and selected '
                              'combination (every combination: appendix)', left=(0, 1, 2)))
    doc.add(Heading(1, 'Impact-speed distribution: original against selected combinations'))
    if outcomes is None:
        doc.add(Para('outcomes.csv not found: no impact-speed distribution.', 'note'))
    else:
        _figure(doc, figure_paths, 'impact_speed_cdf', 'impact-speed distribution',
                'Weighted cumulative share of the crashes at or below each impact speed: the '
                'reconstructed crashes (black) and the crashes with the FCW at each selected '
                'combination; an avoided crash counts at 0 km/h, so the curve starts at the '
                'avoidance rate.')
    if benefit.curves and 'risk_reduction' in figure_paths:
        curve = benefit.main_curve
        doc.add(Heading(1, f'{curve.label if curve else "Injury"} risk reduction over FOV and '
                           'FCW trigger'))
        doc.add(Image(figure_paths['risk_reduction'], 'injury risk reduction over FOV and '
                      'trigger', 'Relative reduction of the expected risk (1 - risk with FCW '
                      '/ original risk) of all cases, one line per FOV, one panel per '
                      'reaction time; whiskers: 95 % bootstrap interval.'))
    doc.add(Heading(1, 'Sensitivity of the avoidance rate to each grid axis'))
    bars = bf.tornado_bars(table, benefit)
    _figure(doc, figure_paths, 'tornado', 'sensitivity of the avoidance rate',
            'Each bar spans the avoidance rate of all cases as one axis of the '
            "run's grid runs over its values, every other axis at the best "
            'combination (dotted line); the values at the ends are those of the '
            'axis. Widest bar first: the axis that matters most.')
    doc.add(Table(['axis', 'lowest avoided %', 'at', 'highest avoided %', 'at', 'span'],
                  [[bf._axis_label(a), f'{lo:.1f}', bf._fmt(at_lo), f'{hi:.1f}', bf._fmt(at_hi),
                    f'{hi - lo:.1f}'] for a, lo, hi, at_lo, at_hi in bars],
                  caption='Sensitivity of the avoidance rate (all cases)', left=(0,)))
    return warnings


def _national_section(doc: Document, table: SummaryTable, run: RunRecord, *,
                      synthetic: bool) -> None:
    """Casualties avoided per year (SPEC-models-2 M12, ``sweep --extrapolate``): the
    national counts of run.json ``extrapolation`` x the relative risk reduction, at the
    selected combinations, with the file's source and the caveat."""
    info = run.extrapolation
    rows = table.entries
    columns = [c for c in (rows[0].extra_columns if rows else ())
               if c.startswith('avoided_per_year_') and not c.endswith(('_lo', '_hi'))]
    if not info or not columns:
        return
    doc.add(Heading(1, 'National benefit: casualties avoided per year'))
    caveat = str(info.get('caveat', ''))
    doc.add(Para(f'National counts: {info.get("source", "?")} ({info.get("year", "?")}; file '
                 f'{info.get("file", "?")}). ' + (f'{info["notes"]}. ' if info.get('notes')
                                                   else '') +
                 f'Avoided per year = count x (1 - risk with FCW / original risk) of the group; '
                 f'ALL sums the scenarios when the file counts each of them. Caveat: {caveat}.'
                 + (' The cases here are SYNTHETIC: these figures illustrate the method, they '
                    'are not an estimate for any country.' if synthetic else ''), 'note'))
    counts = info.get('casualties', {})
    out: list[list[str]] = []
    for group in table.groups:
        for selection, combo in bf.selected_combinations(table):
            for entry in [e for e in table.entries if e.scenario == group
                          and combo_key(e.combination) == combo_key(combo)]:
                _national_rows(out, entry, group, selection, columns, counts)
    doc.add(Table(['group', 'combination', 'severity', 'national count per year',
                   'avoided per year', '95 % CI'], out,
                  caption='Casualties avoided per year (summary.csv avoided_per_year_<s>; '
                          'every combination: summary.csv)', left=(0, 1, 2)))


def _national_rows(out: list[list[str]], entry: SummaryRow, group: str, selection: str,
                   columns: Sequence[str], counts: Any) -> None:
    """The national-benefit rows of one summary row (one per counted severity)."""
    label = _combo(entry)
    if math.isnan(entry.reaction_s):   # a distribution or the looming driver: its model
        label = label.replace(' / DR nan s', '' if entry.reaction_model in entry.grid_values
                              else f' / {entry.reaction_model}')
    if entry.grid_values:
        label += ' (' + ', '.join(f'{k} {v}' for k, v in zip(entry.grid_keys, entry.grid_values,
                                                             strict=True)) + ')'
    for column in columns:
        value = entry.value(column)
        if value is None:
            continue
        severity = column[len('avoided_per_year_'):]
        low, high = entry.value(f'{column}_lo'), entry.value(f'{column}_hi')
        given = counts.get(group, {}).get(severity) if isinstance(counts, dict) else None
        out.append([_group_label(group), f'{selection}: {label}', severity,
                    '-' if given is None else f'{given:g}', f'{value:.1f}',
                    '-' if low is None or high is None else f'{low:.1f} - {high:.1f}'])


def _fcw_range_note(tests: list[str]) -> str:
    fcw = [t for t in tests if t.endswith('-FCW')]
    if not fcw:
        return ' The criterion is applied to every test here to compare the sensor geometries.'
    return (f" The runs of the protocols' FCW speed ranges are {', '.join(fcw)}; the "
            'criterion is applied to every test here to compare the sensor geometries.')


def _euro_ncap_section(doc: Document, runs: encap.EuroNcapRuns,
                       figure_paths: dict[str, Path]) -> list[str]:
    """The FCW criterion and the outcome rates per Euro NCAP test; returns warnings."""
    warnings: list[str] = []
    criterion = style.fmt_value(runs.criterion_ttc_s)
    trigger = style.fmt_value(runs.trigger_ttc_s)
    doc.add(Heading(1, f'Euro NCAP test geometry: FCW criterion (warning at TTC >= '
                       f'{criterion} s) and outcomes per test'))
    doc.add(Para('SYNTHETIC TEST GEOMETRY, NOT A EURO NCAP RATING: these runs were generated '
                 f'after the {encap.scenario_kinds(runs.tests)} scenarios of '
                 f'{encap.protocols(runs.tests)} (speeds, impact positions, obstruction, '
                 'targets). They are not Euro NCAP test '
                 'results and give no Euro NCAP score: sensor, warning and driver are the '
                 'models of this tool with the parameters of this run, not a tested '
                 'vehicle.', 'note'))
    others = runs.n_cases - runs.n_euro_ncap
    doc.add(Para(f'{runs.n_euro_ncap} of the {runs.n_cases} cases of outcomes.csv are Euro '
                 'NCAP runs, recognised by their case ids (SYN-ENCAP-<test>-...-<impact '
                 '%>-<car km/h>, as written by generate --population euro_ncap, '
                 'euro_ncap_pedestrian or euro_ncap_ptw)'
                 + (f'; the other {others} cases are left out of this section.' if others
                    else '.')))
    if runs.trigger_below_criterion:
        chosen = (f'no FCW trigger of this run is at or above {criterion} s, so no warning '
                  f'can come at TTC >= {criterion} s; rows of the largest trigger, {trigger} s')
        warnings.append(f'no FCW trigger >= {criterion} s: the Euro NCAP criterion cannot be met')
    elif len(runs.triggers) > 1 or runs.trigger_ttc_s != runs.criterion_ttc_s:
        chosen = (f'rows of FCW trigger {trigger} s, the smallest trigger of this run at or '
                  f'above {criterion} s (triggers of the run: '
                  + ', '.join(style.fmt_value(t) for t in runs.triggers) + ' s)')
    else:
        chosen = f'rows of FCW trigger {trigger} s'
    doc.add(Para(f"The protocol's FCW criterion is a warning at a time to collision (TTC) of "
                 f'{criterion} s or more. A run meets it when its warning_time_s in '
                 f'outcomes.csv is at most -{criterion} s (within dt/2 = {0.5 * DT:g} s; a run '
                 f'without warning does not meet it). Used: {chosen}. The warning does not '
                 'depend on the reaction time, so each run counts once per FOV; shares are of '
                 'runs (unweighted).' + _fcw_range_note(runs.tests)))
    _figure(doc, figure_paths, 'fcw_criterion', 'Euro NCAP FCW criterion per test',
            f'Share of runs warned at TTC >= {criterion} s, per test (number of '
            'runs below its name) and sensor FOV (colours of the scatter plots).')
    doc.add(Table(['test', 'what it is', 'runs']
                  + [f'FOV {style.fmt_value(f)} deg: met / runs (%)' for f in runs.fovs],
                  encap.criterion_rows(runs),
                  caption=f'Runs warned at TTC >= {criterion} s (FCW trigger {trigger} s)',
                  left=(0, 1)))
    doc.add(Table(['test', 'FOV (deg)']
                  + [f'DR {style.fmt_value(r)} s' for r in runs.reactions],
                  encap.outcome_rows(runs),
                  caption=f'Outcome per test at FCW trigger {trigger} s: avoided / mitigated / '
                          'no effect, % of runs',
                  left=(0,)))
    if runs.inconsistent:
        first = runs.inconsistent[0]
        doc.add(Para(f'outcomes.csv gives different warning times for one run and FOV at '
                     f'different reaction times in {len(runs.inconsistent)} place(s) (first: '
                     f'{first[0]}, FOV {style.fmt_value(first[1])}); the first row was counted.',
                     'note'))
        warnings.append('Euro NCAP warning times differ between reaction times')
    return warnings


def data_source(run: RunRecord, source: str | None = None) -> tuple[str | None, bool]:
    """The data source label (``source`` overrides run.json) and whether it is synthetic
    (run.json ``synthetic``, or 'synthetic' in either label)."""
    label = source or run.source
    synthetic = run.is_synthetic or 'synthetic' in (source or '').lower()
    return label, synthetic


def write_figures(table: SummaryTable, outcomes: Sequence[OutcomeRecord] | None,
                  figures_dir: Path, *, dpi: int = style.REPORT_DPI,
                  source: str | None = None,
                  euro_ncap: encap.EuroNcapRuns | None = None,
                  benefit: bf.Benefit | None = None, synthetic: bool = False,
                  show_paper: bool = True) -> dict[str, Path]:
    """Write every figure of the report; returns name -> path (names ``scatter_<group>``,
    ``heatmap_<group>``, ``speed_reduction``, ``fcw_criterion`` when ``euro_ncap``
    is given, and with ``benefit`` ``injuries_avoided``, ``impact_speed_cdf``,
    ``risk_reduction``, ``tornado``)."""
    out: dict[str, Path] = {}
    if euro_ncap is not None:
        out['fcw_criterion'] = figures.criterion_figure(
            euro_ncap, figures_dir / 'fcw_criterion_euro_ncap.png', dpi=dpi, source=source)
    for group in table.groups:
        out[f'scatter_{group}'] = figures.scatter_figure(
            table, group, figures_dir / f'scatter_{group}.png', dpi=dpi, source=source,
            show_paper=show_paper)
    for group in table.groups:
        out[f'heatmap_{group}'] = figures.heatmap_figure(
            table, group, figures_dir / f'heatmap_avoidance_{group}.png', dpi=dpi,
            source=source)
    if outcomes is not None:
        out['speed_reduction'] = figures.speed_reduction_figure(
            outcomes, figures_dir / 'speed_reduction_mitigated.png', dpi=dpi, source=source,
            vru_types=benefit.vru_types if benefit is not None else None)
    if benefit is not None:
        kw: dict[str, Any] = {'dpi': dpi, 'source': source, 'synthetic': synthetic}
        if benefit.curves:
            out['injuries_avoided'] = bf.save(bf.draw_injuries(table, benefit, **kw),
                                              figures_dir / 'injuries_avoided.png', dpi)
            if 'ALL' in table.groups:
                out['risk_reduction'] = bf.save(bf.draw_risk_reduction(table, benefit, **kw),
                                                figures_dir / 'risk_reduction.png', dpi)
        if outcomes is not None:
            out['impact_speed_cdf'] = bf.save(bf.draw_cdf(table, outcomes, **kw,
                                                          vru_types=benefit.vru_types),
                                              figures_dir / 'impact_speed_cdf.png', dpi)
        if 'ALL' in table.groups:
            out['tornado'] = bf.save(bf.draw_tornado(table, benefit, **kw),
                                     figures_dir / 'tornado_avoidance.png', dpi)
    return out


def write_report(out_dir: Path | str, *, source: str | None = None,
                 dpi: int = style.REPORT_DPI, html: bool = True,
                 density: int = style.PIXEL_DENSITY,
                 ci: CiSpec | None = bf.REPORT_CI) -> ReportFiles:
    """Write figures, report.md and report.html into a sweep's output directory.

    :param out_dir: directory holding summary.csv (required), outcomes.csv, run.json and
        road_users.csv (optional); figures go to ``out_dir/figures``
    :param source: data source label; overrides ``source`` of run.json
    :param dpi: figure layout resolution: a figure is laid out for ``dpi`` and written at
        ``dpi * density`` pixels per inch; the HTML page shows it at 1/``density`` of its
        pixel size (sharp on high-DPI screens)
    :param html: also write the self-contained report.html
    :param density: pixel density of the figures (2: twice the pixels of the layout)
    :param ci: the bootstrap of the intervals when summary.csv has none (None: no intervals)
    :raises FormatError: when summary.csv is missing or unreadable
    """
    out_dir = Path(out_dir)
    for path in (out_dir / MD_FILE, out_dir / HTML_FILE):
        check_output_file(path)
    check_output_dir(out_dir / FIGURES_DIR)
    summary_path = out_dir / SUMMARY_FILE
    if not summary_path.exists():
        raise FormatError(str(summary_path), 'not found (run the sweep first)')
    rows = read_summary_csv(summary_path)
    if not rows:
        raise FormatError(str(summary_path), 'has no rows')
    outcomes = read_outcomes(out_dir)      # outcomes.csv or outcomes.parquet/
    not_evaluated = not_evaluated_ids(outcomes) if outcomes is not None else {}
    if outcomes is not None:               # a stalled row is no outcome: in no figure
        outcomes = list(evaluated(outcomes))
    run = RunRecord.read(out_dir / RUN_FILE)
    road_users = road_users_beside(summary_path)
    vru_types = read_road_users_csv(road_users) if road_users.exists() else None
    benefit = bf.prepare(rows, outcomes, curves=bf.curves_of_run(run.injury_risk), ci=ci,
                         vru_types=vru_types)
    table = SummaryTable(benefit.rows)
    label, synthetic = data_source(run, source)
    footer = label
    if synthetic:
        footer = 'synthetic data' if label is None else (
            label if 'synthetic' in label.lower() else f'{label} (synthetic)')
    runs = encap.euro_ncap_runs(outcomes) if outcomes is not None else None
    if runs is not None and not encap.names_euro_ncap(footer):
        footer = f'{footer or "cases"}: synthetic Euro NCAP test geometry'
    figure_paths = write_figures(table, outcomes, out_dir / FIGURES_DIR, dpi=dpi * density,
                                 source=footer, euro_ncap=runs, benefit=benefit,
                                 synthetic=synthetic,
                                 show_paper=paper_profile(run, benefit) and runs is None)
    doc, warnings = build_document(table, outcomes, run, figure_paths, label=label,
                                   synthetic=synthetic, euro_ncap=runs, benefit=benefit,
                                   not_evaluated=not_evaluated)
    _display_size(doc, density, synthetic)
    md_path = out_dir / MD_FILE
    with atomic_output(md_path) as handle:
        handle.write(to_markdown(doc, out_dir))
    html_path = out_dir / HTML_FILE
    if html:
        with atomic_output(html_path) as handle:
            handle.write(to_html(doc))
    elif html_path.exists():   # it would describe an earlier state of the directory
        html_path.unlink()
        warnings.append(f'removed the earlier {html_path} (--no-html: it would not match '
                        f'{MD_FILE})')
    return ReportFiles(md_path, html_path if html else None, figure_paths, warnings)


def _display_size(doc: Document, density: int, synthetic: bool) -> None:
    """Show every figure at 1/``density`` of its pixel width (CSS pixels), and name the
    data synthetic in each figure's alt text when it is."""
    from PIL import Image as PilImage  # noqa: PLC0415  (Pillow comes with matplotlib)

    for index, block in enumerate(doc.blocks):
        if isinstance(block, Image):
            with PilImage.open(block.path) as picture:
                width = picture.size[0]
            alt = block.alt if not synthetic or 'synthetic' in block.alt else (
                f'{block.alt} (synthetic data)')
            doc.blocks[index] = Image(block.path, alt, block.caption,
                                      width_px=max(1, round(width / density)))


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``report`` executable; returns the exit status (see ``--help``)."""
    return run_main('report', _main, argv)


def _main(argv: Sequence[str]) -> int:
    parser = argparse.ArgumentParser(
        prog='report', description='Figures, tables, report.md and a self-contained '
                                   'report.html from a sweep output directory.')
    parser.add_argument('directory', type=Path,
                        help='sweep output directory (summary.csv, outcomes.csv, run.json)')
    parser.add_argument('--source', help='data source label (overrides run.json "source")')
    parser.add_argument('--dpi', type=int, default=style.REPORT_DPI,
                        help=f'figure layout resolution, 30 to 600 (default {style.REPORT_DPI}); '
                             'the PNGs have DPI x --density pixels per inch')
    parser.add_argument('--no-html', action='store_true',
                        help='write report.md only (an earlier report.html is removed)')
    parser.add_argument('--ci', metavar='B,SEED', default=None,
                        help='bootstrap of the 95 %% intervals when summary.csv has none: B '
                             'replicates over cases (resampled within each scenario), seed '
                             f'SEED (default {bf.REPORT_CI.replicates},{bf.REPORT_CI.seed})')
    parser.add_argument('--no-ci', action='store_true',
                        help='no intervals unless summary.csv has them')
    parser.add_argument('--density', type=int, default=style.PIXEL_DENSITY,
                        help='figure pixel density: pixels per CSS pixel of the HTML page '
                             f'(default {style.PIXEL_DENSITY})')
    add_cli_arguments(parser)
    args = parser.parse_args(argv)
    if args.dpi < 30 or args.dpi > 600:
        parser.error('--dpi must be between 30 and 600')
    if not 1 <= args.density <= 4:
        parser.error('--density must be between 1 and 4')
    try:
        ci = None if args.no_ci else (bf.REPORT_CI if args.ci is None else parse_ci(args.ci))
    except ValueError as exc:
        parser.error(str(exc))
    files = write_report(args.directory, source=args.source, dpi=args.dpi,
                         html=not args.no_html, density=args.density, ci=ci)
    for warning in files.warnings:
        print(f'report: warning: {warning}', file=sys.stderr)
    print(f'report: wrote {files.markdown}' + (f' and {files.html}' if files.html else '')
          + f' ({len(files.figures)} figures in {args.directory / FIGURES_DIR})')
    return EXIT_OK


if __name__ == '__main__':
    sys.exit(main())
