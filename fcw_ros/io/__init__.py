# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Reading and writing the files of fcw_ros: case files (fcw-case/1) and importers.

The names below are imported on first use (PEP 562): importing one module of the package
(``fcw_ros.io.store``, ``fcw_ros.io.params_file``) does not load every reader, which is
start-up time of every command (issue 21).
"""

from __future__ import annotations

import importlib
from typing import Any, TYPE_CHECKING

if TYPE_CHECKING:
    from fcw_ros.io.cases import (
        CaseFormatError,
        error_record,
        ErrorRecord,
        iter_cases,
        load_cases,
        LoadResult,
        write_cases,
    )
    from fcw_ros.io.csv_import import load_csv_cases
    from fcw_ros.io.pcm import load_pcm_cases
    from fcw_ros.io.pose_bag import load_pose_bag, write_pose_bag

#: where each name of :data:`__all__` is defined
_HOMES = {
    'CaseFormatError': 'cases', 'ErrorRecord': 'cases', 'LoadResult': 'cases',
    'error_record': 'cases', 'iter_cases': 'cases', 'load_cases': 'cases',
    'write_cases': 'cases', 'load_csv_cases': 'csv_import', 'load_pcm_cases': 'pcm',
    'load_pose_bag': 'pose_bag', 'write_pose_bag': 'pose_bag',
}

__all__ = [
    'CaseFormatError',
    'ErrorRecord',
    'LoadResult',
    'error_record',
    'iter_cases',
    'load_cases',
    'load_csv_cases',
    'load_pcm_cases',
    'load_pose_bag',
    'write_cases',
    'write_pose_bag',
]


def __getattr__(name: str) -> Any:
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(importlib.import_module(f'{__name__}.{home}'), name)
    globals()[name] = value
    return value
