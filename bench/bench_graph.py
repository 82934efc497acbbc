# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The paper sweep through the ROS 2 node graph against the core alone, in one run.

Same cases, same grid (SPEC.md section 7), same process, loaded once. Each repetition runs,
one after the other:

1. ``sweep --engine core`` end to end minus loading (:func:`fcw_ros.app.sweep.execute`): the
   chunked evaluation of the core CLI writing outcomes.csv, then summary.csv, run.json,
   errors.txt and table1.txt. This is the reference of the ratios.
2. ``sweep --workers 1`` (the graph in this process) end to end minus loading, the same
   files plus the MCAP bag of every /fcw topic: case_player, sensor, fcw, driver_model and
   evaluator under one executor, every message through DDS. (``sweep`` itself runs one
   such graph per core: run_bench.py's ``graph`` figure.)
3. the same graph with ``--no-bag``.

and, for information, :func:`fcw_ros.core.evaluate.run_sweep` alone (no file written).
The order of the three runs turns from one repetition to the next. It checks that they
wrote byte-identical outcomes.csv and summary.csv (exit status 1 if not, or if an outcome
is missing) and prints, as min / median over the repetitions: wall and CPU seconds, the
ratios graph / core of each repetition (the runs of one repetition share the machine's
state), the ratios of the minimum times, cases/s, and messages per second (five messages
per case are published and ten deliveries per case reach a subscriber, with or without the
bag: the evaluator always subscribes to the detections, which it only records).

    python bench/bench_graph.py                      # default population (2261 cases), 3 reps
    python bench/bench_graph.py --n 500 --reps 1 --json out.json
    python bench/bench_graph.py --profile graph.prof # cProfile of one graph run (with bag)
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
import cProfile
import json
import os
from pathlib import Path
import statistics
import sys
import tempfile
import time
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fcw_ros.app import sweep
from fcw_ros.core.evaluate import run_sweep

PUBLISHED_PER_CASE = 5   # scenario, detections, warnings, brake commands, outcomes
DELIVERED_PER_CASE = 10  # scenario x4, detections x2, warnings x2, commands, outcomes
TARGET_RATIO = 2.5
TARGET_GRAPH_S = 10.0


def _timed(run: Callable[[], Any]) -> tuple[float, float, Any]:
    wall0, cpu0 = time.perf_counter(), time.process_time()
    value = run()
    return time.perf_counter() - wall0, time.process_time() - cpu0, value


def _stats(values: list[float]) -> dict[str, float]:
    return {'min': round(min(values), 3), 'median': round(statistics.median(values), 3)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--cases', help='case file or bag (default: the default population)')
    parser.add_argument('--n', type=int, help='only the first N cases')
    parser.add_argument('--reps', type=int, default=3, help='repetitions (default: 3)')
    parser.add_argument('--executor', choices=('events', 'single'), default='events')
    parser.add_argument('--max-in-flight', type=int, default=64)
    parser.add_argument('--json', help='write the figures to this file')
    parser.add_argument('--profile', help='write a cProfile of one graph run to this file')
    args = parser.parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')

    common = ['--quiet']
    if args.cases:
        common += ['--cases', args.cases]
    t0 = time.perf_counter()
    data, grid, _ = sweep.prepare(sweep.parse_args(common))   # loaded (and classified) once
    load_s = time.perf_counter() - t0
    if args.n:
        data.cases = data.cases[:args.n]
    n_cases = len(data.cases)
    n_sims = n_cases * len(grid)
    # the graph in this process (its CPU is this process's): --workers 1
    graph_args = ['--executor', args.executor, '--max-in-flight', str(args.max_in_flight),
                  '--workers', '1']
    engines = {
        'core': ['--engine', 'core'],
        'graph': ['--engine', 'graph', *graph_args],
        'graph_no_bag': ['--engine', 'graph', '--no-bag', *graph_args],
    }
    wall: dict[str, list[float]] = {name: [] for name in (*engines, 'run_sweep')}
    cpu: dict[str, list[float]] = {name: [] for name in (*engines, 'run_sweep')}
    identical = True
    missing = 0
    messages = 0
    bag_mb = 0.0
    with tempfile.TemporaryDirectory(prefix='bench_graph_') as tmp:
        names = list(engines)
        for rep in range(args.reps):
            outputs = {}
            # rotate the order from one repetition to the next (no engine always first)
            for name in names[rep % 3:] + names[:rep % 3]:
                extra = engines[name]
                out = Path(tmp) / f'{name}_{rep}'
                run_args = sweep.parse_args([*common, '--out', str(out), *extra])
                seconds, cpu_s, code = _timed(
                    lambda run_args=run_args: sweep.execute(run_args, data, grid))
                wall[name].append(seconds)
                cpu[name].append(cpu_s)
                info = json.loads((out / 'run.json').read_text())
                missing = max(missing, info['counts']['missing'])
                if code != 0:
                    print(f'{name}: exit status {code}', file=sys.stderr)
                    missing = max(missing, 1)
                if name == 'graph':
                    messages = info['counts']['messages_recorded']
                    bag_mb = sum(p.stat().st_size for p in (out / 'bag').glob('*')) / 1e6
                outputs[name] = [(out / f).read_bytes() for f in ('outcomes.csv',
                                                                  'summary.csv')]
            identical &= outputs['graph'] == outputs['core'] == outputs['graph_no_bag']
            seconds, cpu_s, _ = _timed(lambda: run_sweep(data.cases, grid))
            wall['run_sweep'].append(seconds)
            cpu['run_sweep'].append(cpu_s)
            print(f'rep {rep + 1}: ' + ', '.join(f'{k} {v[-1]:.2f} s' for k, v in wall.items()),
                  file=sys.stderr)
        if args.profile:
            run_args = sweep.parse_args([*common, '--out', str(Path(tmp) / 'profiled'),
                                         *engines['graph']])
            profiler = cProfile.Profile()
            profiler.runcall(sweep.execute, run_args, data, grid)
            profiler.dump_stats(args.profile)

    def ratios(numerator: str, denominator: str, table: dict[str, list[float]]) -> list[float]:
        return [a / b for a, b in zip(table[numerator], table[denominator], strict=True)]

    graph_ratio = ratios('graph', 'core', wall)
    no_bag_ratio = ratios('graph_no_bag', 'core', wall)
    median_graph = statistics.median(wall['graph'])
    figures: dict[str, Any] = {
        'source': data.source,
        'cases': n_cases,
        'simulations': n_sims,
        'repetitions': args.reps,
        'load_s': round(load_s, 3),
        **{f'{name}_s': _stats(values) for name, values in wall.items()},
        **{f'{name}_cpu_s': _stats(values) for name, values in cpu.items()},
        'ratio_graph_to_core': _stats(graph_ratio),
        'ratio_graph_no_bag_to_core': _stats(no_bag_ratio),
        'ratio_of_min_times_graph_to_core': round(min(wall['graph']) / min(wall['core']), 3),
        'ratio_of_min_times_graph_no_bag_to_core': round(
            min(wall['graph_no_bag']) / min(wall['core']), 3),
        'ratio_cpu_graph_to_core': _stats(ratios('graph', 'core', cpu)),
        'ratio_cpu_graph_no_bag_to_core': _stats(ratios('graph_no_bag', 'core', cpu)),
        'ratio_graph_to_run_sweep': _stats(ratios('graph', 'run_sweep', wall)),
        'graph_cases_per_s': round(n_cases / median_graph, 1),
        'graph_sims_per_s': round(n_sims / median_graph, 1),
        'messages_published_per_s': round(PUBLISHED_PER_CASE * n_cases / median_graph, 1),
        'deliveries_per_s': round(DELIVERED_PER_CASE * n_cases / median_graph, 1),
        'messages_recorded': messages,
        'bag_mb': round(bag_mb, 1),
        'executor': args.executor,
        'max_in_flight': args.max_in_flight,
        'tables_identical': identical,
        'missing_cases': missing,
        'target_graph_s_met': median_graph <= TARGET_GRAPH_S,
        # the target on the median of the per-repetition ratios
        'target_ratio_met_with_bag': statistics.median(graph_ratio) <= TARGET_RATIO,
        'target_ratio_met_without_bag': statistics.median(no_bag_ratio) <= TARGET_RATIO,
    }
    width = max(len(k) for k in figures)
    for key, value in figures.items():
        shown = (' / '.join(f'{v}' for v in value.values()) + '  (min / median)'
                 if isinstance(value, dict) else value)
        print(f'{key:<{width}}  {shown}')
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=2) + '\n', encoding='utf-8')
    return 0 if identical and not missing else 1


if __name__ == '__main__':
    raise SystemExit(main())
