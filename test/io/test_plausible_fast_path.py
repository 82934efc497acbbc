# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""io.plausibility.surely_plausible, the short path of the load checks: True exactly when
case_warnings finds nothing, for every kind of road user and every limit, at and around it."""

from __future__ import annotations

from dataclasses import replace
import itertools

import numpy as np
import pytest

from fcw_ros.core.case import Agent, Track
from fcw_ros.core.testing import generate_cases
from fcw_ros.io.plausibility import case_warnings, LIMITS, surely_plausible

BASE = generate_cases(3, seed=5)


def _scaled_speed(agent: Agent, top: float) -> Agent:
    track = agent.track
    speed = track.speed * (top / max(float(track.speed.max()), 1e-9))
    return replace(agent, track=Track(track.t, track.x, track.y, track.yaw, speed))


def _variants() -> list:
    out = []
    for case, vru in itertools.product(BASE, ('cyclist', 'pedestrian', 'ptw', 'other')):
        for role in ('cyclist', 'car'):
            kind = 'car' if role == 'car' else (vru if vru in LIMITS else 'cyclist')
            (l_low, l_high), (w_low, w_high), v_max = LIMITS[kind]
            agent = getattr(case, role)
            for length, width, top in ((l_low, w_low, v_max), (l_high, w_high, v_max * 0.5),
                                       (l_low * 0.99, w_low, 1.0), (l_high * 1.01, w_high, 1.0),
                                       (l_low, w_low * 0.99, 1.0), (l_low, w_high * 1.01, 1.0),
                                       (l_low, w_low, v_max * 1.001), (4.5, 1.8, 1.0)):
                changed = _scaled_speed(replace(agent, length=length, width=width), top)
                out.append(replace(case, vru_type=vru, **{role: changed}))
    return out


@pytest.mark.parametrize('index', range(0, 3 * 4 * 2 * 8, 7))
def test_short_path_agrees_with_the_warnings(index: int) -> None:
    case = _variants()[index]
    assert surely_plausible(case) == (case_warnings(case) == [])


def test_short_path_agrees_on_every_variant() -> None:
    variants = _variants()
    verdicts = [(surely_plausible(c), case_warnings(c) == []) for c in variants]
    assert all(a == b for a, b in verdicts)
    assert any(a for a, _ in verdicts) and not all(a for a, _ in verdicts)   # both kinds
    assert np.isfinite([c.cyclist.track.speed.max() for c in variants]).all()
