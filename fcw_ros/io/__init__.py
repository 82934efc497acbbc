# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Reading and writing the files of fcw_ros: case files (fcw-case/1) and importers."""

from __future__ import annotations

from fcw_ros.io.cases import (
    CaseFormatError,
    ErrorRecord,
    error_record,
    iter_cases,
    load_cases,
    LoadResult,
    write_cases,
)

__all__ = [
    'CaseFormatError',
    'ErrorRecord',
    'LoadResult',
    'error_record',
    'iter_cases',
    'load_cases',
    'write_cases',
]
