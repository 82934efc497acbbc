# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Helpers of the data tests: contact checks written against the core's box test and,
independently, shapely."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
import shapely

from fcw_ros.core.case import Case
from fcw_ros.core.geometry import box_corners, boxes_intersect


def core_contact(case: Case) -> NDArray[np.bool_]:
    """Box contact at every sample, by the core's separating-axis test."""
    car, cyc = case.car.track, case.cyclist.track
    return boxes_intersect(car.x, car.y, np.cos(car.yaw), np.sin(car.yaw),
                           case.car.length, case.car.width,
                           cyc.x, cyc.y, np.cos(cyc.yaw), np.sin(cyc.yaw),
                           case.cyclist.length, case.cyclist.width)


def shapely_boxes(case: Case, agent: str, index: slice | NDArray[np.int64]) -> NDArray[np.object_]:
    """Shapely polygons of one agent's box at the selected samples."""
    who = case.car if agent == 'car' else case.cyclist
    tr = who.track
    return shapely.polygons(box_corners(tr.x[index], tr.y[index], tr.yaw[index],
                                        who.length, who.width))
