# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The paper sweep through the ROS 2 node graph against the core alone, in one run.

Same cases, same grid (SPEC.md section 7), same process:

1. core only: :func:`fcw_ros.core.evaluate.run_sweep` (one process), as it is and with
   the garbage-collector settings the sweep uses (:func:`fcw_ros.sweep.tuned_gc`);
2. core as ``sweep --engine core`` does it: the same plus writing outcomes.csv and
   summary.csv;
3. the graph as ``sweep`` does it (:func:`fcw_ros.sweep.run_graph`): the five nodes under
   one executor, every message through DDS, the evaluator writing outcomes.csv case by case
   and recording every /fcw topic into an MCAP bag (``--no-bag`` leaves the bag out), then
   summary.csv.

It checks that the graph's records equal the core's (exit status 1 if not) and prints wall
seconds, the ratios, and messages per second (five messages per case are published; nine
deliveries per case reach a subscriber, eight without the bag: the evaluator receives the
detections only to record them).

    python bench/bench_graph.py                      # default population (2261 cases)
    python bench/bench_graph.py --n 500 --json out.json
    python bench/bench_graph.py --cases cases.jsonl.gz --profile graph.prof
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys
import tempfile
import time
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fcw_ros.core.evaluate import run_sweep  # noqa: E402
from fcw_ros.core.params import PAPER_GRID  # noqa: E402
from fcw_ros.core.results import summarize, write_outcomes_csv, write_summary_csv  # noqa: E402

PUBLISHED_PER_CASE = 5   # scenario, detections, warnings, brake commands, outcomes
DELIVERED_PER_CASE = 9   # scenario x3, detections x2, warnings x2, commands, outcomes


def _cases(path: str | None, n: int | None) -> tuple[list[Any], str]:
    from fcw_ros.sweep import load_data

    data = load_data(path) if path else load_data()
    if data.errors:
        print(f'{len(data.errors)} bad case(s) skipped', file=sys.stderr)
    cases = data.cases[:n] if n else data.cases
    return cases, data.source


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--cases', help='case file or bag (default: the default population)')
    parser.add_argument('--n', type=int, help='only the first N cases')
    parser.add_argument('--no-bag', action='store_true', help='graph without MCAP recording')
    parser.add_argument('--executor', choices=('events', 'single'), default='events')
    parser.add_argument('--max-in-flight', type=int, default=64)
    parser.add_argument('--json', help='write the figures to this file')
    parser.add_argument('--profile', help='write a cProfile of the graph run to this file')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    t0 = time.perf_counter()
    cases, source = _cases(args.cases, args.n)
    load_s = time.perf_counter() - t0
    n_sims = len(cases) * len(PAPER_GRID)

    from fcw_ros.sweep import run_graph, tuned_gc

    t0 = time.perf_counter()
    cpu0 = time.process_time()
    core = run_sweep(cases, PAPER_GRID)
    core_s = time.perf_counter() - t0
    core_cpu_s = time.process_time() - cpu0
    with tuned_gc():   # the collector settings run_graph and sweep --engine core use
        t0 = time.perf_counter()
        run_sweep(cases, PAPER_GRID)
        core_gc_s = time.perf_counter() - t0

    with tempfile.TemporaryDirectory(prefix='bench_graph_') as tmp:
        out = Path(tmp)
        t0 = time.perf_counter()
        write_outcomes_csv(out / 'core_outcomes.csv', core)
        write_summary_csv(out / 'core_summary.csv', summarize(core))
        core_tables_s = core_s + time.perf_counter() - t0

        profiler = None
        if args.profile:
            import cProfile
            profiler = cProfile.Profile()
            profiler.enable()
        t0 = time.perf_counter()
        cpu0 = time.process_time()
        result = run_graph(cases, PAPER_GRID, source=source,
                           outcomes_csv=out / 'outcomes.csv',
                           bag_path='' if args.no_bag else out / 'bag',
                           max_in_flight=args.max_in_flight, executor=args.executor)
        write_summary_csv(out / 'summary.csv', summarize(result.records))
        graph_s = time.perf_counter() - t0
        graph_cpu_s = time.process_time() - cpu0
        if profiler is not None:
            profiler.disable()
            profiler.dump_stats(args.profile)
        same_records = result.records == core
        same_csv = (out / 'outcomes.csv').read_bytes() == (out / 'core_outcomes.csv').read_bytes()
        bag_mb = (sum(p.stat().st_size for p in (out / 'bag').glob('*')) / 1e6
                  if not args.no_bag else 0.0)

    figures = {
        'source': source,
        'cases': len(cases),
        'simulations': n_sims,
        'load_s': round(load_s, 3),
        'core_only_s': round(core_s, 3),
        'core_only_cpu_s': round(core_cpu_s, 3),
        'core_only_tuned_gc_s': round(core_gc_s, 3),
        'core_with_tables_s': round(core_tables_s, 3),
        'graph_s': round(graph_s, 3),
        'graph_cpu_s': round(graph_cpu_s, 3),
        'ratio_graph_to_core_only': round(graph_s / core_s, 2),
        'ratio_graph_to_core_with_tables': round(graph_s / core_tables_s, 2),
        'ratio_cpu_graph_to_core_only': round(graph_cpu_s / core_cpu_s, 2),
        'graph_cases_per_s': round(len(cases) / graph_s, 1),
        'graph_sims_per_s': round(n_sims / graph_s, 1),
        'messages_published_per_s': round(PUBLISHED_PER_CASE * len(cases) / graph_s, 1),
        'deliveries_per_s': round((DELIVERED_PER_CASE - (1 if args.no_bag else 0))
                                  * len(cases) / graph_s, 1),
        'messages_recorded': result.messages,
        'bag_mb': round(bag_mb, 1),
        'executor': args.executor,
        'max_in_flight': args.max_in_flight,
        'records_equal': same_records,
        'outcomes_csv_identical': same_csv,
        'missing_cases': len(cases) - len(result.finished_ids),
    }
    width = max(len(k) for k in figures)
    for key, value in figures.items():
        print(f'{key:<{width}}  {value}')
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + '\n', encoding='utf-8')
    return 0 if same_records and same_csv and not figures['missing_cases'] else 1


if __name__ == '__main__':
    raise SystemExit(main())
