# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""A seeded generator of random but plausible car-to-cyclist crashes, for tests and benchmarks.

Synthetic, not calibrated to any accident database (the paper-calibrated population
lives in ``fcw_ros.data``). Each case is built from analytic motions:

- the car follows a path of a straight line, optionally a circular arc (turning cases)
  and a straight line again, at a constant speed, or braking from an original brake
  time at a random deceleration;
- the cyclist rides a straight line at a constant speed (crossing from the nearside
  or the farside, ahead in the same lane, oncoming or alongside for the turns);
- sometimes a static occluder (parked car, building, vegetation) stands between them,
  clear of both swept paths.

The first contact of the two boxes is located to ~1e-12 s by bisection and made
``t = 0``; the tracks are then sampled on the 0.01 s grid, ``duration_s`` before it.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import NDArray
import shapely

from fcw_ros.core.case import (
    build_case,
    Case,
    CYCLIST_LENGTH,
    CYCLIST_WIDTH,
    DT,
    Occluder,
    Track,
)
from fcw_ros.core.geometry import box_corners, boxes_intersect

__all__ = ['GENERATED_SCENARIOS', 'generate_cases', 'random_case']

FloatArray = NDArray[np.float64]

GENERATED_SCENARIOS = ('CN', 'CF', 'L', 'TL', 'TR', 'OTHER')
_MIX = (0.33, 0.22, 0.08, 0.13, 0.18, 0.06)
_SEARCH_START, _SEARCH_END = -8.0, 3.0


@dataclass(frozen=True)
class _CarMotion:
    start_x: float
    start_y: float
    heading: float
    straight_m: float
    radius_m: float
    turn: int  # +1 left, -1 right, 0 straight on
    turn_rad: float
    s_at_zero: float
    speed: float
    brake_time: float | None
    brake_decel: float

    def arc_length(self, tau: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Arc length and speed at times ``tau`` (nominal time base)."""
        v0 = self.speed
        if self.brake_time is None:
            return self.s_at_zero + v0 * tau, np.full_like(tau, v0)
        tb, a = self.brake_time, self.brake_decel
        after = np.clip(tau - tb, 0.0, v0 / a)
        before = np.minimum(tau, tb)
        s = self.s_at_zero + v0 * before + v0 * after - 0.5 * a * after * after
        speed = np.where(tau > tb, np.maximum(v0 - a * (tau - tb), 0.0), v0)
        return s, speed

    def pose(self, s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Position and heading on the path at arc length ``s`` (any real s)."""
        h0 = self.heading
        x = self.start_x + s * math.cos(h0)
        y = self.start_y + s * math.sin(h0)
        yaw = np.full_like(s, h0)
        if self.turn == 0:
            return x, y, yaw
        d, r = self.turn, self.radius_m
        p1x = self.start_x + self.straight_m * math.cos(h0)
        p1y = self.start_y + self.straight_m * math.sin(h0)
        cx, cy = p1x - d * r * math.sin(h0), p1y + d * r * math.cos(h0)
        on_arc = np.clip(s - self.straight_m, 0.0, r * self.turn_rad)
        h = h0 + d * on_arc / r
        ax = cx + d * r * np.sin(h)
        ay = cy - d * r * np.cos(h)
        past = np.maximum(s - self.straight_m - r * self.turn_rad, 0.0)
        arc = s > self.straight_m
        x = np.where(arc, ax + past * np.cos(h), x)
        y = np.where(arc, ay + past * np.sin(h), y)
        yaw = np.where(arc, h, yaw)
        return x, y, yaw

    def state(self, tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        s, speed = self.arc_length(tau)
        x, y, yaw = self.pose(s)
        return x, y, yaw, speed


@dataclass(frozen=True)
class _CyclistMotion:
    x0: float
    y0: float
    heading: float
    speed: float

    def state(self, tau: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        x = self.x0 + self.speed * math.cos(self.heading) * tau
        y = self.y0 + self.speed * math.sin(self.heading) * tau
        return x, y, np.full_like(tau, self.heading), np.full_like(tau, self.speed)


def _contact(car: _CarMotion, cyc: _CyclistMotion, size: tuple[float, float, float, float],
             tau: FloatArray) -> NDArray[np.bool_]:
    cx, cy, cyaw, _ = car.state(tau)
    bx, by, byaw, _ = cyc.state(tau)
    # exact test (no tolerance): the bisection converges to a real overlap of ~1e-12 m
    return boxes_intersect(cx, cy, np.cos(cyaw), np.sin(cyaw), size[0], size[1],
                           bx, by, np.cos(byaw), np.sin(byaw), size[2], size[3])


def _first_contact(car: _CarMotion, cyc: _CyclistMotion,
                   size: tuple[float, float, float, float]) -> float | None:
    tau = np.arange(_SEARCH_START, _SEARCH_END, DT)
    hit = _contact(car, cyc, size, tau)
    if not hit.any():
        return None
    k = int(np.argmax(hit))
    if k == 0:
        return None
    lo, hi = float(tau[k - 1]), float(tau[k])
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if _contact(car, cyc, size, np.array([mid]))[0]:
            hi = mid
        else:
            lo = mid
    return hi


def _scenario_motion(rng: np.random.Generator, scenario: str, car_len: float,
                     car_w: float) -> tuple[_CarMotion, _CyclistMotion]:
    """Car and cyclist motions whose paths meet near nominal time 0."""
    turn, radius, turn_rad, straight = 0, 10.0, 0.5 * math.pi, 60.0
    if scenario in ('CN', 'CF', 'OTHER'):
        v_car = rng.uniform(7.0, 17.0)
        v_cyc = rng.uniform(2.5, 7.0)
        if scenario == 'OTHER':
            side = rng.choice([-1.0, 1.0])
            cyc_heading = side * rng.uniform(math.radians(30), math.radians(60))
            if rng.random() < 0.5:
                cyc_heading = side * math.pi - cyc_heading
        else:
            side = 1.0 if scenario == 'CN' else -1.0  # CN: from the right, riding +y
            cyc_heading = side * 0.5 * math.pi + rng.normal(0.0, math.radians(8))
        conflict_s = straight
        lateral = rng.uniform(-0.5, 0.5) * car_w
        conflict = (conflict_s, lateral)
    elif scenario == 'L':
        v_cyc = rng.uniform(2.5, 7.0)
        v_car = v_cyc + rng.uniform(3.0, 14.0)
        cyc_heading = rng.normal(0.0, math.radians(4))
        conflict_s = straight
        conflict = (conflict_s, rng.uniform(-0.8, 0.8))
    else:
        turn = 1 if scenario == 'TL' else -1
        radius = rng.uniform(7.0, 15.0) if turn == 1 else rng.uniform(5.0, 10.0)
        v_car = rng.uniform(4.0, 10.0)
        v_cyc = rng.uniform(2.5, 6.5)
        if turn == 1:  # oncoming cyclist in the opposite lane, riding -x
            lane_y = rng.uniform(2.0, min(radius - 0.5, 5.0))
            cyc_heading = math.pi + rng.normal(0.0, math.radians(4))
        else:  # cyclist alongside on the right, riding +x
            lane_y = -rng.uniform(1.5, min(radius - 0.5, 3.0))
            cyc_heading = rng.normal(0.0, math.radians(4))
        # arc angle where the car's path reaches y = lane_y
        angle = math.acos(1.0 - abs(lane_y) / radius)
        conflict_s = straight + radius * angle
        conflict = None
    car = _CarMotion(0.0, 0.0, 0.0, straight, radius, turn, turn_rad,
                     conflict_s - 0.5 * car_len, v_car, None, 0.0)
    if conflict is None:
        px, py, _ = car.pose(np.array([conflict_s]))
        point = (float(px[0]), float(py[0]))
    else:
        point = conflict
    delta = rng.uniform(-0.35, 0.35)
    cyc = _CyclistMotion(point[0] - v_cyc * math.cos(cyc_heading) * delta,
                         point[1] - v_cyc * math.sin(cyc_heading) * delta, cyc_heading, v_cyc)
    return car, cyc


def _occluder(rng: np.random.Generator, car: _CarMotion, cyc: _CyclistMotion,
              size: tuple[float, float, float, float], tau: FloatArray,
              index: int) -> Occluder | None:
    """A box between car and cyclist at a random earlier time, clear of both paths."""
    kind, length, width = [('parked_car', 4.5, 1.8), ('parked_car', 6.5, 2.2),
                           ('building', 12.0, 9.0), ('vegetation', 3.0, 1.5)][rng.integers(4)]
    when = rng.uniform(tau[0] + 0.5, -0.8)
    cx, cy, _, _ = car.state(np.array([when]))
    bx, by, _, _ = cyc.state(np.array([when]))
    frac = rng.uniform(0.35, 0.85)
    mx = float(cx[0] + frac * (bx[0] - cx[0]))
    my = float(cy[0] + frac * (by[0] - cy[0]))
    yaw = float(rng.uniform(-math.pi, math.pi)) if kind != 'parked_car' else car.heading
    ring = box_corners(mx, my, yaw, length, width)
    poly = shapely.Polygon(ring)
    cars = box_corners(*car.state(tau)[:3], size[0] + 0.4, size[1] + 0.4)
    cycs = box_corners(*cyc.state(tau)[:3], size[2] + 0.4, size[3] + 0.4)
    swept = shapely.polygons(np.concatenate((cars, cycs)))
    if shapely.intersects(poly, swept).any():
        return None
    return Occluder(f'{kind}-{index}', kind, np.round(ring, 3))


def random_case(rng: np.random.Generator, case_id: str, scenario: str | None = None, *,
                duration_s: float = 5.0, occluder_prob: float = 0.45,
                brake_prob: float = 0.35, max_tries: int = 200) -> Case:
    """One random crash with its first contact at ``t = 0``.

    :param rng: the random generator (the only source of randomness)
    :param case_id: id of the case
    :param scenario: one of :data:`GENERATED_SCENARIOS`, or None to draw one from a mix
    :param duration_s: length of the track before the contact (s)
    :param occluder_prob: probability of one occluder (two with a quarter of that)
    :param brake_prob: probability that the original driver brakes before the crash
    :param max_tries: draws before giving up
    :raises RuntimeError: if no crash was found in ``max_tries`` draws
    """
    if scenario is None:
        scenario = str(rng.choice(GENERATED_SCENARIOS, p=_MIX))
    n_before = round(duration_s / DT)
    for _ in range(max_tries):
        car_len, car_w = rng.uniform(3.8, 5.0), rng.uniform(1.6, 2.0)
        size = (car_len, car_w, CYCLIST_LENGTH, CYCLIST_WIDTH)
        car, cyc = _scenario_motion(rng, scenario, car_len, car_w)
        brake_time: float | None = None
        if rng.random() < brake_prob:
            brake_time = float(rng.uniform(-1.6, -0.15))
            decel = float(rng.uniform(2.0, 7.5))
            car = _CarMotion(car.start_x, car.start_y, car.heading, car.straight_m,
                             car.radius_m, car.turn, car.turn_rad, car.s_at_zero, car.speed,
                             brake_time, decel)
        contact = _first_contact(car, cyc, size)
        if contact is None or not -2.5 <= contact <= 2.0:
            continue
        if brake_time is not None and brake_time >= contact - DT:
            continue
        tau = contact + (np.arange(n_before + 1, dtype=np.float64) - n_before) * DT
        tau[-1] = contact
        car_state = car.state(tau)
        if float(car_state[3][-1]) < 1.0:
            continue
        cyc_state = cyc.state(tau)
        occluders: list[Occluder] = []
        n_occ = int(rng.random() < occluder_prob) + int(rng.random() < occluder_prob / 4)
        for i in range(n_occ):
            occ = _occluder(rng, car, cyc, size, tau, i)
            if occ is not None:
                occluders.append(occ)
        t = (np.arange(n_before + 1, dtype=np.float64) - n_before) * DT
        car_track = Track(t, *(np.asarray(a, dtype=np.float64) for a in car_state))
        cyc_track = Track(t, *(np.asarray(a, dtype=np.float64) for a in cyc_state))
        return build_case(case_id, scenario, 1.0, (car_len, car_w, car_track),
                          (CYCLIST_LENGTH, CYCLIST_WIDTH, cyc_track), occluders,
                          None if brake_time is None else round(brake_time - contact, 6),
                          {'synthetic': True, 'generator': 'fcw_ros.core.testing'})
    raise RuntimeError(f'no crash found for scenario {scenario!r} in {max_tries} draws')


def generate_cases(n: int, seed: int = 0, *, scenarios: Sequence[str] | None = None,
                   duration_s: float = 5.0) -> list[Case]:
    """``n`` random crashes, reproducible from ``seed``.

    :param n: number of cases
    :param seed: seed of the random generator
    :param scenarios: cycle through these scenarios (default: draw from a CN/CF/L/TL/TR mix)
    :param duration_s: track length before the contact (s)
    """
    rng = np.random.default_rng(seed)
    cases = []
    for i in range(n):
        scenario = None if not scenarios else scenarios[i % len(scenarios)]
        cases.append(random_case(rng, f'GEN-{seed}-{i:05d}', scenario, duration_s=duration_s))
    return cases
