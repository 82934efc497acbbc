# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The MCAP bag of the paper sweep: its size and the time to write and read it, per chunk
compression.

The messages of a bag the sweep recorded (``--bag``; without it ``sweep --out TMP`` runs
the graph once to record one) are read into memory, then written again through
:class:`fcw_ros.io.bag.BagRecorder` as the evaluator writes them (same topics, same
timestamps, one ``write`` per message, then ``close``: summary, metadata.yaml and the
chunk CRCs), once per compression and repetition in turn; the figures are the minimum
wall and CPU time over the repetitions, and the time spent in the ``write`` calls alone
(what the recording node waits for: the writer thread does the rest beside it).

Beside them, as the baseline of "no slower to write than today" (issue 21), the writer the
recording node had on the day the issue was filed (before ab0f3b5): rosbags'
``rosbag2.Writer`` uncompressed, its ``write`` called for every message in the recording
node's own thread, then ``close`` and, as that recorder's ``close`` did, the chunk CRCs by
:func:`fcw_ros.io.mcap_scan.add_chunk_crcs` reading the chunks back (``synchronous``). Each
written bag is then read back whole by the ``mcap`` library
(``make_reader(...).iter_messages()``), by ``rosbags`` (``rosbag2.Reader.messages()``)
and by the project's damaged-bag reader (:func:`fcw_ros.io.mcap_scan.scan_mcap`), and
the message bytes are checked against the originals.

    python bench/bench_bag.py                       # records the paper sweep's bag first
    python bench/bench_bag.py --bag sweep_out/bag --repeat 5 --json bag.json
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import time
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from fcw_ros.io.bag import (  # noqa: E402
    BAG_VERSION,
    BagRecorder,
    CHUNK_COMPRESSIONS,
    fcw_only_typestore,
    FCW_TOPICS,
    reliable_qos,
)
from fcw_ros.io.mcap_scan import add_chunk_crcs, scan_mcap  # noqa: E402

Message = tuple[str, int, bytes]


def record_sweep_bag(tmp: Path) -> Path:
    """Run ``sweep --out TMP/sweep`` (the graph, the default population) and give its bag
    (also the bag of ``bench_graph_floor.py``)."""
    out = tmp / 'sweep'
    env = {**os.environ, 'PYTHONPATH': str(ROOT)}
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    subprocess.run([sys.executable, '-m', 'fcw_ros.app.sweep', '--out', str(out), '--quiet'],
                   check=True, env=env)
    return out / 'bag'


def recorded_messages(bag: Path) -> list[Message]:
    """Every message of a bag as recorded: (topic, timestamp, serialised bytes), in the
    order rosbags reads them."""
    from rosbags.rosbag2 import Reader  # noqa: PLC0415

    with Reader(bag) as reader:
        return [(c.topic, t, bytes(raw)) for c, t, raw in reader.messages()]


def _timed(run: Any) -> tuple[float, float, Any]:
    wall, cpu = time.perf_counter(), time.process_time()
    value = run()
    return time.perf_counter() - wall, time.process_time() - cpu, value


def _write(path: Path, messages: list[Message], compression: str) -> float:
    """Write the messages; the wall time spent in the ``write`` calls (what a recording
    node's callbacks wait for; the rest is ``close`` waiting for the writer thread)."""
    with BagRecorder(path, FCW_TOPICS, compression=compression) as bag:
        start = time.perf_counter()
        for topic, stamp, raw in messages:
            bag.write(topic, raw, stamp)
        return time.perf_counter() - start


#: The name of the issue day's writer in the figures (module doc).
SYNCHRONOUS = 'synchronous'


def _write_synchronous(path: Path, messages: list[Message]) -> float:
    """The issue day's recorder (module doc): rosbags' writer, uncompressed, every message
    written in the caller's thread, the chunk CRCs added after ``close``; the wall time in
    the ``write`` calls."""
    from rosbags.rosbag2 import StoragePlugin, Writer  # noqa: PLC0415

    store = fcw_only_typestore()
    writer = Writer(path, version=BAG_VERSION, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    try:
        connections = {topic: writer.add_connection(topic, msgtype, typestore=store,
                                                    offered_qos_profiles=[reliable_qos(1000)])
                       for topic, msgtype in FCW_TOPICS.items()}
        start = time.perf_counter()
        for topic, stamp, raw in messages:
            writer.write(connections[topic], stamp, raw)
        in_calls = time.perf_counter() - start
    finally:
        writer.close()
    add_chunk_crcs(path / f'{path.name}.mcap')
    return in_calls


def _read_mcap(path: Path) -> list[bytes]:
    from mcap.reader import make_reader  # noqa: PLC0415

    with open(path, 'rb') as handle:
        return [message.data for _, _, message in make_reader(handle).iter_messages()]


def _read_rosbags(bag: Path) -> list[bytes]:
    from rosbags.rosbag2 import Reader  # noqa: PLC0415

    with Reader(bag) as reader:
        return [bytes(raw) for _, _, raw in reader.messages()]


def _read_scan(path: Path) -> list[bytes]:
    scan = scan_mcap(path)
    if scan.damage is not None:
        raise RuntimeError(f'{path}: damaged at {scan.damage}')
    return [bytes(m.data) for m in scan.messages]


def measure(messages: list[Message], repeat: int, tmp: Path) -> dict[str, Any]:
    """Write, size and read figures per compression (``'none'`` for ``''``) and of the
    issue day's writer (:data:`SYNCHRONOUS`)."""
    originals = sorted(raw for _, _, raw in messages)
    out: dict[str, Any] = {}
    writers = (*CHUNK_COMPRESSIONS, SYNCHRONOUS)
    walls: dict[str, list[float]] = {c: [] for c in writers}
    cpus: dict[str, list[float]] = {c: [] for c in writers}
    calls: dict[str, list[float]] = {c: [] for c in writers}
    for rep in range(repeat):
        order = writers if rep % 2 == 0 else writers[::-1]
        for compression in order:
            path = tmp / f'bag-{compression or "none"}-{rep}'
            if compression == SYNCHRONOUS:
                wall, cpu, in_calls = _timed(lambda p=path: _write_synchronous(p, messages))
            else:
                wall, cpu, in_calls = _timed(lambda p=path, c=compression: _write(p, messages,
                                                                                  c))
            walls[compression].append(wall)
            cpus[compression].append(cpu)
            calls[compression].append(in_calls)
    for compression in writers:
        bag = tmp / f'bag-{compression or "none"}-0'
        mcap_file = bag / f'{bag.name}.mcap'
        row: dict[str, Any] = {
            'write_wall_s': min(walls[compression]), 'write_cpu_s': min(cpus[compression]),
            'write_calls_s': min(calls[compression]),
            'size_bytes': mcap_file.stat().st_size, 'messages': len(messages)}
        for name, read, target in (('mcap', _read_mcap, mcap_file),
                                   ('rosbags', _read_rosbags, bag),
                                   ('mcap_scan', _read_scan, mcap_file)):
            wall, _, data = _timed(lambda r=read, t=target: r(t))
            row[f'read_{name}_s'] = wall
            row[f'read_{name}_same'] = sorted(data) == originals
        out[compression or 'none'] = row
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    parser.add_argument('--bag', type=Path, help="a sweep's bag directory (default: record one)")
    parser.add_argument('--repeat', type=int, default=3, help='writes per compression')
    parser.add_argument('--json', type=Path, help='also write the figures to this JSON file')
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        bag = args.bag or record_sweep_bag(tmp)
        messages = recorded_messages(bag)
        figures = {'source_bag': str(args.bag or 'recorded by sweep (graph)'),
                   'load_average_1min': os.getloadavg()[0],
                   'compressions': measure(messages, args.repeat, tmp)}
    figures['load_average_1min_after'] = os.getloadavg()[0]
    print(f'{len(messages)} messages; load average {figures["load_average_1min"]:.2f} / '
          f'{figures["load_average_1min_after"]:.2f}')
    for name, row in figures['compressions'].items():
        same = all(row[f'read_{r}_same'] for r in ('mcap', 'rosbags', 'mcap_scan'))
        print(f'{name:>5}: {row["size_bytes"] / 1e6:7.1f} MB, write {row["write_wall_s"]:.3f} s '
              f'wall / {row["write_cpu_s"]:.3f} s CPU (in the write calls '
              f'{row["write_calls_s"]:.3f} s); read mcap {row["read_mcap_s"]:.2f} s, '
              f'rosbags {row["read_rosbags_s"]:.2f} s, mcap_scan {row["read_mcap_scan_s"]:.2f} s;'
              f' every message back: {same}')
    if args.json:
        args.json.write_text(json.dumps(figures, indent=2) + '\n')
    ok = all(row[f'read_{r}_same'] for row in figures['compressions'].values()
             for r in ('mcap', 'rosbags', 'mcap_scan'))
    return 0 if ok else 1


if __name__ == '__main__':
    raise SystemExit(main())
