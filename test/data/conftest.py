# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Fixtures of the data tests: the generated populations, built once per session."""

from __future__ import annotations

import pytest

from fcw_ros.core.case import Case
from fcw_ros.data.euro_ncap import generate_euro_ncap
from fcw_ros.data.population import DEFAULT_COUNT, DEFAULT_SEED, generate_population


@pytest.fixture(scope='session')
def paper_cases() -> list[Case]:
    """The default synthetic population: 2261 cases, seed 2020."""
    return generate_population(DEFAULT_COUNT, DEFAULT_SEED)


@pytest.fixture(scope='session')
def ncap_cases() -> list[Case]:
    """The whole Euro NCAP set."""
    return generate_euro_ncap()
