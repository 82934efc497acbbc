# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Regenerate the example input files of the importers (synthetic cases, not real crashes).

Run from the repository root::

    python examples/make_examples.py

Two made-up crashes with closed-form kinematics, written in each import format:

* ``EX-CN-01``: crossing nearside. The car (4.4 m x 1.8 m) drives east at 40 km/h and
  brakes at 7 m/s^2 from 0.5 s before the impact; the cyclist rides north at 15 km/h from
  behind a car parked at the right kerb. First contact: the car's front reaches the
  cyclist's right side at x = 29.75 m.
* ``EX-L-01``: longitudinal. The car (4.6 m x 1.85 m) drives east at 50 km/h without
  braking and hits a cyclist riding east at 15 km/h, 0.6 m left of its centre line.

Each format has its own clock (see ``README.md`` beside this file) so that the importers
must find the contact and move it to t = 0.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
import shutil
import sys

HERE = Path(__file__).resolve().parent
KMH = 1.0 / 3.6

# -- the two crashes, with t = 0 at the first contact -------------------------------------

CN = {
    'case_id': 'EX-CN-01', 'scenario': 'CN', 'weight': 1.0,
    'car_size': (4.4, 1.8), 'cyclist_size': (1.9, 0.5),
    'v_car': 40 * KMH, 'decel': 7.0, 'brake_onset': -0.5,
    'cyclist_x': 30.0, 'cyclist_y0': 0.2, 'v_cyclist': 15 * KMH,
    'parked_car': [(23.0, -3.6), (27.5, -3.6), (27.5, -1.8), (23.0, -1.8)],
}
L_CASE = {
    'case_id': 'EX-L-01', 'scenario': 'L', 'weight': 2.5,
    'car_size': (4.6, 1.85), 'cyclist_size': (1.9, 0.5),
    'v_car': 50 * KMH, 'cyclist_x0': 60.0, 'cyclist_y': 0.6, 'v_cyclist': 15 * KMH,
}


def cn_state(t: float) -> dict[str, float]:
    """Poses and speeds of EX-CN-01 at time t (s, contact at 0)."""
    car_l = CN['car_size'][0]
    x_contact = CN['cyclist_x'] - 0.5 * CN['cyclist_size'][1] - 0.5 * car_l
    v0, a, tb = CN['v_car'], CN['decel'], CN['brake_onset']

    def distance_from(t0: float, t1: float) -> float:
        """Distance driven between t0 and t1 (t0 <= t1)."""
        def s(tau: float) -> float:  # antiderivative of v, continuous at tb
            if tau <= tb:
                return v0 * tau
            return v0 * tau - 0.5 * a * (tau - tb) ** 2
        return s(t1) - s(t0)

    car_x = x_contact - distance_from(t, 0.0) if t <= 0 else x_contact + distance_from(0.0, t)
    car_v = v0 if t <= tb else v0 - a * (t - tb)
    return {'car_x': car_x, 'car_y': 0.0, 'car_yaw': 0.0, 'car_v': car_v,
            'cyc_x': CN['cyclist_x'], 'cyc_y': CN['cyclist_y0'] + CN['v_cyclist'] * t,
            'cyc_yaw': 0.5 * math.pi, 'cyc_v': CN['v_cyclist']}


def l_state(t: float) -> dict[str, float]:
    """Poses and speeds of EX-L-01 at time t (s, contact at 0)."""
    gap = 0.5 * L_CASE['car_size'][0] + 0.5 * L_CASE['cyclist_size'][0]
    return {'car_x': L_CASE['cyclist_x0'] - gap + L_CASE['v_car'] * t, 'car_y': 0.0,
            'car_yaw': 0.0, 'car_v': L_CASE['v_car'],
            'cyc_x': L_CASE['cyclist_x0'] + L_CASE['v_cyclist'] * t,
            'cyc_y': L_CASE['cyclist_y'], 'cyc_yaw': 0.0, 'cyc_v': L_CASE['v_cyclist']}


def times(start: float, stop: float, step: float) -> list[float]:
    n = round((stop - start) / step)
    return [round(start + i * step, 9) for i in range(n + 1)]


def fmt(value: float) -> str:
    text = f'{value:.6f}'.rstrip('0').rstrip('.')
    return '0' if text in ('-0', '') else text


def write_csv(path: Path, header: list[str], rows: list[list[object]]) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, 'w', newline='', encoding='utf-8') as handle:
        writer = csv.writer(handle, lineterminator='\n')
        writer.writerow(header)
        for row in rows:
            writer.writerow([fmt(c) if isinstance(c, float) else c for c in row])


# -- CSV tables: clock = seconds since the start of each reconstruction -------------------

CSV_CLOCK = {'EX-CN-01': 5.0, 'EX-L-01': 4.0}  # file time of the first contact


def make_csv(out: Path) -> None:
    cases = [
        [CN['case_id'], CN['scenario'], CN['weight'],
         CN['brake_onset'] + CSV_CLOCK['EX-CN-01'], *CN['car_size'], *CN['cyclist_size']],
        # the cyclist size is left empty: it defaults to 1.9 m x 0.5 m
        [L_CASE['case_id'], L_CASE['scenario'], L_CASE['weight'], '',
         *L_CASE['car_size'], '', ''],
    ]
    write_csv(out / 'cases.csv', ['case_id', 'scenario', 'weight', 'original_brake_time',
                                  'car_length', 'car_width', 'cyclist_length',
                                  'cyclist_width'], cases)
    samples: list[list[object]] = []
    for case_id, state, car_step, cyc_step, start in (
            ('EX-CN-01', cn_state, 0.1, 0.1, -5.0), ('EX-L-01', l_state, 0.1, 0.2, -4.0)):
        offset = CSV_CLOCK[case_id]
        for role, step in (('car', car_step), ('cyclist', cyc_step)):
            key = 'car' if role == 'car' else 'cyc'
            for t in times(start, 0.3, step):  # a few samples after the contact
                s = state(t)
                samples.append([case_id, role, t + offset, s[f'{key}_x'], s[f'{key}_y'],
                                s[f'{key}_yaw'], s[f'{key}_v']])
    write_csv(out / 'samples.csv', ['case_id', 'participant', 't', 'x', 'y', 'yaw', 'speed'],
              samples)
    occluders = [['EX-CN-01', 'parked-1', 'parked_car', i, x, y]
                 for i, (x, y) in enumerate(CN['parked_car'])]
    write_csv(out / 'occluders.csv', ['case_id', 'occluder_id', 'kind', 'vertex', 'x', 'y'],
              occluders)


# -- PCM tables: STEP in s from 0, PSI in rad, positions at the centre of gravity ----------

PCM_FALL = {'EX-CN-01': 100001, 'EX-L-01': 100002}
PCM_CLOCK = {'EX-CN-01': 4.975, 'EX-L-01': 3.9625}  # STEP of the first contact
PCM_CGFRONT = {'EX-CN-01': 2.05, 'EX-L-01': 2.2}  # CoG to front edge of the car (m)


def make_pcm(out: Path) -> None:
    participants = [
        [100001, 1, 0, CN['car_size'][0], CN['car_size'][1], PCM_CGFRONT['EX-CN-01']],
        [100001, 2, 3, *CN['cyclist_size'], ''],
        [100002, 1, 0, L_CASE['car_size'][0], L_CASE['car_size'][1], PCM_CGFRONT['EX-L-01']],
        [100002, 2, 3, *L_CASE['cyclist_size'], ''],
        [100002, 3, 1, 0.5, 0.6, ''],  # a pedestrian on the pavement: not imported
    ]
    write_csv(out / 'participant_data.csv',
              ['FALL', 'BETNR', 'TYPEPCM', 'LENGTH', 'WIDTH', 'CGFRONT'], participants)
    dynamics: list[list[object]] = []
    for case_id, state, car_size in (('EX-CN-01', cn_state, CN['car_size']),
                                     ('EX-L-01', l_state, L_CASE['car_size'])):
        fall, offset = PCM_FALL[case_id], PCM_CLOCK[case_id]
        cg_shift = 0.5 * car_size[0] - PCM_CGFRONT[case_id]  # CoG ahead of the centre
        for step in times(0.0, round(offset + 0.2, 2), 0.05):
            s = state(step - offset)
            dynamics.append([fall, 1, step, s['car_x'] + cg_shift * math.cos(s['car_yaw']),
                             s['car_y'] + cg_shift * math.sin(s['car_yaw']), s['car_v'], 0.0,
                             s['car_yaw']])
            dynamics.append([fall, 2, step, s['cyc_x'], s['cyc_y'], s['cyc_v'], 0.0,
                             s['cyc_yaw']])
            if case_id == 'EX-L-01':
                dynamics.append([fall, 3, step, 40.0, 6.0, 0.0, 0.0, 0.0])
    write_csv(out / 'dynamics.csv', ['FALL', 'BETNR', 'STEP', 'XPOS', 'YPOS', 'VX', 'VY', 'PSI'],
              dynamics)
    ring = [*CN['parked_car'], CN['parked_car'][0]]  # closed outline
    view = [[100001, 1, i + 1, x, y, 0.0] for i, (x, y) in enumerate(ring)]
    view += [[100002, 1, 1, 20.0, 4.0, 0.0], [100002, 1, 2, 50.0, 4.0, 0.0]]  # a hedge
    write_csv(out / 'view_object.csv', ['FALL', 'LINENO', 'POINTNO', 'X', 'Y', 'Z'], view)
    info = [[100001, 'CN', 1.0, CN['brake_onset'] + PCM_CLOCK['EX-CN-01']],
            [100002, 'L', 2.5, '']]
    write_csv(out / 'case_info.csv', ['FALL', 'SCENARIO', 'WEIGHT', 'BRAKE_STEP'], info)


# -- pose-level bag: EX-CN-01 as PoseStamped at 50 Hz plus a MarkerArray -------------------

BAG_START_NS = 1_000_000_000_000  # stamp of the first pose (1000 s of sim time)


def make_bag(out: Path) -> None:
    sys.path.insert(0, str(HERE.parent))
    # imported after the sys.path insert, so that the script runs from a source checkout
    from fcw_ros.io.csv_import import load_csv_cases  # noqa: PLC0415
    from fcw_ros.io.pose_bag import write_pose_bag  # noqa: PLC0415

    loaded = load_csv_cases(HERE / 'csv' / 'cases.csv', HERE / 'csv' / 'samples.csv',
                            HERE / 'csv' / 'occluders.csv')
    if loaded.errors:
        raise SystemExit(f'the CSV example does not load: {loaded.errors}')
    case = next(c for c in loaded.cases if c.case_id == 'EX-CN-01')
    bag = out / 'EX-CN-01'
    if bag.exists():
        shutil.rmtree(bag)
    out.mkdir(parents=True, exist_ok=True)
    write_pose_bag(bag, case, start_ns=BAG_START_NS, stride=2)
    side = [{'id': 'parked-1', 'kind': 'parked_car', 'polygon': [list(p) for p in
                                                                  CN['parked_car']]}]
    (out / 'occluders.json').write_text(json.dumps(side, indent=1) + '\n', encoding='utf-8')


def main() -> None:
    make_csv(HERE / 'csv')
    make_pcm(HERE / 'pcm')
    make_bag(HERE / 'pose_bag')


if __name__ == '__main__':
    main()
