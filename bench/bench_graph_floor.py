# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""What rclpy alone costs the graph: the paper sweep's own messages through five nodes that
only forward them.

The messages of a bag the sweep recorded (``--bag``; without it ``sweep --out TMP`` runs
the graph once to record one) are read into memory per topic, in case order. Then, as
``sweep`` does, ``--workers`` processes are forked, each with its own graph over one
consecutive share of the cases (DDS discovery off, so that the graphs do not hear each
other). A graph is the sweep's five nodes by name, topics, message types, QoS (reliable,
volatile, the sweep's history depth) and raw subscriptions, under rclpy's EventsExecutor,
the player at most ``--max-in-flight`` cases ahead of the outcomes, but each node does
nothing except publish the next recorded message of its output topic:

- case_player publishes ``/fcw/scenario`` and takes ``/fcw/outcomes`` (flow control);
- sensor: ``/fcw/scenario`` in, ``/fcw/detections`` out on each;
- fcw: the scenario and the detections in, ``/fcw/warnings`` out on each detections;
- driver_model: the scenario and the warnings in, ``/fcw/brake_commands`` out on each
  warnings;
- evaluator: scenario, warnings, brake commands and detections in, ``/fcw/outcomes`` out on
  each brake commands.

These are the sweep's subscriptions (the fcw and driver_model nodes take the scenario too):
five messages published and ten deliveries per case.

No message is encoded, decoded or recorded and no core function runs, so the figure is the
floor that the ROS 2 transport (rclpy, rmw, Fast DDS, the executor's dispatch) sets for the
sweep's traffic: what a graph of the same shape pays on top of its nodes' work. Printed
and in ``--json``: per worker, the time to build its graph (nodes created and matched) and
the time to play (first scenario to last outcome), wall and CPU; the slowest worker's play
per case; and the whole parallel part in the parent (fork to the last worker's end; rclpy and
the message types are imported before the fork, as ``sweep`` does).

    python bench/bench_graph_floor.py                   # records the paper sweep's bag first
    python bench/bench_graph_floor.py --bag sweep_out/bag --repeat 5 --json floor.json
"""

from __future__ import annotations

import argparse
from collections import deque
from collections.abc import Sequence
import json
import multiprocessing
import os
from pathlib import Path
import sys
import tempfile
import time
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench_bag import record_sweep_bag, recorded_messages  # noqa: E402 (beside this file)

from fcw_ros.engines.graph import graph_depth  # noqa: E402
from fcw_ros.io.bag import (  # noqa: E402
    BRAKE_COMMANDS_TOPIC,
    DETECTIONS_TOPIC,
    OUTCOMES_TOPIC,
    SCENARIO_TOPIC,
    WARNINGS_TOPIC,
)

#: The sweep's topics, in the order of the pipeline.
TOPICS = (SCENARIO_TOPIC, DETECTIONS_TOPIC, WARNINGS_TOPIC, BRAKE_COMMANDS_TOPIC,
          OUTCOMES_TOPIC)
Messages = dict[str, list[bytes]]


def read_messages(bag: Path) -> Messages:
    """Every message of the bag's five topics (serialised, as recorded), per topic in the
    order rosbags reads them.

    :raises ValueError: when the topics do not have one message per case each
    """
    messages: Messages = {topic: [] for topic in TOPICS}
    for topic, _, raw in recorded_messages(bag):
        if topic in messages:
            messages[topic].append(raw)
    counts = {topic: len(found) for topic, found in messages.items()}
    if len(set(counts.values())) != 1 or not counts[SCENARIO_TOPIC]:
        raise ValueError(f'{bag}: not one message per case on each topic: {counts}')
    return messages


def _graph(messages: Messages, depth: int, max_in_flight: int) -> dict[str, float]:
    """One worker's forwarding graph over its share of the messages (module doc)."""
    import rclpy  # noqa: PLC0415
    from rclpy.context import Context  # noqa: PLC0415
    from rclpy.experimental import EventsExecutor  # noqa: PLC0415
    from rclpy.node import Node  # noqa: PLC0415
    from rclpy.signals import SignalHandlerOptions  # noqa: PLC0415
    from rclpy.task import Future  # noqa: PLC0415

    from fcw_msgs.msg import (  # noqa: PLC0415
        BrakeCommands,
        Detections,
        Outcomes,
        Scenario,
        Warnings,
    )
    from fcw_ros.nodes.qos import pipeline_qos  # noqa: PLC0415

    types = {SCENARIO_TOPIC: Scenario, DETECTIONS_TOPIC: Detections, WARNINGS_TOPIC: Warnings,
             BRAKE_COMMANDS_TOPIC: BrakeCommands, OUTCOMES_TOPIC: Outcomes}
    n = len(messages[SCENARIO_TOPIC])
    qos = pipeline_qos(depth)
    built0, cpu0 = time.perf_counter(), time.process_time()
    context = Context()
    rclpy.init(context=context, signal_handler_options=SignalHandlerOptions.NO)
    executor = EventsExecutor(context=context)
    finished: Future = Future()

    class Forward(Node):   # one input topic in, the next recorded message of its output out
        def __init__(self, name: str, inputs: Sequence[str], trigger: str, output: str):
            super().__init__(name, context=context)
            self.out = self.create_publisher(types[output], output, qos)
            self.queue = deque(messages[output])
            self.subs = [self.create_subscription(
                types[topic], topic, self.forward if topic == trigger else self.ignore, qos,
                raw=True) for topic in inputs]

        def ignore(self, raw: bytes) -> None:
            pass

        def forward(self, raw: bytes) -> None:
            self.out.publish(self.queue.popleft())

    class Player(Node):
        def __init__(self) -> None:
            super().__init__('case_player', context=context)
            self.out = self.create_publisher(Scenario, SCENARIO_TOPIC, qos)
            self.sub = self.create_subscription(Outcomes, OUTCOMES_TOPIC, self.on_outcome,
                                                qos, raw=True)
            self.published = self.answered = 0

        def fill(self) -> None:
            while self.published < n and self.published - self.answered < max_in_flight:
                self.out.publish(messages[SCENARIO_TOPIC][self.published])
                self.published += 1

        def on_outcome(self, raw: bytes) -> None:
            self.answered += 1
            if self.answered == n:
                finished.set_result(True)
            self.fill()

    nodes = [Forward('evaluator', (SCENARIO_TOPIC, WARNINGS_TOPIC, BRAKE_COMMANDS_TOPIC,
                                   DETECTIONS_TOPIC), BRAKE_COMMANDS_TOPIC, OUTCOMES_TOPIC),
             Forward('driver_model', (SCENARIO_TOPIC, WARNINGS_TOPIC), WARNINGS_TOPIC,
                     BRAKE_COMMANDS_TOPIC),
             Forward('fcw', (SCENARIO_TOPIC, DETECTIONS_TOPIC), DETECTIONS_TOPIC,
                     WARNINGS_TOPIC),
             Forward('sensor', (SCENARIO_TOPIC,), SCENARIO_TOPIC, DETECTIONS_TOPIC)]
    player = Player()
    for node in (*nodes, player):
        executor.add_node(node)
    matched = {player.out: 4, nodes[3].out: 2, nodes[2].out: 2, nodes[1].out: 1,
               nodes[0].out: 1}   # the subscribers of each publisher, as in the sweep
    deadline = time.monotonic() + 30.0
    while any(p.get_subscription_count() < k for p, k in matched.items()):
        if time.monotonic() > deadline:
            raise RuntimeError('the forwarding graph did not match in 30 s')
        executor.spin_once(timeout_sec=0.01)
    build = (time.perf_counter() - built0, time.process_time() - cpu0)
    play0, cpu1 = time.perf_counter(), time.process_time()
    player.fill()
    while not finished.done():
        executor.spin_until_future_complete(finished, timeout_sec=1.0)
        if time.perf_counter() - play0 > 120.0:
            raise RuntimeError(f'only {player.answered} of {n} outcomes in 120 s')
    play = (time.perf_counter() - play0, time.process_time() - cpu1)
    executor.shutdown()
    rclpy.try_shutdown(context=context)
    return {'cases': n, 'build_wall_s': build[0], 'build_cpu_s': build[1],
            'play_wall_s': play[0], 'play_cpu_s': play[1]}


def _worker(messages: Messages, depth: int, max_in_flight: int, conn: Any) -> None:
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'OFF'   # as graph_workers: its graph alone
    try:
        conn.send(_graph(messages, depth, max_in_flight))
    except Exception as exc:  # noqa: BLE001 (reported by the parent)
        conn.send({'error': f'{type(exc).__name__}: {exc}'})
    finally:
        conn.close()


def preload() -> None:
    """rclpy, its EventsExecutor and the message types imported here, before the fork, as
    ``sweep`` imports them before it forks its workers (nothing of ROS is initialised)."""
    import rclpy.experimental  # noqa: F401, PLC0415

    import fcw_msgs.msg  # noqa: F401, PLC0415
    import fcw_ros.nodes.qos  # noqa: F401, PLC0415


def run_once(messages: Messages, workers: int, max_in_flight: int) -> dict[str, Any]:
    """The forwarding graphs of ``workers`` forked processes over consecutive shares."""
    n = len(messages[SCENARIO_TOPIC])
    depth = graph_depth(n, max_in_flight)
    bounds = [(n * k // workers, n * (k + 1) // workers) for k in range(workers)]
    fork = multiprocessing.get_context('fork')
    start = time.perf_counter()
    procs, conns = [], []
    for lo, hi in bounds:
        mine, theirs = fork.Pipe(duplex=False)
        share = {topic: found[lo:hi] for topic, found in messages.items()}
        proc = fork.Process(target=_worker, args=(share, depth, max_in_flight, theirs))
        proc.start()
        theirs.close()
        procs.append(proc)
        conns.append(mine)
    results = [conn.recv() for conn in conns]
    for proc in procs:
        proc.join()
    wall = time.perf_counter() - start
    errors = [r['error'] for r in results if 'error' in r]
    if errors:
        raise RuntimeError('; '.join(errors))
    return {'parallel_wall_s': wall, 'workers': results}


def measure(messages: Messages, *, workers: int, repeat: int,
            max_in_flight: int) -> dict[str, Any]:
    """The minimum over ``repeat`` runs of each figure (module doc)."""
    preload()
    runs = [run_once(messages, workers, max_in_flight) for _ in range(repeat)]
    n = len(messages[SCENARIO_TOPIC])

    def least(key: str) -> float:   # the slowest worker of a run, the best run
        return min(max(w[key] for w in run['workers']) for run in runs)

    play = least('play_wall_s')
    return {'cases': n, 'workers': workers, 'repeat': repeat, 'max_in_flight': max_in_flight,
            'messages_published': len(TOPICS) * n,
            'parallel_wall_s': min(run['parallel_wall_s'] for run in runs),
            'build_wall_s': least('build_wall_s'), 'play_wall_s': play,
            'play_cpu_s': least('play_cpu_s'),
            'play_us_per_case': 1e6 * play / max(w['cases'] for w in runs[0]['workers']),
            'runs': runs}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--bag', type=Path, help="a sweep's bag directory (default: record one)")
    parser.add_argument('--workers', type=int, default=2, help='forked graphs (default: 2, '
                        "the sweep's on 2 cores)")
    parser.add_argument('--repeat', type=int, default=3, help='runs (default: 3)')
    parser.add_argument('--max-in-flight', type=int, default=64)
    parser.add_argument('--json', type=Path, help='also write the figures to this JSON file')
    args = parser.parse_args(argv)
    if args.workers < 1 or args.repeat < 1:
        parser.error('--workers and --repeat must be at least 1')
    with tempfile.TemporaryDirectory() as name:
        bag = args.bag or record_sweep_bag(Path(name))
        messages = read_messages(bag)
    figures = {'source_bag': str(args.bag or 'recorded by sweep (graph)'),
               'load_average_1min': os.getloadavg()[0],
               **measure(messages, workers=args.workers, repeat=args.repeat,
                         max_in_flight=args.max_in_flight)}
    print(f'{figures["cases"]} cases, {figures["messages_published"]} messages, '
          f'{args.workers} workers: play {figures["play_wall_s"]:.3f} s wall '
          f'({figures["play_cpu_s"]:.3f} s CPU, {figures["play_us_per_case"]:.0f} us per case '
          f'of the slowest worker), graph build {figures["build_wall_s"]:.3f} s, fork to '
          f'end {figures["parallel_wall_s"]:.3f} s (min of {args.repeat})')
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2) + '\n', encoding='utf-8')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
