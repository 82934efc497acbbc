# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The performance tables of README.md and bench/README.md, written from the results file.

``bench/run_bench.py`` (``make bench``) records every figure with its command, commit,
date and load average in ``bench/results/latest.json``; this writes the tables between the
marker comments ``<!-- bench-results:NAME -->`` and ``<!-- /bench-results:NAME -->`` of
each file from it, so that a table shows what the results file holds and nothing else.
``--check`` writes nothing and exits 1 when a file's table is not what the results file
gives (test/platform/test_bench_tables.py runs it).

    python bench/tables.py            # rewrite the tables
    python bench/tables.py --check    # are they up to date?
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import re
import sys
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / 'bench' / 'results' / 'latest.json'
#: file -> the tables it holds
FILES = {ROOT / 'README.md': ('summary',),
         ROOT / 'bench' / 'README.md': ('summary', 'targets', 'startup')}


def _stamp(entry: dict[str, Any]) -> str:
    dirty = '+changes' if entry.get('dirty') else ''
    return (f'{entry.get("commit", "?")}{dirty}, {entry.get("measured", "?")[:10]}, '
            f'load {entry.get("load_before", "?")} -> {entry.get("load_after", "?")}')


def _row(what: str, measured: str, entry: dict[str, Any]) -> str:
    return f'| {what} | {measured} | `{entry["command"]}` | {_stamp(entry)} |'


def _summary(figures: dict[str, Any]) -> list[str]:
    lines = ['| figure | measured | command | commit, date, load average |',
             '| --- | --- | --- | --- |']
    core = figures.get('core')
    if core:
        lines.append(_row(
            '`sweep --engine core --workers 2`, end to end (process start to exit)',
            f'{core["value"]:.2f} s (min of {core["runs"]}, median {core["median_s"]:.2f} s; '
            f'CPU {core["cpu_s"]:.2f} s), {core["per_case_ms"]:.2f} ms per case', core))
    graph = figures.get('graph')
    if graph:
        lines.append(_row(
            '`sweep` (the node graph, one per core over a share of the cases; MCAP bag of '
            'every topic), end to end',
            f'{graph["value"]:.2f} s (min of {graph["runs"]}, median {graph["median_s"]:.2f} '
            f's; CPU {graph["cpu_s"]:.2f} s); graph / core in the same run '
            f'{graph["ratio_min"]:.2f}-{graph["ratio_median"]:.2f} (min-median per pair)',
            graph))
    cli = figures.get('core_cli')
    if cli:
        lines.append(_row('`python -m fcw_ros.core --workers 2` on the same cases, end to end',
                          f'{cli["value"]:.2f} s (min of {cli["runs"]}; CPU '
                          f'{cli["cpu_s"]:.2f} s)', cli))
    ref = figures.get('reference')
    if ref:
        lines.append(_row(
            'per case, end to end: the per-step reference (one process) / the core sweep',
            f'{ref["value"]:.0f}x: reference {ref["reference_ms_per_case"]:.1f} ms per case '
            f'({ref["reference_sims_per_s"]:.0f} sims/s, {ref["reference_cases"]} cases '
            f'spread over the population), core {ref["core_ms_per_case"]:.2f} ms per case '
            '(the first row)', ref))
    bag = figures.get('bag')
    if bag:
        zstd, none = bag['compressions']['zstd'], bag['compressions']['none']
        day = bag['compressions'].get('synchronous')   # the issue day's writer (bench_bag)
        readers = all(zstd[f'read_{r}_same'] for r in ('mcap', 'rosbags', 'mcap_scan'))
        lines.append(_row(
            "the paper sweep's MCAP bag, zstd chunks (default) / uncompressed",
            f'{zstd["size_bytes"] / 1e6:.1f} / {none["size_bytes"] / 1e6:.1f} MB, '
            f'{zstd["messages"]} messages; writing {zstd["write_wall_s"]:.2f} / '
            f'{none["write_wall_s"]:.2f} s wall ({zstd["write_cpu_s"]:.2f} / '
            f'{none["write_cpu_s"]:.2f} s CPU; in the write calls {zstd["write_calls_s"]:.3f} / '
            f'{none["write_calls_s"]:.3f} s)'
            + (f", the issue day's writer {day['write_wall_s']:.2f} s ({day['write_calls_s']:.3f}"
               ' s in its write calls)' if day else '')
            + f'; read back whole by mcap, rosbags and mcap_scan: {"yes" if readers else "NO"}',
            bag))
    floor = figures.get('floor')
    if floor:
        core_s = floor.get('core_s')
        bound = (f'; the core run ({core_s:.2f} s) with only these added: '
                 f'{(core_s + floor["build_wall_s"] + floor["play_wall_s"]) / core_s:.2f}x'
                 if core_s else '')
        lines.append(_row(
            "what rclpy and DDS alone cost the graph: the sweep's messages through "
            f'{floor["workers"]} forked graphs of nodes that only forward them',
            f'play {floor["play_wall_s"]:.2f} s wall ({floor["play_us_per_case"]:.0f} us per '
            f'case), graph build {floor["build_wall_s"]:.2f} s (min of {floor["repeat"]})'
            + bound, floor))
    startup = figures.get('startup')
    if startup:
        rows = startup['executables']
        slowest = max(rows, key=lambda name: rows[name]['import_wall_s'])
        lines.append(_row(
            'start-up: import of the slowest executable (every one: bench/README.md)',
            f'{slowest} {rows[slowest]["import_wall_s"]:.2f} s (sweep '
            f'{rows["sweep"]["import_wall_s"]:.2f} s)', startup))
    memory = figures.get('memory')
    if memory:
        lines.append(_row('the paper sweep in memory (`run_sweep`, 2 workers, no file)',
                          f'{memory["value"]:,.0f} sims/s ({memory["simulations"]:,} in '
                          f'{memory["wall_s"]:.2f} s)', memory))
    models = figures.get('models')
    if models:
        runs = [name for name in ('paper', 'lognormal', 'estimated', 'looming', 'looming_mc')
                if name in models]
        walls = ' / '.join(f'{models[n]["seconds"]:.2f}' for n in runs)
        cpus = ' / '.join(f'{models[n]["cpu_s"]:.1f}' for n in runs)
        notes = []
        if 'lognormal' in models and 'bins_per_s' in models['lognormal']:
            notes.append(f'{models["lognormal"]["bins_per_s"] / 1e6:.1f} M reaction bins/s')
        if 'estimated_vs_paper' in models:
            notes.append(f'estimated / paper {models["estimated_vs_paper"]:.2f}x')
        names = {'paper': 'paper profile', 'lognormal': '`lognormal:0.9,0.4` exact (12 '
                 'combinations)', 'estimated': 'estimated TTC', 'looming': 'looming driver '
                 '(M11, 12 combinations)', 'looming_mc': 'looming, Monte Carlo N = 100'}
        lines.append(_row(
            'models on the core: ' + ' / '.join(names[n] for n in runs) + ', loading excluded',
            f'{walls} s wall ({cpus} s CPU)' + (f', {", ".join(notes)}' if notes else ''),
            models))
    report = figures.get('report')
    if report:
        wall, cpu = report['report_s'], report['report_cpu_s']
        boot = report['bootstrap_alone']
        lines.append(_row(
            f'`report` of the {report["outcome_rows"]:,} rows with 95 % intervals (B = '
            f'{boot["replicates"]}), figures at 2x, end to end',
            f'{wall["full"]["min"]:.1f} s wall (min of {report["repeat"]}; CPU '
            f'{cpu["full"]["min"]:.1f} s); {wall["no intervals, 1x"]["min"]:.1f} s without '
            'intervals at 1x', report))
    loading = figures.get('loading')
    if loading:
        sec = loading['seconds']
        lines.append(_row(
            f'loading the {loading["n_cases"]} cases: case store / through `read_cases` / '
            'gzip JSON Lines',
            f'{sec["store (io.store.load_store)"]["min"]:.2f} s / '
            f'{sec["store through read_cases"]["min"]:.2f} s / '
            f'{sec["gzip JSON Lines (io.cases.load_cases)"]["min"]:.2f} s (min)', loading))
    scale = figures.get('scale')
    if scale:
        rate = memory['value'] if memory else None
        parts = [f'{r["engine"]} {r["process_wall_s"]:.1f} s, {r["sims_per_s"]:,.0f} sims/s'
                 + (f' ({100 * r["sims_per_s"] / rate:.0f} % of the in-memory rate)'
                    if rate else '')
                 + f', peak RSS {r["peak_tree_rss_mib"]:,.0f} MiB' for r in scale['runs']]
        lines.append(_row(f'{_sims(scale)} simulations, Parquet, 2 workers, end to end',
                          '; '.join(parts) or 'see the results file', scale))
    stream = figures.get('stream')
    if stream:
        parts = stream['parts']
        pop, sample = parts['default population, one combination'], parts[
            'sample, one combination']
        procs = parts.get('sample, one combination, five processes')
        lines.append(_row(
            '`sweep --engine stream` (closed loop, one process, no bag), the default '
            'population at one combination',
            f'{pop["steps_per_s"]:,} steps/s ({pop["steps"]:,} steps in {pop["wall_s"]:.0f} s, '
            f'{pop["cpu_us_per_step"]:.0f} us CPU per step); the 50-case sample '
            f'{sample["steps_per_s"]:,} steps/s'
            + (f'; five separate processes ({procs["cases"]} cases) {procs["steps_per_s"]} '
               'steps/s' if procs else ''), stream))
    return lines


def _sims(scale: dict[str, Any]) -> str:
    """10^7 (issue 21's size) or the number the scale runs had."""
    sims = {int(r['sims']) for r in scale['runs']}
    return '10^7' if sims and all(10_000_000 <= n < 10_100_000 for n in sims) else (
        ' / '.join(f'{n:,}' for n in sorted(sims)) or '?')


def _startup(figures: dict[str, Any]) -> list[str]:
    entry = figures.get('startup')
    if not entry:
        return ['(no start-up figures in the results file)']
    lines = [f'`{entry["command"]}`, {_stamp(entry)}; interpreter start (`python -c pass`) '
             f'{entry["interpreter_s"]:.3f} s, not included:', '',
             '| executable | import, wall | `-X importtime` cumulative | heavy packages |',
             '| --- | ---: | ---: | --- |']
    for name, row in entry['executables'].items():
        lines.append(f'| `{name}` | {row["import_wall_s"]:.3f} s | {row["importtime_s"]:.3f} s '
                     f'| {", ".join(row["heavy_imports"]) or "-"} |')
    return lines


def _targets(figures: dict[str, Any]) -> list[str]:
    """Each target of issue 21 against the figure that decides it."""
    lines = ['| target (issue 21) | figure | met |', '| --- | --- | --- |']

    def add(target: str, figure: str, met: bool, entry: dict[str, Any]) -> None:
        loaded = entry.get('load_before', 0) > 2.5 or entry.get('load_after', 0) > 2.5
        lines.append(f'| {target} | {figure} | {"yes" if met else "no"}'
                     f'{" (loaded machine: not a final figure)" if loaded else ""} |')

    core, graph = figures.get('core'), figures.get('graph')
    if core:
        add('`sweep --engine core --workers 2` end to end <= 2 s', f'{core["value"]:.2f} s',
            core['value'] <= 2.0, core)
    if graph:
        add('`sweep` (the graph) end to end <= 5 s', f'{graph["value"]:.2f} s',
            graph['value'] <= 5.0, graph)
        add('graph / core in the same run <= 1.5', f'{graph["ratio_median"]:.2f} (median pair)',
            graph['ratio_median'] <= 1.5, graph)
    ref = figures.get('reference')
    if ref:
        add('>= 100x the per-step reference per case, end to end', f'{ref["value"]:.0f}x',
            ref['value'] >= 100.0, ref)
    bag = figures.get('bag')
    if bag:
        zstd, none = bag['compressions']['zstd'], bag['compressions']['none']
        readers = all(zstd[f'read_{r}_same'] for r in ('mcap', 'rosbags', 'mcap_scan'))
        add("the paper sweep's bag <= 30 MB, read by mcap, rosbags and mcap_scan",
            f'{zstd["size_bytes"] / 1e6:.1f} MB', zstd['size_bytes'] <= 30e6 and readers, bag)
        # against the writer of the day the issue was filed (bench_bag.py); the same recorder
        # uncompressed is in the summary table (its write calls, about 9 ms against 9 ms,
        # differ by the noise: 11,305 appends to a list)
        day = bag['compressions'].get('synchronous')
        if day:
            add("no slower to write than on the issue's day (rosbags' writer in the recording "
                "node's thread, uncompressed): what the recording node waits for",
                f'{zstd["write_calls_s"]:.3f} s in the write calls against '
                f'{day["write_calls_s"]:.3f} s; CPU {zstd["write_cpu_s"]:.2f} against '
                f'{day["write_cpu_s"]:.2f} s (the compression, in the writer thread)',
                zstd['write_calls_s'] <= day['write_calls_s'], bag)
        else:   # a results file from before the baseline was measured
            add('no slower to write than uncompressed (what the recording node waits for)',
                f'{zstd["write_calls_s"]:.3f} s in the write calls against '
                f'{none["write_calls_s"]:.3f} s', zstd['write_calls_s'] <= none['write_calls_s'],
                bag)
    stream = figures.get('stream')
    if stream:
        pop = stream['parts']['default population, one combination']
        add('stream, one process: >= 1,000 steps/s, one configuration over the population '
            '<= 20 min (issue 19)', f'{pop["steps_per_s"]:,} steps/s, {pop["wall_s"]:.0f} s',
            pop['steps_per_s'] >= 1000 and pop['wall_s'] <= 1200, stream)
    scale, memory = figures.get('scale'), figures.get('memory')
    if scale and memory:
        for run in scale['runs']:
            share = run['sims_per_s'] / memory['value']
            add(f'{_sims(scale)} simulations, Parquet, 2 workers, {run["engine"]}: >= 80 % of the '
                'in-memory rate, peak < 2 GB', f'{100 * share:.0f} %, '
                f'{run["peak_tree_rss_mib"]:,.0f} MiB', share >= 0.8
                and run['peak_tree_rss_mib'] < 2048, scale)
    return lines


def render(name: str, figures: dict[str, Any]) -> str:
    """The text of table ``name`` (without its markers)."""
    make = {'summary': _summary, 'startup': _startup, 'targets': _targets}[name]
    return '\n'.join(make(figures)) + '\n'


def _marked(name: str) -> re.Pattern[str]:
    return re.compile(rf'(<!-- bench-results:{name} -->\n)(.*?)(<!-- /bench-results:{name} -->)',
                      re.S)


def updated(text: str, figures: dict[str, Any], names: tuple[str, ...]) -> str:
    """``text`` with the tables ``names`` between their markers written anew."""
    for name in names:
        pattern = _marked(name)
        if not pattern.search(text):
            raise ValueError(f'no <!-- bench-results:{name} --> markers')
        text = pattern.sub(lambda m, n=name: m.group(1) + render(n, figures) + m.group(3),
                           text)
    return text


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--check', action='store_true',
                        help='exit 1 if a table is not what the results file gives')
    parser.add_argument('--results', type=Path, default=RESULTS)
    args = parser.parse_args(argv)
    figures = json.loads(args.results.read_text())['figures']
    stale = []
    for path, names in FILES.items():
        text = path.read_text()
        new = updated(text, figures, names)
        if new != text:
            stale.append(path)
            if not args.check:
                path.write_text(new)
    for path in stale:
        print(f'{path.relative_to(ROOT)}: {"out of date" if args.check else "updated"}',
              file=sys.stderr)
    return 1 if args.check and stale else 0


if __name__ == '__main__':
    raise SystemExit(main())
