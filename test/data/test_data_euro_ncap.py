# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The Euro NCAP car-to-bicyclist set: runs, speeds, impact positions, obstruction."""

from __future__ import annotations

from collections import Counter
import math

import numpy as np
import shapely

from data_helpers import core_contact, shapely_boxes
from fcw_ros.core.case import Case, DT
from fcw_ros.data.euro_ncap import FCW_CRITERION_TTC_S, generate_euro_ncap, PROTOCOL

KPH = 1.0 / 3.6


def _code(case: Case) -> str:
    return case.meta['test'] + (f"-{case.meta['mode']}" if case.meta['test'] == 'CBLA' else '')


def test_the_set_has_every_run(ncap_cases: list[Case]) -> None:
    runs = Counter(_code(c) for c in ncap_cases)
    assert runs == {'CBNA': 11 * 5, 'CBNAO': 11, 'CBFA': 11, 'CBLA-AEB': 9 * 4,
                    'CBLA-FCW': 7 * 4, 'CBTA': 6}
    speeds = {code: sorted({c.meta['car_speed_kph'] for c in ncap_cases if _code(c) == code})
              for code in runs}
    assert speeds['CBNA'] == list(range(10, 65, 5))
    assert speeds['CBLA-AEB'] == list(range(20, 65, 5))
    assert speeds['CBLA-FCW'] == list(range(50, 85, 5))
    bicycle = {code: {c.meta['cyclist_speed_kph'] for c in ncap_cases if _code(c) == code}
               for code in runs}
    assert bicycle == {'CBNA': {15}, 'CBNAO': {10}, 'CBFA': {20}, 'CBLA-AEB': {15},
                       'CBLA-FCW': {20}, 'CBTA': {15}}
    impacts = {code: sorted({c.meta['impact_pct'] for c in ncap_cases if _code(c) == code})
               for code in ('CBNA', 'CBLA-AEB', 'CBLA-FCW')}
    assert impacts == {'CBNA': [10, 25, 50, 75, 90], 'CBLA-AEB': [10, 25, 50, 75],
                       'CBLA-FCW': [10, 25, 50, 75]}


def test_cases_are_marked_synthetic_with_the_protocol(ncap_cases: list[Case]) -> None:
    ids = [c.case_id for c in ncap_cases]
    assert len(set(ids)) == len(ids)
    labels = {'CBNA': 'CN', 'CBNAO': 'CN', 'CBFA': 'CF', 'CBLA': 'L'}
    for case in ncap_cases:
        assert case.case_id.startswith('SYN-ENCAP-')
        assert case.meta['synthetic'] is True and case.meta['population'] == 'euro_ncap'
        assert case.meta['protocol'] == PROTOCOL
        assert case.meta['fcw_criterion_ttc_s'] == FCW_CRITERION_TTC_S == 1.7
        expected = labels.get(case.meta['test']) or ('TL' if case.meta['turn'] == 'L' else 'TR')
        assert case.scenario == expected


def test_steady_speeds_and_no_original_braking(ncap_cases: list[Case]) -> None:
    for case in ncap_cases:
        assert case.original_brake_time is None
        assert case.n_samples == 501
        np.testing.assert_allclose(case.car.track.speed, case.meta['car_speed_kph'] * KPH,
                                   atol=1e-4)
        np.testing.assert_allclose(case.cyclist.track.speed,
                                   case.meta['cyclist_speed_kph'] * KPH, atol=1e-4)
        for track in (case.car.track, case.cyclist.track):
            moved = np.hypot(track.x[2:] - track.x[:-2], track.y[2:] - track.y[:-2]) / (2 * DT)
            np.testing.assert_allclose(moved, track.speed[1:-1], atol=0.02)
        assert (case.cyclist.length, case.cyclist.width) == (1.9, 0.5)
        if case.meta['test'] != 'CBTA':
            assert np.all(case.car.track.y == 0.0) and np.all(case.car.track.yaw == 0.0)


def test_first_contact_at_t0_only(ncap_cases: list[Case]) -> None:
    for case in ncap_cases:
        hit = core_contact(case)
        assert hit[-1] and not hit[:-1].any(), case.case_id
        every = slice(None)
        exact = shapely.intersects(shapely_boxes(case, 'car', every),
                                   shapely_boxes(case, 'cyclist', every))
        assert exact[-1] and not exact[:-1].any(), case.case_id


def test_impact_position_across_the_car_front(ncap_cases: list[Case]) -> None:
    """The bicycle's centre at the impact lies at the stated share of the car width, counted
    from the side the bicycle comes from, just ahead of the car front."""
    for case in ncap_cases:
        if case.meta['test'] == 'CBTA':
            continue
        car, cyc = case.car.track, case.cyclist.track
        width = case.car.width
        forward = cyc.x[-1] - car.x[-1]
        lateral = cyc.y[-1] - car.y[-1]
        share = case.meta['impact_pct'] / 100.0
        if case.meta['test'] == 'CBFA':
            expected = 0.5 * width - share * width  # from the left
        else:
            expected = -0.5 * width + share * width  # from the right (nearside)
        # t = 0 is the first sample after the touch: half a step of motion further on
        closing = case.car.track.speed[-1] * DT
        assert abs(lateral - expected) < case.cyclist.track.speed[-1] * DT, case.case_id
        reach = 0.5 * case.car.length + (0.95 if case.meta['test'] == 'CBLA' else 0.25)
        assert abs(forward - reach) < closing, case.case_id


def test_crossing_directions(ncap_cases: list[Case]) -> None:
    for case in ncap_cases:
        yaw = case.cyclist.track.yaw[-1]
        test = case.meta['test']
        if test in ('CBNA', 'CBNAO'):
            assert math.isclose(yaw, math.pi / 2, abs_tol=1e-6)  # from the right
        elif test == 'CBFA':
            assert math.isclose(yaw, -math.pi / 2, abs_tol=1e-6)  # from the left
        elif test == 'CBLA':
            assert math.isclose(yaw, 0.0, abs_tol=1e-6)


def test_cbnao_bicycle_is_hidden_by_two_parked_cars(ncap_cases: list[Case]) -> None:
    runs = [c for c in ncap_cases if c.meta['test'] == 'CBNAO']
    for case in runs:
        assert [o.kind for o in case.occluders] == ['parked_car', 'parked_car']
        polys = [shapely.Polygon(o.polygon) for o in case.occluders]
        for poly in polys:
            assert poly.bounds[3] < -0.5 * case.car.width  # right of the car's side
        car, cyc = case.car.track, case.cyclist.track
        sight = shapely.linestrings(np.stack([np.column_stack((car.x, car.y)),
                                              np.column_stack((cyc.x, cyc.y))], axis=1))
        blocked = np.zeros(case.n_samples, dtype=bool)
        for poly in polys:
            blocked |= shapely.intersects(poly, sight)
        assert blocked.any() and not blocked[-1], case.case_id
        # hidden early on, seen in the last moments: once visible, it stays visible
        first_seen = int(np.flatnonzero(~blocked)[-1])
        visible_from = int(np.flatnonzero(blocked)[-1]) + 1
        assert first_seen == case.n_samples - 1 and visible_from < case.n_samples
    assert not any(c.occluders for c in ncap_cases if c.meta['test'] != 'CBNAO')


def test_set_is_deterministic() -> None:
    first = generate_euro_ncap(10)
    again = generate_euro_ncap(10, seed=99)
    assert [c.case_id for c in first] == [c.case_id for c in again]
    for a, b in zip(first, again, strict=True):
        assert a.to_dict()['car'] == b.to_dict()['car']
        assert a.to_dict()['cyclist'] == b.to_dict()['cyclist']
