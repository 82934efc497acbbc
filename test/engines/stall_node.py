# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""An external FCW in a process of its own, that can hang or die in the middle of a run.

The project's fcw stage on a ROS context of its own (so it talks to a sweep over DDS only),
for test_stream_stall.py. It follows the runs it answers: a run begins with a new case, or
with a stamp more than half a second after the last one of its case (runs lie at least a
second apart in simulated time, shared/SPEC-stream.md 1). At step ``--step`` of run
``--run`` (1-based, of that case) of case ``--case`` it

- ``hang``: stops answering, for good, while staying alive and on the topics;
- ``die``: kills itself with SIGKILL (no clean-up, as a crash or ``kill -9`` would).

Without ``--case`` it answers every step. It prints one line when it hangs or dies.

    python stall_node.py hang --case SYN-CN-0002 --run 2 --step 40
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import time
from typing import Any

from fcw_ros.core.models.keys import PAPER
from fcw_ros.nodes.stream import topics as tp
from fcw_ros.nodes.stream.stages import FcwStage, StageSettings
from fcw_ros.nodes.stream.transport import RosBus

RUN_JUMP_NS = 500_000_000
"""A stamp this much after the last one of its case begins a new run."""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n', 1)[0])
    parser.add_argument('mode', choices=('hang', 'die', 'answer'))
    parser.add_argument('--case', default='')
    parser.add_argument('--run', type=int, default=1)
    parser.add_argument('--step', type=int, default=0)
    args = parser.parse_args(argv)
    bus = RosBus(prefix='stall_node_')
    stage = FcwStage(bus.port('fcw'), lambda text: None, StageSettings(PAPER, 50.0, 2.0, 0.9))
    publish = stage.publish
    state: dict[str, Any] = {'case': '', 'run': 0, 'first': 0, 'last': 0, 'hung': False}

    def answer(msg: Any) -> None:
        stamp = tp.ns_of(msg.header.stamp)
        if msg.case_id != state['case']:
            state.update(case=msg.case_id, run=1, first=stamp)
        elif stamp - state['last'] > RUN_JUMP_NS:
            state.update(run=state['run'] + 1, first=stamp)
        state['last'] = stamp
        step = (stamp - state['first']) // tp.STEP_NS
        due = (args.mode != 'answer' and msg.case_id == args.case and state['run'] == args.run
               and step >= args.step)
        if due and not state['hung']:
            print(f'stall_node: {args.mode} at case {msg.case_id} run {state["run"]} step '
                  f'{step}', flush=True)
            if args.mode == 'die':
                os.kill(os.getpid(), signal.SIGKILL)
            state['hung'] = True
        if state['hung']:
            return
        publish(msg)

    stage.publish = answer
    stopping: list[int] = []
    signal.signal(signal.SIGTERM, lambda number, frame: stopping.append(number))
    signal.signal(signal.SIGINT, lambda number, frame: stopping.append(number))
    print('stall_node: up', flush=True)
    while not stopping:
        bus.executor.spin_once(timeout_sec=0.05)
    bus.close()
    time.sleep(0.1)
    return 0


if __name__ == '__main__':
    sys.exit(main())
