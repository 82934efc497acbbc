# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Fixtures of the data tests: the generated populations, built once per session."""

from __future__ import annotations

import fcntl
import functools
import os
from pathlib import Path
import pickle

import pytest

from fcw_ros.core.case import Case
from fcw_ros.data import crash_population, population
from fcw_ros.data.euro_ncap import generate_euro_ncap
from fcw_ros.data.population import DEFAULT_COUNT, DEFAULT_SEED, generate_population


@functools.cache
def _population(name: str, shared: Path | None) -> list[Case]:
    """A paper-like population (2261 cases, seed 2020), generated once per session.

    Under pytest-xdist (``shared``: the directory the workers' temporary directories share)
    the first worker that needs it generates it and leaves it there pickled, under a file
    lock; the others read it (0.2 s against 6 s).
    """
    spec = population.V1 if name == 'paper-v1' else crash_population.SPEC
    if shared is None:
        return generate_population(DEFAULT_COUNT, DEFAULT_SEED, spec=spec)
    stored = shared / f'population-{name}.pickle'
    with open(shared / f'population-{name}.lock', 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if stored.exists():
            cases: list[Case] = pickle.loads(stored.read_bytes())
            return cases
        cases = generate_population(DEFAULT_COUNT, DEFAULT_SEED, spec=spec)
        partial = stored.with_suffix('.partial')
        partial.write_bytes(pickle.dumps(cases))
        partial.replace(stored)
        return cases


def _shared_dir(factory: pytest.TempPathFactory) -> Path | None:
    """The directory shared by the xdist workers of this run (None: not under xdist)."""
    if 'PYTEST_XDIST_WORKER' not in os.environ:
        return None
    return factory.getbasetemp().parent


@pytest.fixture(scope='session', params=['paper-v1', 'paper-v2'])
def paper_cases(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
                ) -> list[Case]:
    """Both paper-like synthetic populations (2261 cases, seed 2020): the round-1
    generator and the one built on crash statistics; every consistency test runs on both."""
    return _population(request.param, _shared_dir(tmp_path_factory))


@pytest.fixture(scope='session')
def crash_cases(tmp_path_factory: pytest.TempPathFactory) -> list[Case]:
    """The population built on crash statistics (paper-v2), 2261 cases, seed 2020: the
    same list as paper_cases' paper-v2."""
    return _population('paper-v2', _shared_dir(tmp_path_factory))


@pytest.fixture(scope='session')
def ncap_cases() -> list[Case]:
    """The whole Euro NCAP set."""
    return generate_euro_ncap()
