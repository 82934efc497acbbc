# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Counterfactual kinematics of SPEC.md section 5 and the sweep runner."""

from __future__ import annotations

import math

import numpy as np
import pytest

from case_builders import longitudinal, make_case, straight, times
from fcw_ros.core.case import DT, Track
from fcw_ros.core.evaluate import evaluate_case, run_sweep
from fcw_ros.core.kinematics import car_pose_at_arclength, counterfactual, cyclist_pose
from fcw_ros.core.params import ParamGrid
from fcw_ros.core.testing import generate_cases


def quarter_turn_case(start_yaw: float = 0.75 * math.pi) -> tuple:  # type: ignore[type-arg]
    """Car on a quarter circle of radius 10 m, left turn, yaw from ``start_yaw`` through
    +-pi; returns the case and the radius."""
    t = times(2.0)
    radius = 10.0
    phase = start_yaw - 0.5 * math.pi + (t - t[0]) / (t[-1] - t[0]) * 0.5 * math.pi
    yaw = phase + 0.5 * math.pi
    car = Track(t, radius * np.cos(phase), radius * np.sin(phase),
                np.mod(yaw + math.pi, 2 * math.pi) - math.pi, np.full_like(t, 5.0))
    cyc = straight(t, 0.0, 0.0, 0.0, 1.0)
    return make_case(car, cyc), radius


def test_cyclist_extrapolated_at_last_segment_velocity() -> None:
    t = times(2.0)
    cyc = Track(t, 3.0 * t + 0.5 * t * t, -2.0 * t, np.full_like(t, 0.3), np.full_like(t, 3.0))
    case = make_case(straight(t, -10.0, 0.0, 0.0, 5.0), cyc)
    vx = (cyc.x[-1] - cyc.x[-2]) / DT
    vy = (cyc.y[-1] - cyc.y[-2]) / DT
    query = np.array([-1.0, -0.005, 0.0, 0.25, 1.5])
    x, y, yaw = cyclist_pose(case, query)
    np.testing.assert_allclose(x[:3], np.interp(query[:3], t, cyc.x), atol=1e-12)
    np.testing.assert_allclose(x[3:], cyc.x[-1] + vx * query[3:], atol=1e-12)
    np.testing.assert_allclose(y[3:], cyc.y[-1] + vy * query[3:], atol=1e-12)
    np.testing.assert_allclose(yaw, 0.3, atol=1e-12)


def test_car_path_extended_along_last_segment() -> None:
    case, radius = quarter_turn_case(0.0)
    car = case.car.track
    steps = np.hypot(np.diff(car.x), np.diff(car.y))
    length = float(steps.sum())
    dx, dy = car.x[-1] - car.x[-2], car.y[-1] - car.y[-2]
    norm = math.hypot(dx, dy)
    x, y, yaw = car_pose_at_arclength(case, np.array([0.0, length, length + 3.0]))
    assert x[0] == pytest.approx(car.x[0]) and y[0] == pytest.approx(car.y[0])
    assert x[1] == pytest.approx(car.x[-1]) and y[1] == pytest.approx(car.y[-1])
    assert x[2] == pytest.approx(car.x[-1] + 3.0 * dx / norm)
    assert y[2] == pytest.approx(car.y[-1] + 3.0 * dy / norm)
    assert yaw[2] == pytest.approx(car.yaw[-1])
    assert length == pytest.approx(0.5 * math.pi * radius, rel=1e-4)


def test_yaw_by_arc_length_takes_the_short_way_across_pi() -> None:
    """Turning left from yaw 3/4 pi through pi to -3/4 pi: halfway along the path the
    yaw is pi (wrapped to (-pi, pi]), never near 0 as a naive interpolation gives."""
    case, _ = quarter_turn_case(0.75 * math.pi)
    car = case.car.track
    length = float(np.hypot(np.diff(car.x), np.diff(car.y)).sum())
    s = np.linspace(0.0, length, 9)
    _, _, yaw = car_pose_at_arclength(case, s)
    expected = 0.75 * math.pi + s / length * 0.5 * math.pi
    diff = np.mod(yaw - expected + math.pi, 2 * math.pi) - math.pi
    np.testing.assert_allclose(diff, 0.0, atol=2e-3)
    assert np.all((yaw > -math.pi) & (yaw <= math.pi))


def test_counterfactual_steps_and_speeds() -> None:
    """Steps t_b + j dt while t_j < t_stop = t_b + v_b / a; v falls by a dt per step; the
    car covers v_b tau - a tau^2 / 2 along its (straight) path."""
    case = longitudinal(12.0, 4.0)
    t_b, a = -1.3, 8.0
    cf = counterfactual(case, t_b, a)
    t_stop = t_b + 12.0 / a
    n = math.floor((t_stop - t_b) / DT - 1e-9) + 1
    assert cf.t.shape == (n,) and cf.t[-1] < t_stop <= cf.t[-1] + DT + 1e-12
    tau = cf.t - t_b
    np.testing.assert_allclose(tau, np.arange(n) * DT, atol=1e-12)
    np.testing.assert_allclose(cf.car_speed, 12.0 - a * tau, atol=1e-12)
    np.testing.assert_allclose(cf.car_x, 12.0 * t_b + 12.0 * tau - 0.5 * a * tau ** 2,
                               atol=1e-9)
    np.testing.assert_allclose(cf.car_y, 0.0, atol=1e-12)
    np.testing.assert_allclose(cf.cyc_x, case.cyclist.track.x[-1] + 4.0 * cf.t, atol=1e-9)


def test_counterfactual_past_the_end_of_the_path() -> None:
    """A car braking gently runs past t = 0 onto the extension of its path."""
    case = longitudinal(10.0, 9.0)
    cf = counterfactual(case, -0.2, 1.0)
    assert cf.t[-1] > 5.0
    beyond = cf.t > 0
    assert np.all(np.diff(cf.car_x[beyond]) > 0) and np.allclose(cf.car_y, 0.0)


def test_run_sweep_workers_and_order() -> None:
    cases = generate_cases(24, seed=11)
    grid = ParamGrid((30.0, 70.0), (1.7, 2.6), (0.6, 1.2))
    serial = run_sweep(cases, grid, workers=1)
    calls: list[tuple[int, int]] = []
    parallel = run_sweep(cases, grid, workers=2, progress=lambda d, n: calls.append((d, n)))
    assert parallel == serial
    assert serial == [rec for case in cases for rec in evaluate_case(case, grid)]
    assert calls and calls[-1] == (24, 24)
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    assert run_sweep([], grid, workers=2) == []
