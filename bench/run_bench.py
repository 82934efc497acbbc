# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``make bench``: the figures users wait for, measured end to end, into one results file.

Every figure is measured on the default population (2261 cases x the paper grid's 36
combinations = 81,396 simulations) by a command in a fresh process, and recorded in
``bench/results/latest.json`` with that command, the commit (and whether the tree had
uncommitted changes), the date, the machine and the load average before and after it.
``python bench/tables.py`` then writes the performance tables of README.md and
bench/README.md from that file, so a table always shows what the file holds.

Figures (``--only`` picks some; the others keep their earlier entry, with its own commit):

- ``core``: ``sweep --engine core --workers 2`` end to end (process start to exit), min
  over ``--repeat`` runs, CPU of the process tree beside it;
- ``graph``: ``sweep`` (the node graph, with its MCAP bag), the same way, each run right
  after a core run; the ratio graph / core of each pair;
- ``core_cli``: ``python -m fcw_ros.core --cases STORE --workers 2`` on the same cases;
- ``reference``: ``bench/bench_reference.py`` (the per-step reference per case, end to end)
  against the core run's wall time per case;
- ``bag``: ``bench/bench_bag.py`` on the graph run's bag (size, write time, three readers);
- ``floor``: ``bench/bench_graph_floor.py`` on the graph run's bag: its messages through
  forked graphs of nodes that only forward them (what rclpy and DDS alone cost the graph;
  the tables show the core run with only its build and play added);
- ``startup``: ``bench/bench_startup.py`` (each executable's import);
- ``memory``: ``bench/bench_core.py --population paper --workers 2``: the paper sweep in
  memory (``run_sweep``, no file), the rate the large runs are compared with;
- ``models``: ``bench/bench_models.py --workers 2``: the paper profile, the lognormal
  reaction (exact integration), the estimated TTC and the looming driver (deterministic and
  Monte Carlo) on the core, loading excluded;
- ``report``: ``bench/bench_report.py``: the ``report`` executable end to end, with and
  without its intervals;
- ``loading``: ``bench/bench_scale.py --loading``: the 2261 cases from the case store,
  through ``read_cases``, and from gzip JSON Lines;
- ``scale``: ``bench/bench_scale.py --sims 10000000 --engines core dask --workers 2``, with
  ``memory`` measured again just before it (the rate it is compared with, in the same
  window); about 10 minutes on an idle machine, so only when asked: ``--only scale``;
- ``stream``: ``bench/bench_stream.py --no-grid --dds 0 --processes 5``: the closed-loop
  stream (issue 19) in one process on the 50-case sample and on the whole default population
  at one combination (about 1.2 million steps; the value is its steps/s), and the five nodes
  as separate processes on 5 sample cases (several minutes; only when asked:
  ``--only stream``).

Each entry records how long its measurement took (``elapsed_s``); the run prints it per
figure and in all (``make bench``: about 6 minutes on the idle 2-core machine without
``scale`` and ``stream``).

    python bench/run_bench.py                     # every figure but scale, 3 runs each
    python bench/run_bench.py --only core graph --repeat 5
    python bench/tables.py                        # then: the tables from the results
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
from pathlib import Path
import platform
import resource
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / 'bench' / 'results' / 'latest.json'
FIGURES = ('core', 'graph', 'core_cli', 'reference', 'bag', 'floor', 'startup', 'memory', 'models',
           'report', 'loading', 'scale', 'stream')
DEFAULT = tuple(f for f in FIGURES if f not in ('scale', 'stream'))
N_CASES = 2261
#: simulations of the scale figure (issue 21: 10^7)
SCALE_SIMS = 10_000_000


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env['PYTHONPATH'] = os.pathsep.join(p for p in (str(ROOT), env.get('PYTHONPATH')) if p)
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return env


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _run(argv: list[str]) -> tuple[float, float]:
    """Wall and CPU (the whole process tree) of one command."""
    cpu0, wall0 = _children_cpu(), time.perf_counter()
    subprocess.run(argv, check=True, env=_env(), cwd=ROOT, stdout=subprocess.DEVNULL)
    return time.perf_counter() - wall0, _children_cpu() - cpu0


def _shown(argv: list[str]) -> str:
    """The command as a user types it (the interpreter as ``python``, temp dirs as OUT)."""
    words = ['python' if a == sys.executable else a for a in argv]
    return shlex.join(words).replace(tempfile.gettempdir(), '/tmp')


def compile_bytecode() -> None:
    """The package's modules compiled to ``__pycache__`` before anything is timed, as a
    wheel install (and ``tools/install_package.py``) leaves them: the figures are those of
    an installed package, not of its first import after an edit (Python does not write
    bytecode at all under ``PYTHONDONTWRITEBYTECODE``; compiling is about 0.45 s of
    ``sweep``'s start-up on the 2-core machine)."""
    subprocess.run([sys.executable, '-m', 'compileall', '-q', '-j', '0', 'fcw_ros'],
                   check=True, cwd=ROOT, stdout=subprocess.DEVNULL)


#: when the measurement under way started (set by :func:`_load`, read by :func:`_entry`)
_STARTED = [time.perf_counter()]


def _load() -> float:
    """The 1-minute load average, taken as a measurement starts."""
    _STARTED[0] = time.perf_counter()
    return os.getloadavg()[0]


def _entry(value: Any, command: str, load_before: float, **extra: Any) -> dict[str, Any]:
    return {'value': value, 'command': command, 'load_before': round(load_before, 2),
            'load_after': round(os.getloadavg()[0], 2), 'measured': _now(),
            'elapsed_s': round(time.perf_counter() - _STARTED[0], 1), **extra}


def _now() -> str:
    return datetime.datetime.now(datetime.UTC).isoformat(timespec='seconds')


def _sweep(out: Path, *args: str) -> list[str]:
    return [sys.executable, '-m', 'fcw_ros.app.sweep', '--out', str(out), '--quiet', *args]


def measure_sweeps(repeat: int, tmp: Path, wanted: set[str]) -> dict[str, Any]:
    """core and graph end to end, in pairs; core_cli on the same cases."""
    out: dict[str, Any] = {}
    from fcw_ros.app.loading import load_data  # noqa: PLC0415

    # the default population is generated and cached on first use (~/.cache/fcw_ros):
    # built before anything is timed, as every run after a user's first one finds it (on a
    # fresh machine the first core run of a pair otherwise paid about 15 s for it)
    store = load_data(None, None).path
    core_cmd = _sweep(tmp / 'core', '--engine', 'core', '--workers', '2')
    graph_cmd = _sweep(tmp / 'graph')
    load = _load()
    core: list[tuple[float, float]] = []
    graph: list[tuple[float, float]] = []
    for _ in range(repeat):
        core.append(_run(core_cmd))
        if 'graph' in wanted:
            graph.append(_run(graph_cmd))
    best = min(core)
    out['core'] = _entry(best[0], _shown(core_cmd).replace(str(tmp), 'OUT'), load,
                         unit='s', cpu_s=best[1], runs=len(core),
                         median_s=statistics.median(w for w, _ in core),
                         per_case_ms=best[0] / N_CASES * 1e3)
    if graph:
        ratios = [g[0] / c[0] for c, g in zip(core, graph, strict=True)]
        best_graph = min(graph)
        bag = tmp / 'graph' / 'bag'
        out['graph'] = _entry(best_graph[0], _shown(graph_cmd).replace(str(tmp), 'OUT'), load,
                              unit='s', cpu_s=best_graph[1], runs=len(graph),
                              median_s=statistics.median(w for w, _ in graph),
                              ratio_min=min(ratios), ratio_median=statistics.median(ratios),
                              ratio_of_minima=best_graph[0] / best[0],
                              bag_bytes=sum(p.stat().st_size for p in bag.glob('*.mcap')))
    if 'core_cli' in wanted:
        cli_cmd = [sys.executable, '-m', 'fcw_ros.core', '--cases', str(store), '--out',
                   str(tmp / 'cli'), '--workers', '2', '--quiet']
        load = _load()
        runs = [_run(cli_cmd) for _ in range(repeat)]
        out['core_cli'] = _entry(min(runs)[0], _shown(cli_cmd).replace(str(tmp), 'OUT')
                                 .replace(str(store), 'STORE'), load, unit='s',
                                 cpu_s=min(runs)[1], runs=len(runs), store=str(store))
    return out


def _json_of(argv: list[str], tmp: Path, name: str) -> dict[str, Any]:
    target = tmp / f'{name}.json'
    subprocess.run([*argv, '--json', str(target)], check=True, env=_env(), cwd=ROOT,
                   stdout=subprocess.DEVNULL)
    return json.loads(target.read_text())  # type: ignore[no-any-return]


def measure(wanted: set[str], repeat: int, scale_sims: int = SCALE_SIMS) -> dict[str, Any]:
    """The wanted figures (see the module docstring)."""
    figures: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        if wanted & {'core', 'graph', 'core_cli', 'reference', 'bag', 'floor'}:
            figures.update(measure_sweeps(repeat, tmp, wanted | {'core'}))
        if 'reference' in wanted:
            argv = [sys.executable, 'bench/bench_reference.py', '--cases', '100']
            load = _load()
            ref = _json_of(argv, tmp, 'reference')
            core_ms = figures['core']['per_case_ms']
            figures['reference'] = _entry(
                ref['reference_s_per_case'] * 1e3 / core_ms, _shown(argv), load, unit='x',
                reference_ms_per_case=ref['reference_s_per_case'] * 1e3,
                reference_sims_per_s=ref['reference_sims_per_s'],
                reference_cases=ref['reference_cases'], core_ms_per_case=core_ms,
                core_command=figures['core']['command'])
        if 'bag' in wanted and (tmp / 'graph' / 'bag').exists():
            argv = [sys.executable, 'bench/bench_bag.py', '--bag', str(tmp / 'graph' / 'bag'),
                    '--repeat', str(repeat)]
            load = _load()
            bag = _json_of(argv, tmp, 'bag')['compressions']
            figures['bag'] = _entry(bag['zstd']['size_bytes'] / 1e6,
                                    _shown(argv).replace(str(tmp), 'OUT'), load, unit='MB',
                                    compressions=bag)
        if 'floor' in wanted and (tmp / 'graph' / 'bag').exists():
            argv = [sys.executable, 'bench/bench_graph_floor.py', '--bag',
                    str(tmp / 'graph' / 'bag'), '--repeat', str(repeat)]
            load = _load()
            floor = _json_of(argv, tmp, 'floor')
            del floor['runs']
            core_s = figures['core']['value'] if 'core' in figures else None
            figures['floor'] = _entry(floor['play_wall_s'],
                                      _shown(argv).replace(str(tmp), 'OUT'), load, unit='s',
                                      core_s=core_s, **floor)
        if 'startup' in wanted:
            argv = [sys.executable, 'bench/bench_startup.py', '--repeat', str(repeat)]
            load = _load()
            startup = _json_of(argv, tmp, 'startup')
            figures['startup'] = _entry(
                max(r['import_wall_s'] for r in startup['executables'].values()),
                _shown(argv), load, unit='s', **startup)
        if 'memory' in wanted:
            argv = [sys.executable, 'bench/bench_core.py', '--population', 'paper',
                    '--ref-cases', '10', '--workers', '2']
            load = _load()
            core = _json_of(argv, tmp, 'memory')
            figures['memory'] = _entry(core['core_sims_per_s'], _shown(argv), load,
                                       unit='sims/s', simulations=core['simulations'],
                                       wall_s=core['core_sweep_s'])
        if 'models' in wanted:
            argv = [sys.executable, 'bench/bench_models.py', '--workers', '2', '--only',
                    *MODEL_RUNS]
            load = _load()
            models = _json_of(argv, tmp, 'models')
            figures['models'] = _entry(models['paper']['seconds'], _shown(argv), load,
                                       unit='s', **models)
        if 'report' in wanted:
            argv = [sys.executable, 'bench/bench_report.py', '--repeat',
                    str(min(repeat, 2))]
            load = _load()
            report = _json_of(argv, tmp, 'report')
            figures['report'] = _entry(report['report_s']['full']['min'], _shown(argv), load,
                                       unit='s', **report)
        if 'loading' in wanted:
            argv = [sys.executable, 'bench/bench_scale.py', '--loading']
            load = _load()
            loading = _json_of(argv, tmp, 'loading')
            figures['loading'] = _entry(
                loading['seconds']['store (io.store.load_store)']['min'], _shown(argv), load,
                unit='s', **loading)
        if 'scale' in wanted:
            argv = [sys.executable, 'bench/bench_scale.py', '--sims', str(scale_sims),
                    '--engines', 'core', 'dask', '--workers', '2']
            load = _load()
            scale = _json_of(argv, tmp, 'scale')
            figures['scale'] = _entry(None, _shown(argv), load, unit='', runs=scale)
        if 'stream' in wanted:
            argv = [sys.executable, 'bench/bench_stream.py', '--no-grid', '--dds', '0',
                    '--processes', '5']
            load = _load()
            stream = _json_of(argv, tmp, 'stream')
            population = stream['default population, one combination']
            figures['stream'] = _entry(population['steps_per_s'], _shown(argv), load,
                                       unit='steps/s', parts=stream)
    return figures


#: the runs of bench_models.py in the results file (its figures of README.md)
MODEL_RUNS = ('paper', 'lognormal', 'estimated', 'looming', 'looming_mc')


def _commit() -> dict[str, Any]:
    def git(*args: str) -> str:
        return subprocess.run(['git', *args], cwd=ROOT, capture_output=True, text=True,
                              check=False).stdout.strip()
    # the commit of the code measured: the last one that changed the package (the results
    # file itself is committed after it), and whether the package had changes beside it
    return {'commit': git('log', '-1', '--format=%h', '--abbrev=12', '--', 'fcw_ros'),
            'head': git('rev-parse', '--short=12', 'HEAD'),
            'dirty': bool(git('status', '--porcelain', '--untracked-files=no', '--',
                              'fcw_ros'))}


def _machine() -> dict[str, Any]:
    model = ''
    try:
        for line in Path('/proc/cpuinfo').read_text().splitlines():
            if line.startswith('model name'):
                model = line.split(':', 1)[1].strip()
                break
    except OSError:
        pass
    pages = os.sysconf('SC_PHYS_PAGES') * os.sysconf('SC_PAGE_SIZE')
    return {'cpu': model, 'cores': os.cpu_count(), 'memory_gib': round(pages / 2**30, 1),
            'python': platform.python_version(), 'system': platform.system()}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--only', nargs='+', choices=FIGURES, default=list(DEFAULT),
                        help='figures to measure (default: all but scale and stream)')
    parser.add_argument('--repeat', type=int, default=3, help='runs per figure (default 3)')
    parser.add_argument('--scale-sims', type=int, default=SCALE_SIMS,
                        help='simulations of the scale figure (default 10^7; e.g. 1000000 '
                             'for a quicker check, recorded as such)')
    parser.add_argument('--results', type=Path, default=RESULTS,
                        help='results file (default: bench/results/latest.json)')
    args = parser.parse_args(argv)
    old = json.loads(args.results.read_text()) if args.results.exists() else {}
    stamp = {**_commit(), 'date': _now(), 'machine': _machine()}
    figures = dict(old.get('figures', {}))
    compile_bytecode()
    wanted = set(args.only) | ({'memory'} if 'scale' in args.only else set())
    started = time.perf_counter()
    for key, entry in measure(wanted, args.repeat, args.scale_sims).items():
        figures[key] = {**entry, **stamp}
    total_s = time.perf_counter() - started
    args.results.parent.mkdir(parents=True, exist_ok=True)
    args.results.write_text(json.dumps({'figures': figures}, indent=2, sort_keys=True) + '\n')
    for key in FIGURES:
        entry = figures.get(key)
        if key in wanted and entry is not None:
            took = f', took {entry["elapsed_s"]:.0f} s' if 'elapsed_s' in entry else ''
            print(f'{key}: {entry["value"]} {entry.get("unit", "")} (load {entry["load_before"]}'
                  f' -> {entry["load_after"]}{took}): {entry["command"]}')
    print(f'written: {args.results} (measuring took {total_s / 60:.1f} min); '
          'python bench/tables.py updates the tables')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
