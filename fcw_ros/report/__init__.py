# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Results a person can look at: the sweep report (figures, tables, report.md/html), bird's-eye
renders of one case, and viewer-ready MCAP bags of chosen cases.

Submodules: :mod:`~fcw_ros.report.style` (one plotting style), :mod:`~fcw_ros.report.tables`
(the sweep's tables indexed, derived tables, the paper's numbers),
:mod:`~fcw_ros.report.figures`, :mod:`~fcw_ros.report.document` (Markdown / HTML),
:mod:`~fcw_ros.report.report` (``report`` executable), :mod:`~fcw_ros.report.render`
(``render`` executable), :mod:`~fcw_ros.report.playback` (one case as a scene over time,
shared by the renders and the bags) and :mod:`~fcw_ros.report.scenes` (viewer MCAP).
Importing this package imports none of them (matplotlib and rosbags load only when used).
"""

from __future__ import annotations

__all__ = ['document', 'figures', 'playback', 'render', 'report', 'scenes', 'style', 'tables']
