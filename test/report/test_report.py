# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The report: its numbers equal summary.csv, its figures are written at their size and
carry the plot colours, the HTML page is self-contained."""

from __future__ import annotations

import csv
import json
from pathlib import Path
import re

import numpy as np
from PIL import Image
import pytest

from fcw_ros.core.errors import FormatError
from fcw_ros.core.results import best_combinations, read_summary_csv, SummaryRow
from fcw_ros.io.run_files import RunRecord
from fcw_ros.report import figures, style
from fcw_ros.report.report import main, write_report
from fcw_ros.report.tables import SummaryTable

DPI = 50  # small figures keep the tests fast


def _raw_summary(path: Path) -> list[dict[str, str]]:
    with open(path, newline='', encoding='utf-8') as stream:
        return list(csv.DictReader(stream))


def _percent(text: str) -> str:
    return f'{100.0 * float(text):.1f}'


def _md_tables(md: str) -> dict[str, list[list[str]]]:
    """Tables of report.md keyed by the bold caption line above them."""
    tables: dict[str, list[list[str]]] = {}
    lines = md.splitlines()
    for i, line in enumerate(lines):
        match = re.fullmatch(r'\*\*(.+)\*\*', line)
        if not match or i + 2 >= len(lines) or not lines[i + 2].startswith('| '):
            continue
        rows = []
        for row in lines[i + 4:]:  # after the header and the alignment row
            if not row.startswith('|'):
                break
            rows.append([c.strip() for c in row.strip('|').split(' | ')])
        tables[match.group(1)] = rows
    return tables


def _pixels(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert('RGB'), dtype=np.int16)


def _has_colour(pixels: np.ndarray, colour: str, *, tol: int = 6, min_count: int = 5) -> bool:
    target = np.array(style.hex_to_rgb(colour), dtype=np.int16)
    close = np.all(np.abs(pixels - target) <= tol, axis=-1)
    return int(close.sum()) >= min_count


@pytest.fixture(scope='module')
def report(full_sweep_dir: Path) -> Path:
    """A full report, written once for the read-only tests of this module."""
    write_report(full_sweep_dir, dpi=DPI)
    return full_sweep_dir


def test_appendix_numbers_equal_summary_csv(report: Path) -> None:
    md = (report / 'report.md').read_text(encoding='utf-8')
    tables = _md_tables(md)
    raw = _raw_summary(report / 'summary.csv')
    names = {'ALL': 'all cases', 'CN': 'CN (crossing nearside)', 'CF': 'CF (crossing farside)',
             'L': 'L (longitudinal)', 'TL': 'TL (turning left)', 'TR': 'TR (turning right)'}
    checked = 0
    for group, caption in names.items():
        shown = {(float(r[0]), float(r[1]), float(r[2])): r for r in tables[caption]}
        rows = [r for r in raw if r['scenario'] == group]
        assert len(shown) == len(rows) == 36
        for row in rows:
            cells = shown[(float(row['fov_deg']), float(row['trigger_ttc_s']),
                           float(row['reaction_s']))]
            assert cells[3] == row['n_cases']
            assert cells[4:7] == [_percent(row['avoided_rate']), _percent(row['mitigated_rate']),
                                  _percent(row['no_effect_rate'])]
            mean = row['mean_speed_reduction_mps']
            assert cells[7] == ('-' if mean == '' else f'{float(mean):.2f}')
            checked += 1
    assert checked == 6 * 36


def _combination(row: dict[str, str]) -> tuple[float, float, float]:
    return (float(row['fov_deg']), float(row['trigger_ttc_s']), float(row['reaction_s']))


def _expected_best(rows: list[dict[str, str]]) -> dict[str, str]:
    """The documented rule on raw summary.csv rows: the highest avoided rate; among those the
    highest mitigated rate; among those the first row of the file (grid order)."""
    top = max(float(r['avoided_rate']) for r in rows)
    tied = [r for r in rows if float(r['avoided_rate']) == top]
    top_mitigated = max(float(r['mitigated_rate']) for r in tied)
    return next(r for r in tied if float(r['mitigated_rate']) == top_mitigated)


def test_best_combination_is_the_highest_avoided_rate(report: Path) -> None:
    md = (report / 'report.md').read_text(encoding='utf-8')
    best = next(rows for caption, rows in _md_tables(md).items()
                if caption.startswith('Combination with the highest avoided rate'))
    raw = _raw_summary(report / 'summary.csv')
    by_label = {row[0].split(' ')[0]: row for row in best}
    by_label['ALL'] = by_label.pop('all')
    assert set(by_label) == {'ALL', 'CN', 'CF', 'L', 'TL', 'TR'}
    n_ties = 0
    sweep_best = best_combinations(read_summary_csv(report / 'summary.csv'))
    for group, cells in by_label.items():
        rows = [r for r in raw if r['scenario'] == group]
        chosen = next(r for r in rows if _combination(r)
                      == (float(cells[2]), float(cells[3]), float(cells[4])))
        assert float(chosen['avoided_rate']) == max(float(r['avoided_rate']) for r in rows)
        assert chosen is _expected_best(rows)
        n_ties += sum(float(r['avoided_rate']) == float(chosen['avoided_rate'])
                      for r in rows) - 1
        assert cells[5:8] == [_percent(chosen['avoided_rate']),
                              _percent(chosen['mitigated_rate']),
                              _percent(chosen['no_effect_rate'])]
        # The same combination the sweep prints in its Table 1.
        assert sweep_best[group].combination == _combination(chosen)
    assert n_ties > 0  # the fixture exercises the tie rule


def test_best_combination_ties(tmp_path: Path) -> None:
    """Ties on the avoided rate go to the higher mitigated rate, then to the first row."""
    def row(fov: float, trigger: float, avoided: float, mitigated: float) -> SummaryRow:
        return SummaryRow('CN', fov, trigger, 0.6, 10, avoided, mitigated,
                          1.0 - avoided - mitigated, None)
    table = SummaryTable([
        row(70.0, 2.6, 0.5, 0.4),   # highest avoided + mitigated, but not the most avoided
        row(30.0, 2.0, 0.6, 0.1),
        row(50.0, 2.0, 0.6, 0.2),   # tied avoided, higher mitigated: the best
        row(30.0, 1.7, 0.6, 0.2),   # fully tied but later in the file
    ])
    assert table.best('CN').combination == (50.0, 2.0, 0.6)
    assert table.best('CF') is None


def test_table1_beside_the_paper(report: Path) -> None:
    md = (report / 'report.md').read_text(encoding='utf-8')
    table = _md_tables(md)['Best combination per scenario']
    raw = _raw_summary(report / 'summary.csv')
    at = {r['scenario']: r for r in raw
          if (float(r['fov_deg']), float(r['trigger_ttc_s']), float(r['reaction_s']))
          == (70.0, 2.6, 0.6)}
    ours = next(r for r in table if r[0] == 'this run: FOV 70 / FCW 2.6 s / DR 0.6 s'
                and r[1] == 'avoided %')
    assert ours[2:] == [_percent(at[s]['avoided_rate']) for s in ('CN', 'CF', 'L', 'TL', 'TR')]
    paper = next(r for r in table if r[0] == 'paper: FOV 70 / FCW 2.6 s / DR 0.6 s'
                 and r[1] == 'avoided %')
    assert paper[2:] == ['81', '93', '81', '87', '76']  # SPEC.md section 9
    fov50 = _md_tables(md)[next(c for c in _md_tables(md) if c.startswith('FOV 50 deg, DR 0.9'))]
    row = next(r for r in fov50 if r[0] == 'this run: FCW 2 s' and r[1] == 'mitigated %')
    at = {r['scenario']: r for r in raw
          if (float(r['fov_deg']), float(r['trigger_ttc_s']), float(r['reaction_s']))
          == (50.0, 2.0, 0.9)}
    assert row[2:] == [_percent(at[s]['mitigated_rate']) for s in ('CN', 'CF', 'L', 'TL', 'TR')]


def test_data_source_is_named_and_synthetic_flagged(report: Path) -> None:
    md = (report / 'report.md').read_text(encoding='utf-8')
    assert 'Data source: synthetic paper-like population (test).' in md
    assert 'SYNTHETIC DATA' in md
    html = (report / 'report.html').read_text(encoding='utf-8')
    assert 'SYNTHETIC DATA' in html


def test_without_run_json_the_source_is_unknown(sweep_dir: Path) -> None:
    (sweep_dir / 'run.json').unlink()
    files = write_report(sweep_dir, dpi=DPI, html=False)
    md = files.markdown.read_text(encoding='utf-8')
    assert 'Data source: not stated' in md
    assert 'SYNTHETIC DATA' not in md
    assert 'data source unknown' in files.warnings
    files = write_report(sweep_dir, dpi=DPI, html=False, source='Euro NCAP set')
    assert 'Data source: Euro NCAP set.' in files.markdown.read_text(encoding='utf-8')


def test_every_figure_is_written_at_its_size_and_not_blank(report: Path) -> None:
    fig_dir = report / 'figures'
    groups = ['ALL', 'CN', 'CF', 'L', 'TL', 'TR']
    for group in groups:
        pixels = _pixels(fig_dir / f'scatter_{group}.png')
        assert pixels.shape[1::-1] == figures.scatter_size(DPI * style.PIXEL_DENSITY)
        for i in range(3):  # every FOV colour is drawn (marker edges)
            assert _has_colour(pixels, style.fov_colour(i)), (group, i)
        pixels = _pixels(fig_dir / f'heatmap_avoidance_{group}.png')
        assert pixels.shape[1::-1] == figures.heatmap_size(3, DPI * style.PIXEL_DENSITY)
        assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50
    pixels = _pixels(fig_dir / 'speed_reduction_mitigated.png')
    assert pixels.shape[1::-1] == figures.speed_reduction_size(5, DPI * style.PIXEL_DENSITY)
    assert _has_colour(pixels, style.OUTCOME_COLOURS['mitigated'], min_count=200)


def test_scatter_points_are_drawn_at_their_rates(tmp_path: Path) -> None:
    fovs, triggers, reactions = (30.0, 50.0), (1.7, 2.6), (0.6, 1.2)
    entries = []
    for i, fov in enumerate(fovs):
        for j, trigger in enumerate(triggers):
            for k, reaction in enumerate(reactions):
                avoided = 0.25 + 0.35 * i + 0.15 * j
                mitigated = 0.10 + 0.25 * k + 0.05 * j
                entries.append(SummaryRow('ALL', fov, trigger, reaction, 10, avoided,
                                          mitigated, 1.0 - avoided - mitigated, 1.0))
    table = SummaryTable(entries)
    dpi = 80
    with style.style():
        fig = figures.draw_scatter(table, 'ALL', dpi=dpi, show_paper=False)
        path = style.save_png(fig, tmp_path / 'scatter.png', dpi)
    pixels = _pixels(path)
    height = pixels.shape[0]
    ax = fig.axes[0]
    for entry in entries:
        i, k = fovs.index(entry.fov_deg), reactions.index(entry.reaction_s)
        x, y = ax.transData.transform((100 * entry.avoided_rate, 100 * entry.mitigated_rate))
        pixel = pixels[round(height - y), round(x)]
        expected = style.hex_to_rgb(style.point_fill(i, k, len(reactions)))
        assert np.all(np.abs(pixel - expected) <= 8), (entry.combination, pixel, expected)


def test_coinciding_fovs_stay_visible(tmp_path: Path) -> None:
    """Three FOVs with the same rates: each FOV colour is still seen around the point."""
    entries = [SummaryRow('ALL', fov, 2.0, 0.9, 10, 0.5, 0.2, 0.3, 1.0)
               for fov in (30.0, 50.0, 70.0)]
    dpi = 150
    with style.style():
        fig = figures.draw_scatter(SummaryTable(entries), 'ALL', dpi=dpi, show_paper=False)
        path = style.save_png(fig, tmp_path / 'scatter.png', dpi)
    pixels = _pixels(path)
    x, y = fig.axes[0].transData.transform((50.0, 20.0))
    row, col = round(pixels.shape[0] - y), round(x)
    around = pixels[row - 20:row + 21, col - 20:col + 21]
    for i in range(3):
        assert _has_colour(around, style.fov_colour(i), tol=10, min_count=10), i


def test_scatter_text_covers_no_point(report: Path) -> None:
    """No label (no-effect lines) lies on a drawn point; the paper's points are named in the
    legend, not by text over the data."""
    table = SummaryTable(read_summary_csv(report / 'summary.csv'))
    checked = 0
    for group in ('ALL', 'CN', 'TR'):
        with style.style():
            fig = figures.draw_scatter(table, group, dpi=DPI)
            fig.canvas.draw()
        ax = fig.axes[0]
        renderer = fig.canvas.get_renderer()
        boxes = [text.get_window_extent(renderer) for text in ax.texts]
        assert len(boxes) >= 2 and not any('paper' in t.get_text() for t in ax.texts)
        for collection in ax.collections:
            for x, y in ax.transData.transform(collection.get_offsets()):
                assert not any(box.contains(x, y) for box in boxes), (group, x, y)
                checked += 1
    assert checked > 3 * 36


@pytest.mark.parametrize('group', ['ALL', 'CN', 'TL'])
def test_scatter_title_is_inside_the_figure(group: str) -> None:
    """The title (with its '(synthetic data)') is not cut at an edge of the figure, with
    the paper's grid and legend (once 'itigation vs avoidance' in scatter_CN.png)."""
    golden = Path(__file__).resolve().parents[1] / 'golden' / 'paper' / 'summary.csv'
    table = SummaryTable(read_summary_csv(golden))
    with style.style():
        fig = figures.draw_scatter(table, group, dpi=DPI, source='paper-v1 (synthetic)')
        fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    width, height = fig.canvas.get_width_height()
    ax = fig.axes[0]
    titles = [text for text in (ax.title, ax._left_title, ax._right_title) if text.get_text()]
    assert len(titles) == 1 and 'synthetic' in titles[0].get_text()
    assert f'{group} (' in titles[0].get_text() or group == 'ALL'
    for text in (*titles, *fig.texts):
        box = text.get_window_extent(renderer)
        assert box.x0 >= 0 and box.x1 <= width and box.y1 <= height, (text.get_text(), box)


def test_heatmap_cells_have_the_colour_of_their_rate(sweep_dir: Path) -> None:
    """Sample each cell off its centre (clear of its label) at the axes transform."""
    from matplotlib import colormaps

    table = SummaryTable(read_summary_csv(sweep_dir / 'summary.csv'))
    dpi = 60
    with style.style():
        fig = figures.draw_heatmap(table, 'TR', dpi=dpi)
        path = style.save_png(fig, sweep_dir / 'heat.png', dpi)
    pixels = _pixels(path)
    height = pixels.shape[0]
    cmap = colormaps[style.HEATMAP_CMAP]
    raw = _raw_summary(sweep_dir / 'summary.csv')
    for k, reaction in enumerate(table.reactions):
        ax = fig.axes[k]
        for r, fov in enumerate(table.fovs):
            for c, trigger in enumerate(table.triggers):
                row = next(x for x in raw if x['scenario'] == 'TR'
                           and (float(x['fov_deg']), float(x['trigger_ttc_s']),
                                float(x['reaction_s'])) == (fov, trigger, reaction))
                expected = np.array(cmap(float(row['avoided_rate']))[:3]) * 255
                x, y = ax.transData.transform((c - 0.38, r + 0.38))
                pixel = pixels[round(height - y), round(x)]
                assert np.all(np.abs(pixel - expected) <= 3), (reaction, fov, trigger)


def test_html_is_self_contained(report: Path) -> None:
    html = (report / 'report.html').read_text(encoding='utf-8')
    assert 'http:' not in html and 'https:' not in html
    assert '<link' not in html and '<script' not in html and 'url(' not in html
    assert 'href=' not in html
    sources = re.findall(r'src="([^"]*)"', html)
    # 6 scatter plots, 6 heatmaps, speed reduction; injuries avoided, impact-speed CDF, risk
    # reduction, tornado
    assert len(sources) == len(list((report / 'figures').glob('*.png'))) == 17
    assert all(s.startswith('data:image/png;base64,') for s in sources)
    for png in (report / 'figures').glob('*.png'):
        assert b'http' not in png.read_bytes()


def test_summary_disagreeing_with_outcomes_is_reported(sweep_dir: Path) -> None:
    path = sweep_dir / 'summary.csv'
    lines = path.read_text(encoding='utf-8').splitlines()
    cells = lines[1].split(',')
    cells[5] = repr(float(cells[5]) + 0.125)
    lines[1] = ','.join(cells)
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    files = write_report(sweep_dir, dpi=DPI, html=False)
    assert 'summary.csv DISAGREES with outcomes.csv' in files.markdown.read_text()
    assert 'summary.csv disagrees with outcomes.csv' in files.warnings


def test_consistent_summary_is_confirmed(report: Path) -> None:
    md = (report / 'report.md').read_text(encoding='utf-8')
    assert f'({6 * 36 * 3} rates compared)' in md


def test_grid_without_the_paper_combinations_shows_no_paper_rates(sweep_dir: Path) -> None:
    path = sweep_dir / 'summary.csv'
    rows = _raw_summary(path)
    kept = [r for r in rows if float(r['fov_deg']) != 70.0 and float(r['reaction_s']) != 0.9]
    with open(path, 'w', newline='', encoding='utf-8') as stream:
        writer = csv.DictWriter(stream, fieldnames=list(rows[0]), lineterminator='\n')
        writer.writeheader()
        writer.writerows(kept)
    (sweep_dir / 'outcomes.csv').unlink()
    files = write_report(sweep_dir, dpi=DPI, html=False)
    md = files.markdown.read_text(encoding='utf-8')
    assert 'paper: FOV 70' not in md
    assert 'paper: all FCW triggers' not in md
    assert 'outcomes.csv missing' in files.warnings
    assert 'speed_reduction' not in files.figures
    assert len(_md_tables(md)['all cases']) == 2 * 4 * 2
    assert 'scatter_CN' in files.figures and 'heatmap_TR' in files.figures


def test_cli(sweep_dir: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main([str(sweep_dir), '--dpi', str(DPI), '--no-html']) == 0
    assert (sweep_dir / 'report.md').exists() and not (sweep_dir / 'report.html').exists()
    (sweep_dir / 'summary.csv').unlink()
    assert main([str(sweep_dir)]) == 2
    assert 'summary.csv' in capsys.readouterr().err


def test_bad_summary_cell_names_file_line_and_field(sweep_dir: Path) -> None:
    path = sweep_dir / 'summary.csv'
    lines = path.read_text(encoding='utf-8').splitlines()
    cells = lines[3].split(',')
    cells[6] = 'many'  # mitigated_rate
    lines[3] = ','.join(cells)
    path.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    with pytest.raises(FormatError) as info:
        write_report(sweep_dir, dpi=DPI, html=False)
    assert (info.value.path, info.value.line, info.value.field) == (
        str(path), 4, 'mitigated_rate')


def test_bad_run_json_names_the_field(tmp_path: Path) -> None:
    path = tmp_path / 'run.json'
    path.write_text(json.dumps({'source': 12}), encoding='utf-8')
    with pytest.raises(FormatError, match="'source'"):
        RunRecord.read(path)
    path.write_text('[1, 2]', encoding='utf-8')
    with pytest.raises(FormatError, match='JSON object'):
        RunRecord.read(path)
    assert RunRecord.read(tmp_path / 'missing.json').source is None


def test_stalled_rows_are_in_no_number_of_the_report(sweep_dir: Path) -> None:
    """A stream run's not_evaluated rows (reason stalled): the report reads them, leaves
    them out of every table and figure (its check of summary.csv against outcomes.csv
    agrees with a summary of the evaluated rows), and says how many there were."""
    import dataclasses

    from fcw_ros.core.results import read_outcomes_csv, write_outcomes_csv
    from fcw_ros.core.uncertainty import BenefitOptions, summarize_with_benefit
    from fcw_ros.io.run_files import write_summary_tables

    records = read_outcomes_csv(sweep_dir / 'outcomes.csv')
    victim = records[0].case_id
    rows = [dataclasses.replace(r, outcome='not_evaluated', reason='stalled',
                                warning_time_s=None, brake_time_s=None,
                                impact_speed_mps=float('nan'),
                                speed_reduction_mps=float('nan'), brake_source='')
            if r.case_id == victim and r.fov_deg == 70.0 else r for r in records]
    n_stalled = sum(r.outcome == 'not_evaluated' for r in rows)
    assert n_stalled
    write_outcomes_csv(sweep_dir / 'outcomes.csv', rows)
    evaluated = [r for r in rows if r.outcome != 'not_evaluated']
    write_summary_tables(sweep_dir / 'summary.csv',
                         summarize_with_benefit(evaluated, BenefitOptions()), {})
    files = write_report(sweep_dir, dpi=DPI, html=False, ci=None)
    assert files.warnings == [f'{n_stalled} not_evaluated (stalled) row(s) left out']
    md = (sweep_dir / 'report.md').read_text(encoding='utf-8')
    assert f'INCOMPLETE RUN: {n_stalled} row(s) of outcomes.csv, of 1 case(s)' in md
    assert 'summary.csv agrees with the rates recomputed from outcomes.csv' in md
