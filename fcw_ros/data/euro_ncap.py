# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Euro NCAP car-to-bicyclist test scenarios as synthetic cases (SYNTHETIC data).

Values from the issue's summary of Euro NCAP "Crash Avoidance - Frontal Collisions"
v1.1 (2026): CBNA, CBNAO, CBFA, CBLA (AEB and FCW speed ranges) and a turn-across-path
scenario CBTA. Values the summary does not give are assumptions, listed in
:data:`ASSUMPTIONS` and in docs/data.md. Both road users move at constant speed over
the whole 5 s track (the protocol asks for steady state from TTC 4 s); the car never
brakes (these are test runs without a system). The protocol's FCW criterion, a warning
at TTC >= 1.7 s, is recorded in every case's meta as ``fcw_criterion_ttc_s``.

Layout (right-hand traffic): the car drives along +x on ``y = 0``; nearside = from the
right (-y). The impact position is the lateral position of the bicycle target's centre
on the car front at first contact, as a fraction of the car width measured from the
side the bicycle comes from (nearside for CBNA, CBNAO and CBLA; farside for CBFA).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
import math
from typing import Any

import numpy as np

from fcw_ros.core.case import Case, CYCLIST_LENGTH, CYCLIST_WIDTH
from fcw_ros.data.motion import (
    Motion,
    Path,
    realise,
    sample_scene,
    Scene,
    SpeedProfile,
    touching_centre,
    touching_centres,
)
from fcw_ros.data.occluders import Obstacles, RoadFrame

__all__ = ['ASSUMPTIONS', 'PROTOCOL', 'TestRun', 'generate_euro_ncap', 'iter_euro_ncap',
           'test_runs']

GENERATOR = 'fcw_ros.data.euro_ncap/1'
POPULATION = 'euro_ncap'
PROTOCOL = 'Euro NCAP Crash Avoidance - Frontal Collisions v1.1 (2026)'
FCW_CRITERION_TTC_S = 1.7
KPH = 1.0 / 3.6
CAR_SIZE = (4.4, 1.8)
BICYCLE = (CYCLIST_LENGTH, CYCLIST_WIDTH)
AEB_SPEEDS_KPH = tuple(range(10, 65, 5))
CBLA_AEB_SPEEDS_KPH = tuple(range(20, 65, 5))
CBLA_FCW_SPEEDS_KPH = tuple(range(50, 85, 5))
CBNA_IMPACT_PCT = (10, 25, 50, 75, 90)
CBLA_IMPACT_PCT = (10, 25, 50, 75)
CBTA_RUNS = ((10, 9.0), (15, 11.75), (20, 14.75))
"""Car speed (km/h) and turn radius (m) of the turning runs."""
CBTA_RIGHT_RADII = (6.0, 7.5, 9.0)
CBTA_RIGHT_BEHIND_FRONT = 1.0
"""Right turn: the bicycle's centre meets the car's right side this far behind its front."""
CBNAO_PARKED = ((4.0, 1.7), (4.6, 1.8))
"""Obstruction vehicles, nearest to the bicycle's path first: length, width (m)."""
CBNAO_LATERAL_GAP = 1.0
CBNAO_LONGITUDINAL_GAP = 1.0
ASSUMPTIONS = (
    'car (VUT) box 4.4 m x 1.8 m',
    'speeds in steps of 5 km/h over each range',
    'impact positions measured from the side the bicycle comes from',
    'CBNAO: obstruction cars 4.0 x 1.7 m and 4.6 x 1.8 m parked in line, 1.0 m to the right '
    "of the car's side, the nearer one ending 1.0 m before the bicycle's path, 1.0 m "
    'between them; impact at 50 %',
    'CBFA: impact at 50 %',
    'CBLA: both speed ranges at 10/25/50/75 %',
    'CBTA: car turning at 10/15/20 km/h on radii 9.0/11.75/14.75 m (left) and 6.0/7.5/9.0 m '
    '(right), bicycle 15 km/h; left turn across an oncoming bicycle 1.0 m right of the '
    'centre of the opposite lane, impact at 50 % of the front; right turn across a '
    "same-direction bicycle 1.0 m right of the car's lane, which meets the car's right "
    'side 1.0 m behind its front',
    'lane width 3.5 m',
)
LANE = 3.5


@dataclass(frozen=True)
class TestRun:
    """One test run: scenario code, car and bicycle speed, impact position, mode."""

    code: str
    car_kph: float
    bicycle_kph: float
    impact_pct: int
    mode: str = 'AEB'
    turn: str = ''
    radius_m: float = 0.0

    @property
    def case_id(self) -> str:
        mode = f'-{self.mode}' if self.code == 'CBLA' else ''
        turn = f'-{self.turn}' if self.turn else ''
        return (f'SYN-ENCAP-{self.code}{mode}{turn}-{self.impact_pct:02d}'
                f'-{round(self.car_kph):03d}')

    @property
    def scenario(self) -> str:
        if self.code in ('CBNA', 'CBNAO'):
            return 'CN'
        if self.code == 'CBFA':
            return 'CF'
        if self.code == 'CBLA':
            return 'L'
        return 'TL' if self.turn == 'L' else 'TR'


def test_runs() -> list[TestRun]:
    """Every run of the set, in a fixed order."""
    runs = [TestRun('CBNA', v, 15.0, pct) for pct in CBNA_IMPACT_PCT for v in AEB_SPEEDS_KPH]
    runs += [TestRun('CBNAO', v, 10.0, 50) for v in AEB_SPEEDS_KPH]
    runs += [TestRun('CBFA', v, 20.0, 50) for v in AEB_SPEEDS_KPH]
    runs += [TestRun('CBLA', v, 15.0, pct, 'AEB') for pct in CBLA_IMPACT_PCT
             for v in CBLA_AEB_SPEEDS_KPH]
    runs += [TestRun('CBLA', v, 20.0, pct, 'FCW') for pct in CBLA_IMPACT_PCT
             for v in CBLA_FCW_SPEEDS_KPH]
    runs += [TestRun('CBTA', v, 15.0, 50, 'AEB', 'L', r) for v, r in CBTA_RUNS]
    runs += [TestRun('CBTA', v, 15.0, 50, 'AEB', 'R', r)
             for (v, _), r in zip(CBTA_RUNS, CBTA_RIGHT_RADII, strict=True)]
    return runs


def _straight_scene(run: TestRun) -> tuple[Scene, float]:
    width = CAR_SIZE[1]
    v_car = run.car_kph * KPH
    path = Path.from_curvature([0.0], [0.0], s_min=-(v_car * 7.0 + 10.0), s_max=30.0)
    car = Motion(path, SpeedProfile.constant(v_car))
    frac = run.impact_pct / 100.0
    if run.code in ('CBNA', 'CBNAO'):
        heading, lateral = 0.5 * math.pi, -0.5 * width + frac * width
    elif run.code == 'CBFA':
        heading, lateral = -0.5 * math.pi, 0.5 * width - frac * width
    else:  # CBLA: riding ahead in the same direction, nearside
        heading, lateral = 0.0, -0.5 * width + frac * width
    centre = touching_centre((0.0, 0.0, 0.0), CAR_SIZE, heading, BICYCLE, face='front',
                             offset=lateral)
    bicycle = Motion(Path.straight(centre, heading), SpeedProfile.constant(run.bicycle_kph * KPH))
    return Scene(car, CAR_SIZE, bicycle, BICYCLE), centre[0]


def _turn_scene(run: TestRun, face: str = 'front', offset: float = 0.0) -> Scene:
    """A car turning at constant speed across the bicycle's straight path.

    :param face: the face of the car the bicycle meets (see ``touching_centres``)
    :param offset: lateral (front) or longitudinal (side) position of that meeting
    """
    direction = 1.0 if run.turn == 'L' else -1.0
    k = direction / run.radius_m
    end = 0.5 * math.pi * run.radius_m
    path = Path.from_curvature([0.0, 0.0 + 1e-6, end, end + 1e-6], [0.0, k, k, 0.0],
                               s_min=-60.0, s_max=end + 40.0)
    if run.turn == 'L':
        line_y, line_dir, heading = LANE + 1.0, (-1.0, 0.0), math.pi
    else:
        line_y, line_dir, heading = -(0.5 * LANE + 1.0), (1.0, 0.0), 0.0
    s = np.arange(0.0, end + 20.0, 0.01)
    x, y, h = path.pose(s)
    _, py = touching_centres(x, y, h, CAR_SIZE, heading, BICYCLE, face=face, offset=offset)
    g = line_dir[0] * (py - line_y)
    i = int(np.flatnonzero(np.sign(g[1:]) != np.sign(g[:-1]))[0])
    s_impact = float(s[i] + 0.01 * g[i] / (g[i] - g[i + 1]))
    v_car = run.car_kph * KPH
    car = Motion(path, SpeedProfile.constant(v_car, s_at_zero=s_impact))
    cx, cy, ch = path.pose(np.array([s_impact]))
    centre = touching_centre((float(cx[0]), float(cy[0]), float(ch[0])), CAR_SIZE, heading,
                             BICYCLE, face=face, offset=offset)
    bicycle = Motion(Path.straight(centre, heading), SpeedProfile.constant(run.bicycle_kph * KPH))
    return Scene(car, CAR_SIZE, bicycle, BICYCLE)


_MIRRORED = {'TL': 'TR', 'TR': 'TL'}


def make_run(run: TestRun, *, seed: int = 0, traffic: str = 'right') -> Case:
    """The case of one test run.

    :param run: the test run
    :param seed: recorded in meta only (the set is deterministic)
    :param traffic: ``'right'`` (the protocol's layout) or ``'left'`` (mirrored)
    """
    if traffic not in ('right', 'left'):
        raise ValueError(f"traffic must be 'right' or 'left', got {traffic!r}")
    if run.code == 'CBTA' and run.turn == 'L':
        scene, bicycle_x = _turn_scene(run), 0.0
    elif run.code == 'CBTA':
        # the same-direction bicycle meets the turning car's right side near its front
        offset = 0.5 * CAR_SIZE[0] - CBTA_RIGHT_BEHIND_FRONT
        scene, bicycle_x = _turn_scene(run, 'right', offset), 0.0
    else:
        scene, bicycle_x = _straight_scene(run)
    sampled = sample_scene(scene, max_early=1.0, max_late=0.5)
    if sampled is None:
        raise RuntimeError(f'{run.case_id}: the designed run has no clean first contact')
    obstacles = Obstacles(sampled.car, CAR_SIZE, sampled.cyclist, BICYCLE)
    if run.code == 'CBNAO':
        frame = RoadFrame(scene.car.path)
        d0 = -0.5 * CAR_SIZE[1] - CBNAO_LATERAL_GAP
        s_end = bicycle_x - 0.5 * BICYCLE[1] - CBNAO_LONGITUDINAL_GAP
        for length, width in CBNAO_PARKED:
            ring = frame.quad(s_end - length, s_end, d0 - width, d0)
            if not obstacles.clear(ring):
                raise RuntimeError(f'{run.case_id}: obstruction vehicle in the way')
            obstacles.add('parked_car', [ring])
            s_end -= length + CBNAO_LONGITUDINAL_GAP
    mirror = traffic == 'left'
    label = _MIRRORED.get(run.scenario, run.scenario) if mirror else run.scenario
    meta: dict[str, Any] = {
        'synthetic': True, 'population': POPULATION, 'seed': seed, 'generator': GENERATOR,
        'traffic': traffic, 'protocol': PROTOCOL, 'test': run.code, 'mode': run.mode,
        'car_speed_kph': run.car_kph, 'cyclist_speed_kph': run.bicycle_kph,
        'impact_pct': run.impact_pct, 'fcw_criterion_ttc_s': FCW_CRITERION_TTC_S,
    }
    if run.turn:
        meta.update(turn=run.turn, turn_radius_m=run.radius_m)
    case = realise(run.case_id, label, sampled, occluders=obstacles.items, mirror=mirror,
                   meta=meta)
    if case is None:
        raise RuntimeError(f'{run.case_id}: contact not clean after rounding')
    return case


def iter_euro_ncap(count: int | None = None, seed: int = 0, *, traffic: str = 'right'
                   ) -> Iterator[Case]:
    """Yield the Euro NCAP set in :func:`test_runs` order (the first ``count`` runs)."""
    runs = test_runs()
    if count is not None:
        if count < 0:
            raise ValueError(f'count must be >= 0, got {count}')
        runs = runs[:count]
    for run in runs:
        yield make_run(run, seed=seed, traffic=traffic)


def generate_euro_ncap(count: int | None = None, seed: int = 0, *, traffic: str = 'right'
                       ) -> list[Case]:
    """The Euro NCAP set as a list (see :func:`iter_euro_ncap`)."""
    return list(iter_euro_ncap(count, seed, traffic=traffic))
