# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Loader resampling of SPEC.md section 1: common 0.01 s grid ending at t = 0, linear in
position and speed, shortest arc in yaw, anything after t = 0 cut off."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from fcw_ros.core.case import Case, case_from_dict, DT, grid


def _raw(car: dict[str, Any], cyclist: dict[str, Any] | None = None) -> dict[str, Any]:
    if cyclist is None:
        t = grid(600).tolist()                       # 6 s: longer than every car track
        cyclist = {'t': t, 'x': [20.0] * 601, 'y': [0.0] * 601, 'yaw': [0.0] * 601,
                   'speed': [0.0] * 601}
    return {'case_id': 'RS-1', 'scenario': 'UNKNOWN',
            'car': {'length': 4.4, 'width': 1.8, 'track': car},
            'cyclist': {'track': cyclist}}


def _linear_track(t: np.ndarray, *, x0: float = -30.0, vx: float = 12.5, y0: float = 1.0,
                  vy: float = -0.75, yaw: np.ndarray | None = None) -> dict[str, list[float]]:
    return {'t': t.tolist(), 'x': (x0 + vx * t).tolist(), 'y': (y0 + vy * t).tolist(),
            'yaw': (np.full_like(t, 0.3) if yaw is None else yaw).tolist(),
            'speed': (12.0 + 2.0 * t).tolist()}


def _wrapped(angle: np.ndarray) -> np.ndarray:
    return np.arctan2(np.sin(angle), np.cos(angle))


def _check_grid(case: Case, n_before: int) -> None:
    assert np.array_equal(case.t, grid(n_before))
    assert case.t[-1] == 0.0
    assert case.car.track.t is case.t or np.array_equal(case.car.track.t, case.cyclist.track.t)
    for agent in (case.car, case.cyclist):
        for name in ('x', 'y', 'yaw', 'speed'):
            assert getattr(agent.track, name).shape == (n_before + 1,)


def test_off_grid_irregular_samples_linear_motion() -> None:
    rng = np.random.default_rng(3)
    steps = rng.uniform(0.004, 0.031, size=400)
    t = np.concatenate(([0.0], -np.cumsum(steps)))[::-1]  # ends exactly at 0
    t = t[t >= -2.5]
    case = case_from_dict(_raw(_linear_track(t)))
    n_before = math.floor(-t[0] / DT + 1e-6)
    _check_grid(case, n_before)
    tg = case.t
    np.testing.assert_allclose(case.car.track.x, -30.0 + 12.5 * tg, rtol=0, atol=1e-9)
    np.testing.assert_allclose(case.car.track.y, 1.0 - 0.75 * tg, rtol=0, atol=1e-9)
    np.testing.assert_allclose(case.car.track.speed, 12.0 + 2.0 * tg, rtol=0, atol=1e-9)
    np.testing.assert_allclose(case.car.track.yaw, 0.3, rtol=0, atol=1e-12)


def test_off_grid_piecewise_linear_between_neighbours() -> None:
    """Each grid value lies on the straight line between the two samples around it."""
    t = np.linspace(-1.0, 0.0, 38)               # step 0.027 s: off the grid
    x = np.cumsum(np.where(np.arange(38) % 2 == 0, 0.5, -0.2))  # zig-zag, not linear
    track = {'t': t.tolist(), 'x': x.tolist(), 'y': (x ** 2).tolist(), 'yaw': [0.0] * 38,
             'speed': np.abs(x).tolist()}
    case = case_from_dict(_raw(track))
    _check_grid(case, 100)
    for k in (1, 7, 33, 50, 99):
        tk = case.t[k]
        i = int(np.searchsorted(t, tk, side='right')) - 1
        frac = (tk - t[i]) / (t[i + 1] - t[i])
        assert case.car.track.x[k] == pytest.approx(x[i] + frac * (x[i + 1] - x[i]), abs=1e-12)
        assert case.car.track.y[k] == pytest.approx(
            x[i] ** 2 + frac * (x[i + 1] ** 2 - x[i] ** 2), abs=1e-12)
    assert case.car.track.x[0] == x[0] and case.car.track.x[-1] == x[-1]


def test_track_past_impact_is_cut_at_zero() -> None:
    t = grid(100)
    t_long = np.concatenate((t, np.arange(1, 51) * DT))  # runs on to t = +0.5 s
    car = _linear_track(t_long)
    case = case_from_dict(_raw(car))
    _check_grid(case, 100)
    assert np.array_equal(case.car.track.x, np.asarray(car['x'][:101]))
    assert np.array_equal(case.car.track.speed, np.asarray(car['speed'][:101]))


def test_track_past_impact_and_off_grid() -> None:
    t = np.arange(-100.5, 30.0) * DT                 # -1.005, ..., +0.295: never on the grid
    case = case_from_dict(_raw(_linear_track(t, x0=2.0, vx=-4.0)))
    _check_grid(case, 100)
    assert case.car.track.x[-1] == pytest.approx(2.0, abs=1e-12)   # halfway -0.005 .. 0.005
    np.testing.assert_allclose(case.car.track.x, 2.0 - 4.0 * case.t, rtol=0, atol=1e-9)


def test_samples_on_the_grid_are_kept_exactly() -> None:
    t = np.arange(-1.0, 0.005, 0.01)                 # accumulated rounding, within 1e-9
    assert not np.array_equal(t, grid(100))
    car = _linear_track(t)
    car['t'][-1] = 0.0
    case = case_from_dict(_raw(car))
    _check_grid(case, 100)
    assert np.array_equal(case.car.track.x, np.asarray(car['x']))


def test_common_grid_is_the_shorter_track() -> None:
    car = _linear_track(grid(300))                    # from -3.0 s
    cyc_t = np.arange(-200.5, 1.0) * DT               # from -2.005 s, ends after 0
    cyclist = _linear_track(cyc_t, x0=5.0, vx=0.0, y0=-10.0, vy=4.0)
    case = case_from_dict(_raw(car, cyclist))
    _check_grid(case, 200)
    assert case.t[0] == pytest.approx(-2.0, abs=1e-12)
    assert np.array_equal(case.car.track.x, np.asarray(car['x'][100:]))
    np.testing.assert_allclose(case.cyclist.track.y, -10.0 + 4.0 * case.t, rtol=0, atol=1e-9)


@pytest.mark.parametrize('start,n_before', [(-1.234, 123), (-0.29, 29), (-0.0101, 1),
                                            (-4.9999999, 500)])
def test_start_off_the_grid(start: float, n_before: int) -> None:
    t = np.linspace(start, 0.0, 57)
    case = case_from_dict(_raw(_linear_track(t)))
    _check_grid(case, n_before)


def test_end_within_tolerance_of_zero() -> None:
    t = grid(100) - 5e-7
    case = case_from_dict(_raw(_linear_track(t)))
    _check_grid(case, 100)
    assert case.car.track.x[-1] == pytest.approx(-30.0, abs=1e-4)


def test_yaw_across_pi_takes_the_short_arc() -> None:
    """Heading west and turning through +-pi: interpolating 3.1 -> -3.1 must pass pi, not 0."""
    t = np.linspace(-1.0, 0.0, 41)                    # 0.025 s: every other grid point between
    yaw = np.where(np.arange(41) % 2 == 0, 3.1, -3.1)
    case = case_from_dict(_raw(_linear_track(t, yaw=yaw)))
    resampled = case.car.track.yaw
    assert np.all(np.abs(resampled) > 3.09)
    assert np.all((resampled > -np.pi) & (resampled <= np.pi))
    # halfway between 3.1 and -3.1 (= 3.1 + 0.0832) is pi up to rounding
    k = int(np.argmin(np.abs(case.t - (t[0] + t[1]) / 2.0)))
    assert abs(_wrapped(np.array([resampled[k] - np.pi]))[0]) < 0.03


def test_yaw_continuous_turn_through_pi() -> None:
    t = np.linspace(-2.0, 0.0, 67)
    true_yaw = 2.5 + 0.6 * (t + 2.0)                  # 2.5 -> 3.7 rad, crosses pi
    given = _wrapped(true_yaw)                        # a file writes it wrapped
    case = case_from_dict(_raw(_linear_track(t, yaw=given)))
    expected = _wrapped(2.5 + 0.6 * (case.t + 2.0))
    diff = _wrapped(case.car.track.yaw - expected)
    assert np.max(np.abs(diff)) < 1e-9
    assert np.all((case.car.track.yaw > -np.pi) & (case.car.track.yaw <= np.pi))


def test_yaw_given_unwrapped_is_wrapped_after_resampling() -> None:
    t = np.linspace(-1.0, 0.0, 30)
    true_yaw = -3.0 - 1.5 * (t + 1.0)                 # -3.0 -> -4.5 rad, no wrap in the file
    case = case_from_dict(_raw(_linear_track(t, yaw=true_yaw)))
    assert np.all((case.car.track.yaw > -np.pi) & (case.car.track.yaw <= np.pi))
    diff = _wrapped(case.car.track.yaw - (-3.0 - 1.5 * (case.t + 1.0)))
    assert np.max(np.abs(diff)) < 1e-9


def test_resampled_case_round_trips_through_its_dict() -> None:
    t = np.linspace(-1.5, 0.2, 71)
    first = case_from_dict(_raw(_linear_track(t, yaw=_wrapped(3.0 + t))))
    second = case_from_dict(first.to_dict())
    for name in ('t', 'x', 'y', 'yaw', 'speed'):
        assert np.array_equal(getattr(first.car.track, name), getattr(second.car.track, name))
        assert np.array_equal(getattr(first.cyclist.track, name),
                              getattr(second.cyclist.track, name))
