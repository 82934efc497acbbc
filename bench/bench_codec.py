# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Micro-benchmark of the CDR encoders and decoders the nodes use, one message each.

The five messages of one case of the paper grid (SPEC.md section 7) on a generated case of
501 samples with an occluder: per message, the CPU time of ``encode_*``, of ``decode_*`` and
of decoding plus reading the core's objects back (``scenario_to_case``,
``detected_from_msg``, ``warnings_from_msg``, ``brake_commands_from_msg``,
``outcomes_from_msg``: what a node does with a message), best of ``--repeat`` rounds of
``--number`` calls, and the message size. CPU time (``time.process_time``), not wall time,
so that other jobs on the machine disturb the figures less. ``--module`` names the module
of the encoders and decoders and ``--readers`` that of the readers (both default
``fcw_ros.io.messages``), so another version of the code can be measured with this script:

    python bench/bench_codec.py
    python bench/bench_codec.py --json codec.json
"""

from __future__ import annotations

import argparse
import importlib
import json
import os
from pathlib import Path
import sys
import time
import timeit
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fcw_ros.core.driver import brake_command
from fcw_ros.core.evaluate import evaluate_case_by_stages
from fcw_ros.core.fcw import warn
from fcw_ros.core.params import PAPER_GRID
from fcw_ros.core.sensor import detect_many
from fcw_ros.core.testing import generate_cases


def _one_case() -> tuple[Any, dict[str, Any]]:
    case = next(c for c in generate_cases(40, seed=3) if len(c.occluders) >= 1)
    grid = PAPER_GRID
    series = detect_many(case, grid.fovs_deg)
    warnings = [(det.fov_deg, warn(case.t, det.detected, trigger))
                for det in series for trigger in grid.triggers_s]
    commands = [(fov, w.trigger_ttc_s, brake_command(case, w, reaction,
                                                         grid.base.brake_decel_mps2))
                for fov, w in warnings for reaction in grid.reactions_s]
    return case, {'series': series, 'warnings': warnings, 'commands': commands,
                  'records': evaluate_case_by_stages(case, grid)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n\n', 1)[0])
    parser.add_argument('--module', default='fcw_ros.io.messages')
    parser.add_argument('--readers', default='fcw_ros.io.messages')
    parser.add_argument('--number', type=int, default=300)
    parser.add_argument('--repeat', type=int, default=20)
    parser.add_argument('--json', type=Path)
    args = parser.parse_args(argv)
    mod = importlib.import_module(args.module)
    read = importlib.import_module(args.readers)
    case, p = _one_case()
    encoders = {
        'Scenario': lambda: mod.encode_scenario(case, index=3, count=10, source='bench'),
        'Detections': lambda: mod.encode_detections(
            case.case_id, case.t, p['series'], range_m=50.0, mount_x=1.0, mount_y=0.0,
            visibility='centre'),
        'Warnings': lambda: mod.encode_warnings(case.case_id, p['warnings']),
        'BrakeCommands': lambda: mod.encode_brake_command_columns(
            case.case_id, fov_deg=[fov for fov, _, _ in p['commands']],
            trigger_ttc_s=[trigger for _, trigger, _ in p['commands']],
            reaction_s=[c.reaction_s for _, _, c in p['commands']],
            brake_time=[c.brake_time_s for _, _, c in p['commands']],
            deceleration=[c.decel_mps2 for _, _, c in p['commands']],
            reason=[c.reason for _, _, c in p['commands']]),
        'Outcomes': lambda: mod.encode_outcomes(case.case_id, case.scenario, case.weight,
                                                p['records']),
    }
    decoders = {'Scenario': mod.decode_scenario, 'Detections': mod.decode_detections,
                'Warnings': mod.decode_warnings, 'BrakeCommands': mod.decode_brake_commands,
                'Outcomes': mod.decode_outcomes}
    readers = {'Scenario': read.scenario_to_case, 'Detections': read.detected_from_msg,
               'Warnings': read.warnings_from_msg,
               'BrakeCommands': read.brake_commands_from_msg,
               'Outcomes': read.outcomes_from_msg}

    def best(call: Any) -> float:
        timer = timeit.Timer(call, timer=time.process_time)
        return min(timer.repeat(number=args.number, repeat=args.repeat)) / args.number * 1e6

    rows = []
    print(f'{args.module}, load average {os.getloadavg()[0]:.2f}; CPU time per call')
    print(f'{"message":<14} {"bytes":>7} {"encode us":>10} {"decode us":>10} '
          f'{"decode+read us":>15}')
    for name, encode in encoders.items():
        raw = encode()
        decode, reader = decoders[name], readers[name]
        enc = best(encode)
        dec = best(lambda d=decode, r=raw: d(r))
        both = best(lambda d=decode, f=reader, r=raw: f(d(r)))
        rows.append({'message': name, 'bytes': len(raw), 'encode_us': enc,
                     'decode_us': dec, 'decode_read_us': both})
        print(f'{name:<14} {len(raw):>7} {enc:>10.1f} {dec:>10.1f} {both:>15.1f}')
    if args.json:
        args.json.write_text(json.dumps({'module': args.module, 'rows': rows,
                                         'loadavg': os.getloadavg()[0]}, indent=2) + '\n')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
