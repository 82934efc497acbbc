# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Static sight obstructions of the synthetic crashes: parked cars, vehicles, buildings,
hedges, placed in a road frame (station along a reference path, lateral offset).

Every candidate footprint is checked against the swept boxes of both road users over
the whole pre-crash track (with a clearance): an obstacle the car or the cyclist would
have driven through is moved away along the road, step by step, and dropped if no
position within a few metres is clear.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np
from numpy.typing import NDArray
import shapely

from fcw_ros.core.case import Track
from fcw_ros.core.geometry import box_corners
from fcw_ros.data.motion import Path

__all__ = ['Obstacles', 'RoadFrame', 'crossing_station']

FloatArray = NDArray[np.float64]
CLEARANCE = 0.3
"""Smallest distance (m) between an obstacle and either road user's box."""


@dataclass(frozen=True, eq=False)
class RoadFrame:
    """Station/lateral coordinates along a reference path (lateral positive to the left)."""

    path: Path

    def point(self, station: float, lateral: float) -> tuple[float, float]:
        x, y, heading = self.path.pose(np.array([station]))
        h = float(heading[0])
        return (float(x[0]) - lateral * math.sin(h), float(y[0]) + lateral * math.cos(h))

    def heading(self, station: float) -> float:
        return float(self.path.pose(np.array([station]))[2][0])

    def quad(self, s0: float, s1: float, d0: float, d1: float) -> FloatArray:
        """The footprint between stations ``s0 < s1`` and laterals ``d0``, ``d1``."""
        pts = [self.point(s0, d0), self.point(s1, d0), self.point(s1, d1), self.point(s0, d1)]
        ring = np.array(pts, dtype=np.float64)
        area2 = float(np.sum(ring[:, 0] * np.roll(ring[:, 1], -1)
                             - np.roll(ring[:, 0], -1) * ring[:, 1]))
        return ring if area2 > 0 else ring[::-1].copy()

    def local(self, x: float, y: float, near_station: float) -> tuple[float, float]:
        """Station and lateral of a point, in the tangent frame at ``near_station``."""
        ox, oy = self.point(near_station, 0.0)
        h = self.heading(near_station)
        dx, dy = x - ox, y - oy
        return (near_station + dx * math.cos(h) + dy * math.sin(h),
                -dx * math.sin(h) + dy * math.cos(h))


def crossing_station(frame: RoadFrame, track: Track, lateral: float,
                     near_station: float) -> float | None:
    """Station at which a (roughly straight) track crosses the line at ``lateral``.

    Uses the tangent frame at ``near_station``; None if the track never crosses it.
    """
    ox, oy = frame.point(near_station, 0.0)
    h = frame.heading(near_station)
    dx, dy = track.x[::10] - ox, track.y[::10] - oy
    st = near_station + dx * math.cos(h) + dy * math.sin(h)
    lat = -dx * math.sin(h) + dy * math.cos(h) - lateral
    change = np.flatnonzero(np.sign(lat[1:]) != np.sign(lat[:-1]))
    if change.size == 0:
        return None
    i = int(change[-1])
    w = lat[i] / (lat[i] - lat[i + 1])
    return float(st[i] + w * (st[i + 1] - st[i]))


class Obstacles:
    """Collects the occluders of one case, refusing any that block a road user.

    :param car: the car's sampled track (design frame)
    :param car_size: (length, width) of the car
    :param cyclist: the cyclist's sampled track (design frame)
    :param cyclist_size: (length, width) of the cyclist box
    """

    def __init__(self, car: Track, car_size: tuple[float, float], cyclist: Track,
                 cyclist_size: tuple[float, float]):
        self._agents = (car, car_size, cyclist, cyclist_size)
        self._tree: shapely.STRtree | None = None
        self.items: list[tuple[str, str, FloatArray]] = []
        self._count: dict[str, int] = {}

    def _boxes(self) -> shapely.STRtree:
        if self._tree is None:
            car, car_size, cyclist, cyclist_size = self._agents
            step = slice(None, None, 2)
            car_boxes = shapely.polygons(box_corners(car.x[step], car.y[step], car.yaw[step],
                                                     *car_size))
            cyc_boxes = shapely.polygons(box_corners(cyclist.x[step], cyclist.y[step],
                                                     cyclist.yaw[step], *cyclist_size))
            self._tree = shapely.STRtree(np.concatenate((car_boxes, cyc_boxes)))
        return self._tree

    def clear(self, ring: FloatArray) -> bool:
        """True if the footprint keeps :data:`CLEARANCE` from both road users and others."""
        poly = shapely.Polygon(ring)
        if not poly.is_valid or poly.area <= 0.0:
            return False
        if self._boxes().query(poly, predicate='dwithin', distance=CLEARANCE).size:
            return False
        return all(not shapely.Polygon(other).intersects(poly) for _, _, other in self.items)

    def add(self, kind: str, candidates: Sequence[FloatArray]) -> bool:
        """Keep the first clear candidate footprint; False if none is clear."""
        for ring in candidates:
            if self.clear(ring):
                n = self._count.get(kind, 0) + 1
                self._count[kind] = n
                self.items.append((f'{kind.replace("_", "-")}-{n}', kind, ring))
                return True
        return False

    def add_along(self, kind: str, frame: RoadFrame, s_end: float, length: float,
                  d0: float, d1: float, *, direction: float = -1.0, step: float = 0.5,
                  tries: int = 12) -> float | None:
        """Place a footprint ending at station ``s_end`` (or starting there when
        ``direction > 0``), moving it away by ``step`` until clear.

        :returns: the station of its far end (to chain a row of parked cars), or None
        """
        for k in range(tries):
            near = s_end + direction * k * step
            far = near + direction * length
            s0, s1 = min(near, far), max(near, far)
            if self.add(kind, [frame.quad(s0, s1, d0, d1)]):
                return far
        return None
