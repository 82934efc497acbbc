# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Hand-built cases for the core tests: straight constant-speed motions on the 0.01 s grid."""

from __future__ import annotations

from collections.abc import Sequence
import math

import numpy as np

from fcw_ros.core.case import (
    build_case,
    Case,
    CYCLIST_LENGTH,
    CYCLIST_WIDTH,
    grid,
    Occluder,
    Track,
)

CAR_LENGTH = 4.0
CAR_WIDTH = 1.8


def straight(t: np.ndarray, x0: float, y0: float, heading: float, speed: float) -> Track:
    """Constant velocity along ``heading``; ``(x0, y0)`` is the position at t = 0."""
    return Track(t, x0 + speed * math.cos(heading) * t, y0 + speed * math.sin(heading) * t,
                 np.full_like(t, heading), np.full_like(t, speed))


def box(x0: float, y0: float, x1: float, y1: float, occ_id: str = 'box') -> Occluder:
    """An axis-aligned rectangular occluder."""
    return Occluder(occ_id, 'parked_car',
                    np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=np.float64))


def make_case(car: Track, cyclist: Track, *, occluders: Sequence[Occluder] = (),
              original_brake_time: float | None = None, car_size: tuple[float, float] = (
                  CAR_LENGTH, CAR_WIDTH), cyclist_size: tuple[float, float] = (
                  CYCLIST_LENGTH, CYCLIST_WIDTH), case_id: str = 'T-1',
              scenario: str = 'OTHER') -> Case:
    return build_case(case_id, scenario, 1.0, (car_size[0], car_size[1], car),
                      (cyclist_size[0], cyclist_size[1], cyclist), occluders, original_brake_time)


def times(duration_s: float = 5.0) -> np.ndarray:
    return grid(round(duration_s * 100))


def longitudinal(v_car: float, v_cyc: float, *, duration_s: float = 5.0,
                 original_brake_time: float | None = None) -> Case:
    """Car behind a cyclist in the same lane, both along +x; the car's front touches the
    cyclist's rear at t = 0."""
    t = times(duration_s)
    car = straight(t, 0.0, 0.0, 0.0, v_car)
    gap = 0.5 * CAR_LENGTH + 0.5 * CYCLIST_LENGTH
    cyc = straight(t, gap, 0.0, 0.0, v_cyc)
    return make_case(car, cyc, original_brake_time=original_brake_time, scenario='L')
