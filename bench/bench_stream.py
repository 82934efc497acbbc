# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Benchmark of the closed-loop stream engine (``sweep --engine stream``, SPEC-stream).

End to end through :class:`fcw_ros.engines.stream.StreamEngine` (our own stream nodes, no
recording): steps per second of the lockstep loop, CPU per step, and where the CPU goes (a
second pass over the first ``--profile-cases`` cases of the sample, each node's step
function timed with the thread's CPU clock), for

- the 50-case paper-population sample bag (bags/paper_sample.mcap) at one combination and
  over the paper grid (36 combinations; the runs share their steps up to each one's first
  brake request);
- the default population (``fcw_ros.data``, 2261 cases, about 1.2 million steps) at one
  combination;
- ``--dds N``: the first N cases of the sample over DDS in one process;
- ``--processes N``: the first N cases of the sample with the five nodes as separate
  processes (four ``stream_node`` processes and this one as the player, docs/stream.md 14):
  steps/s, and the CPU of all five processes per step.

Every result is checked against ``--engine core`` (the records must be equal; exit status
1 if not).

    python bench/bench_stream.py                       # everything above
    python bench/bench_stream.py --no-grid --dds 0     # the whole population, one combination
    python bench/bench_stream.py --no-grid --dds 0 --processes 0 --population-cases 300
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fcw_ros.core.evaluate import run_sweep  # noqa: E402
from fcw_ros.core.params import PAPER_GRID, ParamGrid  # noqa: E402
from fcw_ros.engines import Job  # noqa: E402
from fcw_ros.engines.stream import StreamEngine  # noqa: E402
from fcw_ros.io.bag import read_scenarios  # noqa: E402

ONE = ParamGrid(fovs_deg=(50.0,), triggers_s=(2.0,), reactions_s=(0.9,))
NODES = ('sensor', 'fcw', 'driver_model', 'evaluator')


def _timed_parts() -> dict[str, tuple[Any, str]]:
    """What the breakdown times: label -> (owner, attribute) of a function that runs inside
    no other of them (the stages and the evaluator are called by the bus, not by each other;
    the core functions of the sensor and the vehicle state inside their callers, subtracted
    from them)."""
    from fcw_ros.nodes.stream import stages  # noqa: PLC0415
    from fcw_ros.nodes.stream.evaluator import StreamEvaluator  # noqa: PLC0415
    from fcw_ros.nodes.stream.player import StreamPlayer, VehicleModel  # noqa: PLC0415

    return {'player: step messages': (StreamPlayer, 'publish_step'),
            'player: vehicle model (the car and road user of the step)': (VehicleModel, 'state'),
            'sensor: core sight_lines_from': (stages, 'sight_lines_from'),
            'sensor: core detections_at': (stages, 'detections_at'),
            'sensor: the stage (inputs, confirmation, answer message)': (
                stages.SensorStage, '_step'),
            'fcw stage': (stages.FcwStage, '_step'),
            'driver_model stage': (stages.DriverStage, '_step'),
            'evaluator': (StreamEvaluator, '_step')}


def _run(cases: list[Any], grid: ParamGrid, transport: str = 'auto') -> dict[str, Any]:
    cpu0, wall0 = time.process_time(), time.perf_counter()
    result = StreamEngine(transport=transport).run(Job(cases, grid), None)
    cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
    equal = result.records == run_sweep(cases, grid)
    return {'cases': len(cases), 'combinations': len(grid), 'steps': result.steps,
            'wall_s': round(wall, 2), 'cpu_s': round(cpu, 2),
            'steps_per_s': round(result.steps / wall), 'cpu_us_per_step':
            round(1e6 * cpu / max(1, result.steps), 1), 'equal_to_core': equal,
            'transport': transport}


def _cpu_of(pids: list[int]) -> float:
    """CPU seconds (user + system) the processes have used so far (Linux /proc)."""
    ticks = os.sysconf('SC_CLK_TCK')
    total = 0
    for pid in pids:
        fields = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
        total += int(fields[11]) + int(fields[12])   # utime, stime (fields 14, 15)
    return total / ticks


def _stop(nodes: list[subprocess.Popen[str]]) -> None:
    """End the node processes: SIGTERM (which they take as SIGINT; a process a shell started
    in the background, as ``cmd &`` in a script, inherits SIGINT ignored and keeps it so, as
    POSIX intends), SIGKILL for one still running 30 s later."""
    for node in nodes:
        node.send_signal(signal.SIGTERM)
    for node in nodes:
        try:
            node.communicate(timeout=30)
        except subprocess.TimeoutExpired:
            node.kill()
            node.communicate()


def _processes(cases: list[Any]) -> dict[str, Any]:
    """The five nodes as separate processes: four ``stream_node`` processes at ONE's grid
    point, this process the player (``--external sensor,fcw,driver_model,evaluator``)."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        p for p in (str(ROOT), os.environ.get('PYTHONPATH')) if p))
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    params = ['--ros-args', '-p', 'fov_deg:=50.0', '-p', 'trigger_ttc_s:=2.0', '-p',
              'reaction_s:=0.9']
    nodes = [subprocess.Popen([sys.executable, '-m', 'fcw_ros.nodes.stream.node', stage,
                               *params], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.STDOUT, text=True) for stage in NODES]
    try:
        for node in nodes:   # started: each logs a line once it answers
            assert node.stdout is not None
            node.stdout.readline()
        pids = [node.pid for node in nodes]
        nodes0 = _cpu_of(pids)
        cpu0, wall0 = time.process_time(), time.perf_counter()
        result = StreamEngine(external=NODES).run(Job(cases, ONE), None)
        cpu, wall = time.process_time() - cpu0, time.perf_counter() - wall0
        nodes_cpu = _cpu_of(pids) - nodes0
    finally:
        _stop(nodes)
    return {'cases': len(cases), 'combinations': 1, 'steps': result.steps,
            'wall_s': round(wall, 2), 'player_cpu_s': round(cpu, 2),
            'nodes_cpu_s': round(nodes_cpu, 2), 'steps_per_s': round(result.steps / wall),
            'cpu_us_per_step': round(1e6 * (cpu + nodes_cpu) / max(1, result.steps), 1),
            'equal_to_core': result.records == run_sweep(cases, ONE),
            'transport': 'dds, five processes',
            'note': 'from the sweep start (the wait for the nodes to match included), the '
                    'nodes started before; CPU of all five processes in that time'}


def _breakdown(cases: list[Any], grid: ParamGrid) -> dict[str, float]:
    """CPU per step (us) of each part of the loop: each function of :func:`_timed_parts`
    wrapped with the thread's CPU clock (about 1 us of its own per call, in the figures),
    the parts inside another taken out of it; what is left of the run's CPU is the direct
    transport, the joins by stamp and the loop."""
    spent: dict[str, int] = {}
    saved = []

    def timed(label: str, function: Any) -> Any:
        clock = time.thread_time_ns

        def wrapper(*args: Any, **kwargs: Any) -> Any:
            start = clock()
            try:
                return function(*args, **kwargs)
            finally:
                spent[label] = spent.get(label, 0) + clock() - start
        return wrapper

    for label, (owner, name) in _timed_parts().items():
        function = getattr(owner, name)
        saved.append((owner, name, function))
        setattr(owner, name, timed(label, function))
    try:
        cpu0 = time.thread_time_ns()
        result = StreamEngine().run(Job(cases, grid), None)
        total = time.thread_time_ns() - cpu0
    finally:
        for owner, name, function in saved:
            setattr(owner, name, function)
    steps = max(1, result.steps)
    inner = {'player: step messages': 'player: vehicle model (the car and road user of the step)',
             'sensor: the stage (inputs, confirmation, answer message)': (
                 'sensor: core sight_lines_from', 'sensor: core detections_at')}
    for outer, parts in inner.items():
        for part in (parts,) if isinstance(parts, str) else parts:
            spent[outer] = spent.get(outer, 0) - spent.get(part, 0)
    out = {label: round(spent.get(label, 0) / 1e3 / steps, 1) for label in _timed_parts()}
    out['transport, joins by stamp and the loop (the rest)'] = round(
        total / 1e3 / steps - sum(out.values()), 1)
    out['total'] = round(total / 1e3 / steps, 1)
    out['steps'] = result.steps
    return out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--population-cases', type=int, default=None, metavar='N',
                        help='first N cases of the default population (default: all 2261)')
    parser.add_argument('--no-population', action='store_true')
    parser.add_argument('--no-grid', action='store_true', help='skip the paper grid')
    parser.add_argument('--dds', type=int, default=5, metavar='N',
                        help='cases of the sample over DDS in one process (0: skip)')
    parser.add_argument('--processes', type=int, default=5, metavar='N',
                        help='cases of the sample with the five nodes as separate processes '
                        '(0: skip)')
    parser.add_argument('--profile-cases', type=int, default=20, metavar='N',
                        help='cases of the sample the CPU per step is broken down on')
    parser.add_argument('--json', metavar='FILE')
    args = parser.parse_args()
    sample = list(read_scenarios(ROOT / 'bags' / 'paper_sample.mcap').cases)
    figures: dict[str, Any] = {'load_average_before': os.getloadavg()}
    figures['sample, one combination'] = _run(sample, ONE)
    print(json.dumps(figures, indent=1), flush=True)
    if not args.no_grid:
        figures['sample, paper grid'] = _run(sample, PAPER_GRID)
    if args.dds:
        figures['sample, one combination, DDS'] = _run(sample[:args.dds], ONE, 'dds')
    if args.processes:
        figures['sample, one combination, five processes'] = _processes(
            sample[:args.processes])
    figures['CPU per step (us) by part, one combination'] = _breakdown(
        sample[:args.profile_cases], ONE)
    print(json.dumps(figures, indent=1), flush=True)
    if not args.no_population:
        from fcw_ros.data.generate import iter_cases  # noqa: PLC0415

        population = list(iter_cases('paper', args.population_cases))
        figures['default population, one combination'] = _run(population, ONE)
    figures['load_average_after'] = os.getloadavg()
    print(json.dumps(figures, indent=1))
    if args.json:
        Path(args.json).write_text(json.dumps(figures, indent=1) + '\n')
    bad = [k for k, v in figures.items() if isinstance(v, dict) and v.get('equal_to_core') is
           False]
    return 1 if bad else 0


if __name__ == '__main__':
    raise SystemExit(main())
