# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The report's figures: the equivalents of the paper's Figures 5 and 6 (mitigation against
avoidance for every combination), avoidance heatmaps, and impact-speed reduction.

Every function draws from the sweep's tables (:mod:`fcw_ros.report.tables`) and writes one
PNG of a fixed pixel size (see the ``*_size`` functions) in the style of
:mod:`fcw_ros.report.style`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
import itertools
import math
from pathlib import Path

from matplotlib.artist import Artist
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.layout_engine import ConstrainedLayoutEngine, TightLayoutEngine
from matplotlib.lines import Line2D
from matplotlib.patches import Patch
from matplotlib.text import Text
import numpy as np

from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.results import SummaryRow
from fcw_ros.core.road_users import vru_groups
from fcw_ros.report import style
from fcw_ros.report.euro_ncap import EuroNcapRuns
from fcw_ros.report.tables import (
    GROUP_NAMES,
    GROUP_ORDER,
    PAPER_ALL_POINTS,
    PAPER_BEST,
    PAPER_BEST_COMBINATION,
    SummaryTable,
)

SCATTER_SIZE = (800, 560)
HEATMAP_PANEL_WIDTH = 250
HEATMAP_HEIGHT = 330
SPEED_WIDTH = 800
CRITERION_SIZE = (800, 400)
#: Marker area (pt^2) of the scatter points of the narrowest and of the widest FOV.
SCATTER_MARKER_AREA = (130.0, 55.0)
MPS_TO_KMH = 3.6


def _scaled(width: float, height: float, dpi: int) -> tuple[int, int]:
    """Pixel size at ``dpi`` of a figure laid out as ``width`` x ``height`` px at
    :data:`~fcw_ros.report.style.REPORT_DPI` (text and lines keep their proportions)."""
    factor = dpi / style.REPORT_DPI
    return round(width * factor), round(height * factor)


def scatter_size(dpi: int = style.REPORT_DPI) -> tuple[int, int]:
    """Pixel size (width, height) of a Figure 5/6 equivalent written at ``dpi``."""
    return _scaled(*SCATTER_SIZE, dpi)


def heatmap_size(n_reactions: int, dpi: int = style.REPORT_DPI) -> tuple[int, int]:
    """Pixel size of an avoidance heatmap figure with one panel per reaction time."""
    return _scaled(150 + HEATMAP_PANEL_WIDTH * max(1, n_reactions), HEATMAP_HEIGHT, dpi)


def speed_reduction_size(n_groups: int, dpi: int = style.REPORT_DPI) -> tuple[int, int]:
    """Pixel size of the impact-speed reduction figure with ``n_groups`` rows."""
    return _scaled(SPEED_WIDTH, 150 + 55 * max(1, n_groups), dpi)


def criterion_size(dpi: int = style.REPORT_DPI) -> tuple[int, int]:
    """Pixel size of the Euro NCAP FCW-criterion figure."""
    return _scaled(*CRITERION_SIZE, dpi)


FOOTER_PX = 16


def _footer(fig: Figure, source: str | None) -> None:
    """Write the data source in a strip at the bottom, kept free by the layout engine."""
    if not source:
        return
    if 'synthetic' in source.lower():
        _mark_synthetic(fig)
    strip = FOOTER_PX / (fig.get_figheight() * style.REPORT_DPI)
    engine = fig.get_layout_engine()
    if isinstance(engine, (ConstrainedLayoutEngine, TightLayoutEngine)):
        engine.set(rect=(0.0, strip, 1.0, 1.0 - strip))
    fig.text(0.01, 0.004, f'data: {source}', fontsize=7.5, color='#555555', ha='left',
             va='bottom')


def _mark_synthetic(fig: Figure) -> None:
    """Append '(synthetic data)' to the figure's title (the suptitle, else the title of
    its first axes) unless it already says synthetic: every figure of synthetic data says so
    in its title, not only in the footer."""
    title: Text | None = getattr(fig, '_suptitle', None)
    if (title is None or not title.get_text()) and fig.axes:
        ax = fig.axes[0]   # its centre, left or right title: the one with a text
        title = next((text for text in (ax.title, getattr(ax, '_left_title', None),
                                        getattr(ax, '_right_title', None))
                      if text is not None and text.get_text()), None)
    if title is not None and title.get_text() and 'synthetic' not in title.get_text().lower():
        title.set_text(f'{title.get_text()} (synthetic data)')


def _group_title(table: SummaryTable, group: str) -> str:
    name = GROUP_NAMES.get(group, group)
    label = name if group == 'ALL' else f'{group} ({name})'
    return f'{label}, n = {table.n_cases(group)} cases'


def scatter_figure(table: SummaryTable, group: str, path: Path, *, dpi: int = style.REPORT_DPI,
                   source: str | None = None, show_paper: bool = True) -> Path:
    """Write :func:`draw_scatter` to ``path`` (PNG of :func:`scatter_size`)."""
    with style.style():
        fig = draw_scatter(table, group, dpi=dpi, source=source, show_paper=show_paper)
        return style.save_png(fig, path, dpi)


def scatter_marker_area(fov_index: int, n_fovs: int) -> float:
    """Marker area (pt^2) of the points of one FOV: the widest FOV gets the smallest marker,
    so points of several FOVs at the same rates show as concentric rings, none hidden."""
    if n_fovs <= 1:
        return SCATTER_MARKER_AREA[0]
    big, small = SCATTER_MARKER_AREA
    return big - (big - small) * fov_index / (n_fovs - 1)


def draw_scatter(table: SummaryTable, group: str, *, dpi: int = style.REPORT_DPI,
                 source: str | None = None, show_paper: bool = True) -> Figure:
    """Mitigation rate against avoidance rate for every combination of one group.

    Colour = FOV, marker = trigger TTC, fill shade = reaction time (darker = faster); the
    points of one FOV and trigger are joined in reaction order. Marker size shrinks with the
    FOV (:func:`scatter_marker_area`), so points of different FOVs that coincide stay visible
    as concentric rings.  The paper's published points for this group are drawn as stars (in
    the reaction-time shade of grey) when the grid holds their combination, named in the
    legend and joined by a dotted line to this run's point of the same combination; no
    label is written over the data.

    :param table: the sweep's summary
    :param group: 'ALL' or a scenario code
    :param dpi: resolution; the pixel size is :func:`scatter_size`
    :param source: data source label written in the figure's footer
    :param show_paper: draw the paper's points
    """
    n_reactions = len(table.reactions)
    n_fovs = len(table.fovs)
    with style.style():
        fig = style.new_figure(*scatter_size(dpi), dpi)
        ax = fig.add_subplot()
        max_mitigated = 0.0
        drawn: list[tuple[float, float]] = []
        for i, fov in enumerate(table.fovs):
            area = scatter_marker_area(i, n_fovs)
            for j, trigger in enumerate(table.triggers):
                line = [table.get(group, (fov, trigger, r)) for r in table.reactions]
                pts = [(e.avoided_rate * 100, e.mitigated_rate * 100, k)
                       for k, e in enumerate(line) if e is not None]
                if not pts:
                    continue
                ax.plot([p[0] for p in pts], [p[1] for p in pts], color=style.fov_colour(i),
                        alpha=0.35, linewidth=1.0, zorder=2)
                _error_bars(ax, [e for e in line if e is not None], style.fov_colour(i))
                max_mitigated = max([max_mitigated] + [p[1] for p in pts])
                drawn += [(p[0], p[1]) for p in pts]
                for a, b in itertools.pairwise(pts):  # the joining lines, for the label spots
                    drawn += [(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1]))
                              for f in np.linspace(0.1, 0.9, 9)]
                ax.scatter([p[0] for p in pts], [p[1] for p in pts], s=area,
                           marker=style.trigger_marker(j),
                           facecolor=[style.point_fill(i, p[2], n_reactions) for p in pts],
                           edgecolor=style.fov_colour(i), linewidth=1.3, zorder=3 + 0.01 * i,
                           clip_on=False)  # points on an axis (0 %) stay whole
        paper = _paper_points(table, group) if show_paper else []
        for combo, (x, y) in paper:
            max_mitigated = max(max_mitigated, y)
            drawn.append((x, y))
            ours = table.get(group, combo)
            if ours is not None:
                ax.plot([x, 100 * ours.avoided_rate], [y, 100 * ours.mitigated_rate],
                        color=style.PAPER_COLOUR, linestyle=':', linewidth=1.0, zorder=2.4)
            ax.scatter([x], [y], s=190, marker='*', color=_paper_fill(table, combo),
                       edgecolor=style.PAPER_COLOUR, linewidth=0.8, zorder=2.5, clip_on=False)
        y_top = max(10.0, 10.0 * math.ceil(max_mitigated * 1.15 / 10.0))
        for no_effect in (80, 60, 40, 20):
            affected = 100 - no_effect
            ax.plot([0, affected], [affected, 0], color='#BBBBBB', linewidth=0.7,
                    linestyle=':', zorder=1)
            spot = _free_spot_on_line(affected, y_top, drawn)
            if spot is not None:
                # under the points (zorder 1.5 < 2) and placed away from them
                ax.text(spot[0], spot[1], f'no effect {no_effect} %', fontsize=7,
                        color='#888888', ha='center', va='center', zorder=1.5,
                        bbox={'boxstyle': 'square,pad=0.1', 'facecolor': 'white',
                              'edgecolor': 'none', 'alpha': 0.85})
        ax.set_xlim(0, 100)
        ax.set_ylim(0, y_top)
        ax.set_xlabel('avoidance rate (% of cases, weighted)')
        ax.set_ylabel('mitigation rate (% of cases, weighted)')
        ax.set_title(f'Mitigation vs avoidance: {_group_title(table, group)}', loc='left')
        _scatter_legends(fig, ax, table, paper=[combo for combo, _ in paper])
        _footer(fig, source)
    return fig


def _error_bars(ax: Axes, rows: Sequence[SummaryRow], colour: str) -> None:
    """95 % interval whiskers of the avoided (x) and mitigated (y) rates of summary.csv
    (columns ``*_rate_lo`` / ``*_rate_hi``; nothing is drawn for rows without them)."""
    xs: list[float] = []
    ys: list[float] = []
    xerr: list[list[float]] = [[], []]
    yerr: list[list[float]] = [[], []]
    for row in rows:
        bounds = [row.value(f'{rate}_{end}') for rate in ('avoided_rate', 'mitigated_rate')
                  for end in ('lo', 'hi')]
        if any(b is None for b in bounds):
            continue
        a_lo, a_hi, m_lo, m_hi = (100.0 * float(b or 0.0) for b in bounds)
        x, y = 100.0 * row.avoided_rate, 100.0 * row.mitigated_rate
        xs.append(x)
        ys.append(y)
        xerr[0].append(max(0.0, x - a_lo))
        xerr[1].append(max(0.0, a_hi - x))
        yerr[0].append(max(0.0, y - m_lo))
        yerr[1].append(max(0.0, m_hi - y))
    if xs:
        ax.errorbar(xs, ys, xerr=xerr, yerr=yerr, fmt='none', ecolor=colour, alpha=0.55,
                    elinewidth=0.8, capsize=0, zorder=2.2)


def _free_spot_on_line(affected: float, y_top: float, points: Sequence[tuple[float, float]]
                       ) -> tuple[float, float] | None:
    """Where to centre the label of the no-effect line ``avoided + mitigated = affected``: on
    the line, or just beside it, inside the axes (x 0-100, y 0-``y_top``), where a label
    box of about 0.16 x 0.04 of the axes is farthest from every drawn point (markers and
    points along the lines joining them). Spots on the line win over spots beside it when
    both are clear. None if no spot is clear of every point (the label is left out)."""
    half_w, half_h = 0.08, 0.02
    # the line's perpendicular in axes fractions, for the spots beside it
    nx, ny = affected / y_top, affected / 100.0
    norm = math.hypot(nx, ny) or 1.0
    nx, ny = nx / norm, ny / norm
    fx = np.array([px / 100.0 for px, _ in points], dtype=float)
    fy = np.array([py / y_top for _, py in points], dtype=float)
    steps = np.linspace(0.0, 1.0, 81)
    best, best_score = None, 0.0
    for offset in (0.0, 0.035, -0.035):
        xs = steps * affected / 100.0 + offset * nx
        ys = (1.0 - steps) * affected / y_top + offset * ny
        # each spot's squared distance from the nearest point (1.0 when there is none):
        # the same numbers as point by point, in one array operation per offset
        scores = (np.min(np.maximum(np.abs(fx[None, :] - xs[:, None]) - half_w, 0.0) ** 2
                         + np.maximum(np.abs(fy[None, :] - ys[:, None]) - half_h, 0.0) ** 2,
                         axis=1) if len(fx) else np.ones_like(xs))
        for cx, cy, score in zip(xs.tolist(), ys.tolist(), scores.tolist(), strict=True):
            if not (half_w <= cx <= 1.0 - half_w and half_h <= cy <= 1.0 - half_h):
                continue
            if score > best_score + 1e-12:
                best, best_score = (100.0 * cx, y_top * cy), score
        if best is not None and best_score > 4e-4:  # clear by 0.02 of the axes: keep it
            break
    return best


def _paper_points(table: SummaryTable, group: str
                  ) -> list[tuple[tuple[float, float, float], tuple[float, float]]]:
    """The paper's published (avoided %, mitigated %) for ``group`` at the combinations the
    run's grid holds."""
    if group == 'ALL':
        candidates = list(PAPER_ALL_POINTS.items())
    elif group in PAPER_BEST:
        candidates = [(PAPER_BEST_COMBINATION, PAPER_BEST[group])]
    else:
        candidates = []
    return [(combo, point) for combo, point in candidates if table.get(group, combo) is not None]


def _paper_fill(table: SummaryTable, combo: Sequence[float]) -> str:
    """Fill of a paper star: black, lightened like our points by its reaction time."""
    index = min(range(len(table.reactions)), key=lambda k: abs(table.reactions[k] - combo[2]))
    return style.lighten(style.PAPER_COLOUR,
                         style.reaction_lightening(index, len(table.reactions)))


def _scatter_legends(fig: Figure, ax: Axes, table: SummaryTable, *,
                     paper: Sequence[Sequence[float]] = ()) -> None:
    n_reactions = len(table.reactions)
    handles: list[Artist] = [Patch(color='none', label='FOV (colour, size)')]
    handles += [Line2D([], [], linestyle='none', marker='o', markerfacecolor=style.fov_colour(i),
                       markeredgecolor=style.fov_colour(i),
                       markersize=math.sqrt(scatter_marker_area(i, len(table.fovs))),
                       label=f'{style.fmt_value(f)}\N{DEGREE SIGN}')
                for i, f in enumerate(table.fovs)]
    handles.append(Patch(color='none', label='FCW trigger (marker)'))
    handles += [Line2D([], [], linestyle='none', marker=style.trigger_marker(j),
                       markerfacecolor='#666666', markeredgecolor='#333333', markersize=7,
                       label=f'TTC {style.fmt_value(t)} s')
                for j, t in enumerate(table.triggers)]
    handles.append(Patch(color='none', label='reaction DR (shade)'))
    handles += [Patch(facecolor=style.lighten('#444444',
                                              style.reaction_lightening(k, n_reactions)),
                      edgecolor='#444444', label=f'{style.fmt_value(r)} s')
                for k, r in enumerate(table.reactions)]
    if paper:
        handles.append(Patch(color='none', label="paper's result (star)"))
        handles += [Line2D([], [], linestyle='none', marker='*',
                           markerfacecolor=_paper_fill(table, combo),
                           markeredgecolor=style.PAPER_COLOUR, markersize=11,
                           label=f'{style.fmt_value(combo[0])}\N{DEGREE SIGN} / '
                                 f'{style.fmt_value(combo[1])} s / '
                                 f'{style.fmt_value(combo[2])} s')
                    for combo in paper]
        handles.append(Line2D([], [], color=style.PAPER_COLOUR, linestyle=':', linewidth=1.0,
                              label='to this run, same\ncombination'))
    ax.legend(handles=handles, loc='upper left', bbox_to_anchor=(1.01, 1.0),
              frameon=False, handlelength=1.4, borderaxespad=0.0)


def heatmap_figure(table: SummaryTable, group: str, path: Path, *,
                   dpi: int = style.REPORT_DPI, source: str | None = None) -> Path:
    """Write :func:`draw_heatmap` to ``path`` (PNG of :func:`heatmap_size`)."""
    with style.style():
        fig = draw_heatmap(table, group, dpi=dpi, source=source)
        return style.save_png(fig, path, dpi)


def draw_heatmap(table: SummaryTable, group: str, *, dpi: int = style.REPORT_DPI,
                 source: str | None = None) -> Figure:
    """Avoidance rate over FOV x trigger TTC, one panel per reaction time, fixed 0-100 %.

    Rows are FOVs (lowest at the bottom), columns triggers; cell ``(r, c)`` of panel ``k`` is
    centred at data coordinates ``(c, r)`` of ``fig.axes[k]``.

    :param table: the sweep's summary
    :param group: 'ALL' or a scenario code
    """
    n_panels = max(1, len(table.reactions))
    with style.style():
        fig = style.new_figure(*heatmap_size(n_panels, dpi), dpi)
        axes = fig.subplots(1, n_panels, squeeze=False, sharey=True)[0]
        image = None
        for k, reaction in enumerate(table.reactions):
            ax = axes[k]
            values = heatmap_values(table, group, reaction)
            image = ax.imshow(values, cmap=style.HEATMAP_CMAP, vmin=0.0, vmax=100.0,
                              origin='lower', aspect='auto')
            for (r, c), value in np.ndenumerate(values):
                if math.isnan(value):
                    continue
                rgba = image.cmap(image.norm(value))
                luminance = 0.299 * rgba[0] + 0.587 * rgba[1] + 0.114 * rgba[2]
                ax.text(c, r, f'{value:.0f}', ha='center', va='center', fontsize=8.5,
                        color='black' if luminance > 0.5 else 'white')
            ax.set_xticks(range(len(table.triggers)),
                          [style.fmt_value(t) for t in table.triggers])
            ax.set_yticks(range(len(table.fovs)), [style.fmt_value(f) for f in table.fovs])
            ax.set_xlabel('FCW trigger TTC (s)')
            if k == 0:
                ax.set_ylabel('FOV half-angle (deg)')
            ax.set_title(f'reaction DR {style.fmt_value(reaction)} s')
            ax.grid(False)
        if image is not None:
            bar = fig.colorbar(image, ax=list(axes), shrink=0.9)
            bar.set_label('avoidance rate (%)')
        fig.suptitle(f'Avoidance rate: {_group_title(table, group)}')
        _footer(fig, source)
    return fig


def heatmap_values(table: SummaryTable, group: str, reaction: float) -> np.ndarray:
    """Avoidance rate (%) of ``group`` at ``reaction``: rows FOV, columns trigger (NaN if
    the combination is missing)."""
    values = np.full((len(table.fovs), len(table.triggers)), np.nan)
    for r, fov in enumerate(table.fovs):
        for c, trigger in enumerate(table.triggers):
            entry = table.get(group, (fov, trigger, reaction))
            if entry is not None:
                values[r, c] = entry.avoided_rate * 100.0
    return values


def weighted_quantiles(values: np.ndarray, weights: np.ndarray,
                       quantiles: Sequence[float]) -> np.ndarray:
    """Quantiles of a weighted sample (midpoint rule on the weighted empirical CDF)."""
    order = np.argsort(values, kind='stable')
    values = values[order]
    weights = weights[order]
    cdf = (np.cumsum(weights) - 0.5 * weights) / np.sum(weights)
    return np.interp(np.asarray(quantiles, dtype=np.float64), cdf, values)


def speed_reduction_stats(outcomes: Sequence[OutcomeRecord], *,
                          vru_types: Mapping[str, str] | None = None
                          ) -> dict[str, dict[str, float]]:
    """Weighted statistics of the impact-speed reduction (m/s) of mitigated simulations per
    scenario (all combinations pooled): n, mean, p5, q1, median, q3, p95; then the same per
    ``VRU-<type>`` group when ``vru_types`` (road_users.csv) has a case that is not a
    cyclist (:func:`fcw_ros.core.road_users.vru_groups`)."""
    mitigated = [row for row in outcomes if row.outcome == 'mitigated']
    groups: dict[str, list[tuple[float, float]]] = {}
    for row in mitigated:
        groups.setdefault(row.scenario, []).append((row.speed_reduction_mps, row.weight))
    order = sorted(groups, key=lambda g: (GROUP_ORDER.index(g) if g in GROUP_ORDER
                                            else len(GROUP_ORDER), g))
    for group, members in vru_groups(mitigated, vru_types):
        groups[group] = [(row.speed_reduction_mps, row.weight) for row in members]
        order.append(group)
    stats = {}
    for group in order:
        data = np.asarray(groups[group], dtype=np.float64)
        values, weights = data[:, 0], data[:, 1]
        p5, q1, med, q3, p95 = weighted_quantiles(values, weights, (0.05, 0.25, 0.5, 0.75, 0.95))
        stats[group] = {'n': float(values.size),
                        'mean': float(np.average(values, weights=weights)),
                        'p5': float(p5), 'q1': float(q1), 'median': float(med),
                        'q3': float(q3), 'p95': float(p95)}
    return stats


def speed_reduction_figure(outcomes: Sequence[OutcomeRecord], path: Path, *,
                           dpi: int = style.REPORT_DPI, source: str | None = None,
                           vru_types: Mapping[str, str] | None = None) -> Path:
    """Write :func:`draw_speed_reduction` to ``path`` (PNG of :func:`speed_reduction_size`)."""
    with style.style():
        fig = draw_speed_reduction(outcomes, dpi=dpi, source=source, vru_types=vru_types)
        return style.save_png(fig, path, dpi)


def draw_speed_reduction(outcomes: Sequence[OutcomeRecord], *, dpi: int = style.REPORT_DPI,
                         source: str | None = None,
                         vru_types: Mapping[str, str] | None = None) -> Figure:
    """Distribution of the impact-speed reduction of mitigated simulations per scenario.

    One box per scenario (weighted quartiles; whiskers 5th to 95th percentile; diamond =
    mean), all parameter combinations pooled; then one per ``VRU-<type>`` group.

    :param outcomes: rows of outcomes.csv
    :param vru_types: ``case_id -> vru_type`` of road_users.csv (None: no VRU group)
    """
    stats = speed_reduction_stats(outcomes, vru_types=vru_types)
    groups = list(stats)
    with style.style():
        fig = style.new_figure(*speed_reduction_size(len(groups), dpi), dpi)
        ax = fig.add_subplot()
        if groups:
            boxes = [{'label': f'{g} (n = {int(stats[g]["n"])})', 'med': stats[g]['median'],
                      'q1': stats[g]['q1'], 'q3': stats[g]['q3'],
                      'whislo': stats[g]['p5'], 'whishi': stats[g]['p95'],
                      'mean': stats[g]['mean'], 'fliers': []} for g in groups]
            ax.bxp(boxes, orientation='horizontal', showmeans=True, patch_artist=True,
                   widths=0.6,
                   boxprops={'facecolor': style.OUTCOME_COLOURS['mitigated'],
                             'edgecolor': '#333333'},
                   medianprops={'color': '#000000', 'linewidth': 1.5},
                   meanprops={'marker': 'D', 'markerfacecolor': 'white',
                              'markeredgecolor': '#000000', 'markersize': 5})
            ax.invert_yaxis()
            top = max(s['p95'] for s in stats.values())
            ax.set_xlim(0.0, max(1.0, top * 1.1))
        else:
            ax.text(0.5, 0.5, 'no mitigated simulation in outcomes.csv', ha='center',
                    va='center', transform=ax.transAxes)
            ax.set_yticks([])
            ax.set_xlim(0.0, 1.0)
        ax.set_xlabel('impact-speed reduction (m/s)')
        ax.set_ylabel('scenario (mitigated simulations)')
        secondary = ax.secondary_xaxis('top', functions=(lambda v: np.multiply(v, MPS_TO_KMH),
                                                         lambda v: np.divide(v, MPS_TO_KMH)))
        secondary.set_xlabel('impact-speed reduction (km/h)')
        ax.set_title('Impact-speed reduction of mitigated cases, all parameter combinations '
                     'pooled\n(box: weighted quartiles, whiskers: 5th-95th percentile, '
                     'diamond: mean)', fontsize=9.5)
        _footer(fig, source)
    return fig


def criterion_figure(runs: EuroNcapRuns, path: Path, *, dpi: int = style.REPORT_DPI,
                     source: str | None = None) -> Path:
    """Write :func:`draw_criterion` to ``path`` (PNG of :func:`criterion_size`)."""
    with style.style():
        fig = draw_criterion(runs, dpi=dpi, source=source)
        return style.save_png(fig, path, dpi)


def criterion_bar_x(n_fovs: int, test_index: int, fov_index: int) -> float:
    """Centre (data x) of the bar of one test and FOV in :func:`draw_criterion`."""
    width = 0.8 / max(1, n_fovs)
    return test_index - 0.4 + width * (fov_index + 0.5)


def draw_criterion(runs: EuroNcapRuns, *, dpi: int = style.REPORT_DPI,
                   source: str | None = None) -> Figure:
    """Share of the Euro NCAP runs whose warning comes at TTC >= the criterion, one group
    of bars per test, one bar per FOV (the FOV colours of the scatter plots).

    Bar ``(test i, FOV j)`` is centred at data x :func:`criterion_bar_x` and reaches the
    share in % of ``fig.axes[0]``; its label gives the share and the number of runs.

    :param runs: the Euro NCAP runs of the sweep (:func:`~fcw_ros.report.euro_ncap.
        euro_ncap_runs`)
    """
    n_fovs = len(runs.fovs)
    width = 0.8 / max(1, n_fovs)
    crowded = max(1.0, len(runs.tests) / 8.0)  # shrink the labels beyond 8 tests
    with style.style():
        fig = style.new_figure(*criterion_size(dpi), dpi)
        ax = fig.add_subplot()
        for j, fov in enumerate(runs.fovs):
            xs, heights = [], []
            for i, test in enumerate(runs.tests):
                share = runs.share(test, fov)
                if share is None:
                    continue
                xs.append(criterion_bar_x(n_fovs, i, j))
                heights.append(100.0 * share)
            ax.bar(xs, heights, width=width * 0.92, color=style.fov_colour(j),
                   label=f'FOV {style.fmt_value(fov)}\N{DEGREE SIGN}', zorder=3)
            for x, h in zip(xs, heights, strict=True):
                ax.text(x, h + 1.5, f'{h:.0f}', ha='center', va='bottom',
                        fontsize=7.5 / crowded, color='#333333', zorder=4)
        ax.set_xticks(range(len(runs.tests)),
                      [f'{t}\n({runs.n_runs[t]} runs)' for t in runs.tests])
        if crowded > 1.0:
            ax.tick_params(axis='x', labelsize=max(5.0, 9.0 / crowded))
        ax.set_xlim(-0.6, len(runs.tests) - 0.4)
        ax.set_ylim(0.0, 112.0)
        ax.set_yticks(range(0, 101, 20))
        ax.grid(axis='x', visible=False)
        ax.set_ylabel(f'runs warned at TTC \N{GREATER-THAN OR EQUAL TO} '
                      f'{style.fmt_value(runs.criterion_ttc_s)} s (%)')
        trigger = f'{style.fmt_value(runs.trigger_ttc_s)} s'
        fig.suptitle('Euro NCAP test geometry (SYNTHETIC runs, not a Euro NCAP rating)\n'
                     f'runs warned at TTC \N{GREATER-THAN OR EQUAL TO} '
                     f'{style.fmt_value(runs.criterion_ttc_s)} s per test and sensor FOV, '
                     f'FCW trigger {trigger}', fontsize=10.5)
        ax.legend(loc='lower center', bbox_to_anchor=(0.5, 1.0), ncols=max(1, n_fovs),
                  frameon=False, borderaxespad=0.3)
        _footer(fig, source)
    return fig
