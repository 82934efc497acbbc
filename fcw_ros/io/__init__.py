# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Reading and writing the files of fcw_ros: case files (fcw-case/1) and importers."""

from __future__ import annotations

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
