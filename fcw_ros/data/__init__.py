# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Case data: SYNTHETIC case generators and the trajectory-based scenario classifier.

- :mod:`fcw_ros.data.population`: a paper-like car-to-cyclist population;
- :mod:`fcw_ros.data.euro_ncap`: the Euro NCAP car-to-bicyclist test scenarios;
- :mod:`fcw_ros.data.classify`: CN, CF, L, TL, TR or OTHER from the trajectories;
- :mod:`fcw_ros.data.generate`: the ``generate`` executable and the cached default data.

Every generated case is synthetic: its id starts with ``SYN-`` and its ``meta`` holds
``{"synthetic": true, "population": ..., "seed": ...}``.
"""

from __future__ import annotations

from fcw_ros.data.classify import classify_case, classify_cases, confusion_matrix
from fcw_ros.data.euro_ncap import generate_euro_ncap, iter_euro_ncap
from fcw_ros.data.population import generate_population, iter_population, scenario_counts


def __getattr__(name: str) -> object:
    # the cache helpers live in the module of the ``generate`` executable; importing it
    # lazily keeps ``python -m fcw_ros.data.generate`` free of runpy warnings
    if name in ('default_population_path', 'ensure_default_population'):
        from fcw_ros.data import generate  # noqa: PLC0415 (lazy on purpose, see above)
        return getattr(generate, name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')

__all__ = [
    'classify_case',
    'classify_cases',
    'confusion_matrix',
    'default_population_path',
    'ensure_default_population',
    'generate_euro_ncap',
    'generate_population',
    'iter_euro_ncap',
    'iter_population',
    'scenario_counts',
]
