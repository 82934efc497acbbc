# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""SPEC-models-2 M9 (ctrv / ctra prediction, fcw.horizon_s) and M10 (brake threat AEB).

The expected values are computed here by other means than the code under test: closed-form
circle arcs and stopping distances, shapely's polygon intersection for the box test, and the
midpoint rule stepped one step at a time.
"""

from __future__ import annotations

from dataclasses import replace
import math

import numpy as np
import pytest
import shapely

from case_builders import CAR_LENGTH, CAR_WIDTH, longitudinal, make_case, straight, times
from fcw_ros.core.case import CYCLIST_LENGTH, CYCLIST_WIDTH, DT, G, Track
from fcw_ros.core.evaluate import evaluate_case
from fcw_ros.core.models import build_keys, PAPER
from fcw_ros.core.models.ttc import (
    estimated_ttc,
    Motion,
    predicted_offsets,
    turn_rate_ttc,
)
from fcw_ros.core.params import ParamGrid
from fcw_ros.core.testing import generate_cases

HORIZON = PAPER.fcw_horizon_s
STEPS = round(HORIZON / DT)


def run(case, *sets: str, fovs=(70.0,), triggers=(2.0,), reactions=(0.6,)) -> list:
    grid = ParamGrid(fovs, triggers, reactions, *build_keys(sets=sets))
    return evaluate_case(case, grid)


def boxes(x: np.ndarray, y: np.ndarray, yaw: np.ndarray, length: float, width: float
          ) -> np.ndarray:
    """shapely polygons of oriented boxes (corners by hand)."""
    c, s = np.cos(yaw), np.sin(yaw)
    corners = []
    for fwd, left in ((0.5, 0.5), (-0.5, 0.5), (-0.5, -0.5), (0.5, -0.5)):
        corners.append(np.stack([x + fwd * length * c - left * width * s,
                                 y + fwd * length * s + left * width * c], axis=-1))
    return shapely.polygons(np.stack(corners, axis=-2))


def first_touch(car: tuple[np.ndarray, ...], cyc: tuple[np.ndarray, ...],
                car_size: tuple[float, float] = (CAR_LENGTH, CAR_WIDTH),
                cyc_size: tuple[float, float] = (CYCLIST_LENGTH, CYCLIST_WIDTH)) -> float:
    """The first grid time at which the boxes of two pose sequences touch (shapely's
    distance at most the contact tolerance of 1e-9 m), inf if none."""
    hit = shapely.distance(boxes(*car, *car_size), boxes(*cyc, *cyc_size)) <= 1e-9
    return float(np.argmax(hit)) * DT if hit.any() else math.inf


def circle_arc_poses(x0: float, y0: float, psi: float, v: float, w: float
                     ) -> tuple[np.ndarray, ...]:
    """The midpoint-rule poses of M9 with a = 0 in closed form: the steps are chords of
    length v dt turning by w dt, so the points lie on a circle of radius R = v dt / (2
    sin(w dt / 2)) about p_0 + R (-sin psi, cos psi), at heading psi + j w dt."""
    heading = psi + w * DT * np.arange(STEPS + 1)
    if w == 0.0:
        j = np.arange(STEPS + 1)
        return x0 + j * DT * v * math.cos(psi), y0 + j * DT * v * math.sin(psi), heading
    radius = v * DT / (2.0 * math.sin(0.5 * w * DT))
    cx, cy = x0 - radius * math.sin(psi), y0 + radius * math.cos(psi)
    return cx + radius * np.sin(heading), cy - radius * np.cos(heading), heading


def turning_car(radius: float, speed: float, duration: float, *, left: bool = True) -> Track:
    """A car on a circle at constant speed and yaw rate, at the origin heading +x at t = 0."""
    t = times(duration)
    sign = 1.0 if left else -1.0
    angle = speed * t / radius
    return Track(t, radius * np.sin(angle), sign * radius * (1.0 - np.cos(angle)),
                 sign * angle, np.full_like(t, speed))


def wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


# --------------------------------------------------------------------------- M9

def test_ctrv_of_a_turning_car_towards_a_crossing_cyclist_is_the_hand_computed_contact() -> None:
    car = turning_car(20.0, 10.0, 4.0)
    t = car.t
    # a cyclist riding +y at 4 m/s across the car's arc, just ahead of its front at t = 0
    cyc = straight(t, 0.5 * CAR_LENGTH + 0.5 * CYCLIST_WIDTH + 0.3, -0.6, 0.5 * math.pi, 4.0)
    case = make_case(car, cyc, scenario='TL')
    ttc = turn_rate_ttc(case, accel=False, horizon_s=HORIZON)
    checked = 0
    for k in range(1, t.shape[0] - 1, 9):
        w_car = wrap(car.yaw[k] - car.yaw[k - 1]) / DT
        car_poses = circle_arc_poses(car.x[k], car.y[k], car.yaw[k], car.speed[k], w_car)
        v_cyc = math.hypot(cyc.x[k] - cyc.x[k - 1], cyc.y[k] - cyc.y[k - 1]) / DT
        cyc_poses = circle_arc_poses(cyc.x[k], cyc.y[k], cyc.yaw[k], v_cyc, 0.0)
        expected = first_touch(car_poses, cyc_poses)
        assert ttc[k] == expected, (t[k], ttc[k], expected)
        checked += math.isfinite(expected)
    assert checked > 20
    # the straight prediction misses the crossing the circle makes early on
    early = (t < -2.5) & np.isfinite(ttc)
    assert early.any() and np.isinf(estimated_ttc(case)[early]).any()


def test_ctrv_on_a_straight_line_is_estimated_on_the_grid() -> None:
    """With w = a = 0 the midpoint rule is the constant-velocity motion of ``estimated``:
    ctrv gives the first grid point tau_j at or after the exact first contact of
    ``estimated`` (est <= ctrv < est + dt; the contact of this crossing lasts longer than
    dt, so the grid cannot step over it), inf beyond the horizon; and since every trigger
    is on the grid, the warnings and rows are the same."""
    t = times(6.0)
    car = straight(t, 0.0, 0.0, 0.0, 12.0)
    cyc = straight(t, 0.5 * CAR_LENGTH + 0.2, 0.5 * CAR_WIDTH + 0.5 * CYCLIST_LENGTH - 0.003,
                   0.5 * math.pi, 4.0)
    case = make_case(car, cyc, scenario='CN')
    est = estimated_ttc(case)
    ctrv = turn_rate_ttc(case, accel=False, horizon_s=HORIZON)
    inside = est <= HORIZON
    assert inside.sum() > 300 and (~inside).sum() > 50
    assert np.isinf(ctrv[~inside]).all()
    assert np.all(ctrv[inside] >= est[inside] - 1e-9)
    assert np.all(ctrv[inside] < est[inside] + DT + 1e-9)
    grid = dict(fovs=(30.0, 70.0), triggers=(1.7, 2.0, 2.6), reactions=(0.6, 1.2))
    assert run(case, 'fcw.ttc=ctrv', **grid) == run(case, 'fcw.ttc=estimated', **grid)


def braking_car() -> Track:
    """Straight along +x, braking at 4 m/s^2 from 20 m/s (t = -3 s) to 8 m/s at t = 0."""
    t = times(3.0)
    return Track(t, 8.0 * t - 2.0 * t * t, np.zeros_like(t), np.zeros_like(t), 8.0 - 4.0 * t)


def standing_cyclist(t: np.ndarray, rear_x: float) -> Track:
    return Track(t, np.full_like(t, rear_x + 0.5 * CYCLIST_LENGTH), np.zeros_like(t),
                 np.zeros_like(t), np.zeros_like(t))


def test_ctra_of_a_braking_car_is_the_closed_form_stopping_case() -> None:
    car = braking_car()
    t = car.t
    # the car keeps braking at 4 m/s^2: from any sample it stops with its centre at x = 8
    # (x + v^2 / (2 b) = 8), its front at 10
    short = make_case(car, standing_cyclist(t, 10.5), scenario='L')
    ctra = turn_rate_ttc(short, accel=True, horizon_s=HORIZON)
    ctrv = turn_rate_ttc(short, accel=False, horizon_s=HORIZON)
    assert np.isinf(ctra).all()                       # it stops 0.5 m short
    assert np.isfinite(ctrv[t > -2.0]).all()          # at constant speed it would not
    # a cyclist 1 m before the stop: contact at tau* = (v - sqrt(v^2 - 2 b g)) / b
    hit = make_case(car, standing_cyclist(t, 9.0), scenario='L')
    ctra = turn_rate_ttc(hit, accel=True, horizon_s=HORIZON)
    checked = 0
    for k in range(1, t.shape[0] - 1):
        v, gap = car.speed[k], 9.0 - (car.x[k] + 0.5 * CAR_LENGTH)
        tau = (v - math.sqrt(v * v - 2.0 * 4.0 * gap)) / 4.0
        if abs(tau / DT - round(tau / DT)) < 1e-6:
            continue   # at a grid point the rounding decides: not a test of the model
        assert ctra[k] == pytest.approx(math.ceil(tau / DT) * DT, abs=1e-12), t[k]
        checked += 1
    assert checked > 250


def midpoint_steps(x0: float, y0: float, motion: Motion, k: int, n: int
                   ) -> tuple[np.ndarray, ...]:
    """The poses of M9 stepped one at a time, as SPEC-models-2 writes the rule."""
    v, psi, w, a = (float(motion.v[k]), float(motion.psi[k]), float(motion.w[k]),
                    float(motion.a[k]))
    xs, ys, yaws = [x0], [y0], [psi]
    for j in range(n):
        v_m = max(0.0, v + a * (j + 0.5) * DT)
        psi_m = psi + w * (j + 0.5) * DT
        xs.append(xs[-1] + DT * v_m * math.cos(psi_m))
        ys.append(ys[-1] + DT * v_m * math.sin(psi_m))
        yaws.append(psi + w * (j + 1) * DT)
    return np.array(xs), np.array(ys), np.array(yaws)


@pytest.mark.parametrize('accel', [False, True])
def test_closed_form_poses_and_ttc_are_the_stepped_midpoint_rule(accel: bool) -> None:
    cases = [c for c in generate_cases(12, seed=5) if c.scenario in ('TL', 'TR', 'CN', 'L')]
    for case in cases[:6]:
        car, cyc = case.car.track, case.cyclist.track
        mover = Motion.of(car.x, car.y, car.yaw, car.speed, accel=accel)
        rider = Motion.of(cyc.x, cyc.y, cyc.yaw, None, accel=accel)
        ttc = turn_rate_ttc(case, accel=accel, horizon_s=HORIZON)
        for k in range(0, car.t.shape[0], 61):
            poses = []
            for track, motion in ((car, mover), (cyc, rider)):
                x, y, yaw = midpoint_steps(float(track.x[k]), float(track.y[k]), motion, k,
                                           STEPS)
                dx, dy, yaw_j = predicted_offsets(motion.take(np.full(STEPS + 1, k)),
                                                  np.arange(STEPS + 1), accel=accel)
                np.testing.assert_allclose(track.x[k] + dx, x, rtol=0, atol=1e-8)
                np.testing.assert_allclose(track.y[k] + dy, y, rtol=0, atol=1e-8)
                np.testing.assert_allclose(yaw_j, yaw, rtol=0, atol=1e-12)
                poses.append((x, y, yaw))
            expected = first_touch(poses[0], poses[1], (case.car.length, case.car.width),
                                   (case.cyclist.length, case.cyclist.width))
            assert ttc[k] == expected, (case.case_id, k)


def test_ctrv_recovers_the_benefit_of_turning_cases_that_estimated_misses() -> None:
    """Cars on circles (left and right turns, 15 to 30 m, 8 to 12 m/s) towards a standing
    cyclist on their path: the ideal TTC warns in time and avoids every case; the straight
    prediction warns late; ctrv avoids (nearly) as many as ideal."""
    cases = []
    for i, (radius, speed, left) in enumerate([(15.0, 8.0, True), (20.0, 10.0, True),
                                               (30.0, 12.0, True), (15.0, 8.0, False),
                                               (20.0, 10.0, False), (30.0, 12.0, False)]):
        car = turning_car(radius, speed, 5.0, left=left)
        sign = 1.0 if left else -1.0
        ahead = (0.5 * CAR_LENGTH + 0.5 * CYCLIST_LENGTH + 0.01) / radius
        cyc = Track(car.t, np.full_like(car.t, radius * math.sin(ahead)),
                    np.full_like(car.t, sign * radius * (1.0 - math.cos(ahead))),
                    np.full_like(car.t, sign * ahead), np.zeros_like(car.t))
        cases.append(make_case(car, cyc, scenario='TL' if left else 'TR', case_id=f'T-{i}'))

    def avoided(*sets: str) -> float:
        return float(np.mean([run(c, *sets)[0].outcome == 'avoided' for c in cases]))

    ideal, estimated, ctrv = avoided(), avoided('fcw.ttc=estimated'), avoided('fcw.ttc=ctrv')
    assert ideal == 1.0
    assert estimated <= 0.5 * ideal
    assert ctrv >= 0.8 * ideal


def test_horizon_makes_a_later_ttc_infinite_and_estimated_is_exact_at_the_default() -> None:
    case = longitudinal(15.0, 5.0)
    exact = estimated_ttc(case)
    assert (exact > 4.0).any()
    config = PAPER.replace({'fcw.ttc': 'estimated'})
    from fcw_ros.core.models.pipeline import ttc_series

    np.testing.assert_array_equal(ttc_series(case, config), exact)   # no horizon: M2
    short = ttc_series(case, config.replace({'fcw.horizon_s': 2.0}))
    assert short is not None
    np.testing.assert_array_equal(short, np.where(exact > 2.0, np.inf, exact))
    ctrv = ttc_series(case, config.replace({'fcw.ttc': 'ctrv', 'fcw.horizon_s': 2.0}))
    assert ctrv is not None and np.isinf(ctrv[exact > 2.0 + DT]).all()
    assert np.isfinite(ctrv[exact < 2.0 - DT]).all()
    # a shorter horizon than the trigger: the warning comes when TTC <= 2 s at the latest
    warn = run(case, 'fcw.ttc=ctrv', 'fcw.horizon_s=1.5', triggers=(2.6,))[0]
    assert warn.warning_time_s == pytest.approx(-1.5, abs=1e-9)


# --------------------------------------------------------------------------- M10

def _trigger_time(v: float, threshold: float, a_max: float) -> float:
    """The first grid sample t_k < 0 with v^2 / (2 d) >= X a_max, d = v (-t_k): the
    closed form d = v^2 / (2 X a_max), i.e. -t_k <= v / (2 X a_max)."""
    limit = v / (2.0 * threshold * a_max)
    assert abs(limit / DT - round(limit / DT)) > 1e-3   # not at a sample
    return -math.floor(limit / DT) * DT


@pytest.mark.parametrize('ttc_model', ['ideal', 'estimated', 'ctrv'])
@pytest.mark.parametrize('threshold', [0.5, 1.0, 2.0])
def test_btn_triggers_at_the_closed_form_sample(ttc_model: str, threshold: float) -> None:
    """Constant speeds, car 15 m/s behind a cyclist at 5 m/s: d is v_car (-t_k) (ideal: the
    arc length to the contact; estimated and ctrv: the predicted path v_car TTC with TTC =
    -t_k, on the grid for ctrv), so BTN = v / (2 (-t_k) a_max)."""
    case = longitudinal(15.0, 5.0)
    a_max = 0.8 * G
    expected = _trigger_time(15.0, threshold, a_max)
    row = run(case, 'system=aeb', f'aeb.trigger=btn:{threshold}', f'fcw.ttc={ttc_model}')[0]
    assert row.brake_source == 'aeb'
    assert row.brake_time_s == pytest.approx(expected + PAPER.aeb_latency_s, abs=1e-9)
    # sensor latency delays it as M1, the AEB latency as M3
    late = run(case, 'system=aeb', f'aeb.trigger=btn:{threshold}', f'fcw.ttc={ttc_model}',
               'sensor.latency_s=0.1', 'aeb.latency_s=0.3')[0]
    assert late.brake_time_s == pytest.approx(expected + 0.4, abs=1e-9)


def test_mu_lowers_a_max_and_triggers_earlier() -> None:
    case = longitudinal(15.0, 5.0)
    slippery = replace(case, mu=0.5)
    dry = run(case, 'system=aeb', 'aeb.trigger=btn:1')[0]
    wet = run(slippery, 'system=aeb', 'aeb.trigger=btn:1')[0]
    assert wet.brake_time_s < dry.brake_time_s
    assert wet.brake_time_s == pytest.approx(_trigger_time(15.0, 1.0, 0.5 * G) + 0.2, abs=1e-9)
    # a_max is brake.decel_mps2 when mu g is above it
    soft = run(replace(case, mu=1.2), 'system=aeb', 'aeb.trigger=btn:1',
               'brake.decel_mps2=5.3')[0]
    assert soft.brake_time_s == pytest.approx(_trigger_time(15.0, 1.0, 5.3) + 0.2, abs=1e-9)


def test_btn_reasons_and_the_fcw_with_it() -> None:
    case = longitudinal(15.0, 5.0)
    # never detected (the cone points away): not_detected
    away = replace(case, car=replace(case.car, track=replace(
        case.car.track, yaw=case.car.track.yaw + math.pi)))
    assert run(away, 'system=aeb', 'aeb.trigger=btn:1')[0].reason == 'not_detected'
    # a prediction that never meets (a cyclist riding away faster): no_threat_predicted
    t = case.t
    escaping = make_case(straight(t, -20.0, 0.0, 0.0, 10.0), straight(t, 0.0, 0.0, 0.0, 12.0))
    row = run(escaping, 'system=aeb', 'aeb.trigger=btn:1', 'fcw.ttc=ctrv')[0]
    assert row.reason == 'no_threat_predicted'
    # fcw+aeb: the earlier of the driver's and the AEB's onsets, as M3
    both = run(case, 'system=fcw+aeb', 'aeb.trigger=btn:1', triggers=(1.0,), reactions=(1.2,))[0]
    assert both.brake_source == 'aeb'
    assert both.warning_time_s == pytest.approx(-1.0, abs=1e-9)


def test_default_keys_change_nothing() -> None:
    case = generate_cases(3, seed=2)[0]
    grid = dict(fovs=(30.0, 70.0), triggers=(1.7, 2.6), reactions=(0.6, 1.2))
    paper = run(case, **grid)
    assert run(case, 'aeb.trigger=ttc', 'fcw.horizon_s=5', **grid) == paper
    assert run(case, 'system=aeb', 'aeb.trigger=ttc', **grid) == run(case, 'system=aeb', **grid)
    assert run(case, 'aeb.trigger=btn:1', **grid) == paper   # no AEB: its trigger unused


@pytest.mark.parametrize('accel', [False, True])
def test_a_case_gets_the_same_ttc_alone_or_among_others(accel: bool) -> None:
    from fcw_ros.core.models.ttc import turn_rate_ttc_many

    cases = generate_cases(10, seed=8)
    together = turn_rate_ttc_many(cases, accel=accel, horizon_s=HORIZON)
    for case, series in zip(cases, together, strict=True):
        np.testing.assert_array_equal(series, turn_rate_ttc(case, accel=accel,
                                                            horizon_s=HORIZON))
    # and the core's batched evaluation (evaluate_cases) gives evaluate_case's records
    from fcw_ros.core.evaluate import evaluate_cases

    grid = ParamGrid((30.0, 70.0), (1.7, 2.6), (0.6,), *build_keys(
        grids=['fcw.ttc=ctrv,ctra', 'system=fcw,fcw+aeb', 'aeb.trigger=ttc,btn:0.7']))
    assert list(evaluate_cases(cases, grid)) == [evaluate_case(c, grid) for c in cases]


@pytest.mark.parametrize('limit_s', [None, 2.6])
@pytest.mark.parametrize('accel', [False, True])
def test_the_ttc_of_a_step_from_the_last_samples_is_the_whole_tracks(accel: bool,
                                                                     limit_s: float | None
                                                                     ) -> None:
    """What a stream fcw node computes at each step from the samples it has seen (one sample,
    every step of the horizon in one pass) is the whole track's (the samples together, a
    few steps at a time), at every step of every case."""
    from fcw_ros.core.models.ttc import turn_rate_ttc_at

    seen = []
    for case in generate_cases(4, seed=9):
        car, cyc = case.car.track, case.cyclist.track
        whole = turn_rate_ttc(case, accel=accel, horizon_s=HORIZON, limit_s=limit_s)
        seen.append(whole)
        for k in range(2, car.t.shape[0]):
            window = slice(k - 2, k + 1)
            got = turn_rate_ttc_at(car.x[window], car.y[window], car.yaw[window],
                                   car.speed[window], cyc.x[window], cyc.y[window],
                                   cyc.yaw[window], (case.car.length, case.car.width),
                                   (case.cyclist.length, case.cyclist.width), accel=accel,
                                   horizon_s=HORIZON, limit_s=limit_s)
            assert got == whole[k], (case.case_id, k)
    values = np.concatenate(seen)
    assert np.isfinite(values).any() and np.isinf(values).any()   # contacts and none


@pytest.mark.parametrize('ttc_model', ['estimated', 'ctrv', 'ctra'])
def test_no_predicted_contact_is_no_brake_threat_even_for_a_standing_car(ttc_model: str) -> None:
    # a standing car (v = 0) and a cyclist riding away ahead of it: no contact predicted,
    # d infinite, BTN 0 (not 0 / 0)
    t = times(3.0)
    case = make_case(straight(t, 0.0, 0.0, 0.0, 0.0), straight(t, 20.0, 0.0, 0.0, 3.0))
    row = run(case, 'system=aeb', 'aeb.trigger=btn:0.1', f'fcw.ttc={ttc_model}')[0]
    assert row.reason == 'no_threat_predicted' and row.brake_time_s is None
