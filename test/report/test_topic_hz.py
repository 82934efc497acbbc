# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``python -m fcw_ros.report.topic_hz``: the figures ros2 topic hz prints."""

from __future__ import annotations

import math

import pytest

from fcw_ros.report.topic_hz import rate_figures


def test_rate_figures_of_known_gaps() -> None:
    arrivals = [0.0, 0.01, 0.03, 0.04]          # gaps 0.01, 0.02, 0.01
    figures = rate_figures(arrivals)
    assert figures is not None
    assert figures.rate_hz == pytest.approx(3 / 0.04)
    assert (figures.min_s, figures.max_s, figures.window) == (pytest.approx(0.01),
                                                              pytest.approx(0.02), 4)
    mean = 0.04 / 3
    assert figures.std_s == pytest.approx(math.sqrt(
        ((0.01 - mean) ** 2 * 2 + (0.02 - mean) ** 2) / 3))
    assert figures.text().startswith('average rate: 75.000\n\tmin: 0.010s max: 0.020s')


def test_rate_figures_need_two_messages() -> None:
    assert rate_figures([]) is None and rate_figures([1.0]) is None
