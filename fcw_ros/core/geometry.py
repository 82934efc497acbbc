# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Vectorised planar geometry: angles, oriented boxes, lines of sight.

Every function takes numpy arrays (or scalars that broadcast) and returns arrays of a
fixed dtype; nothing here knows about cases.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray
import shapely

__all__ = [
    'wrap_angle',
    'unwrap_shortest',
    'box_corners',
    'boxes_intersect',
    'circumradius',
    'CONTACT_TOL_M',
    'prepared_polygons',
    'segments_blocked',
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

#: Gap (m) up to which two boxes count as touching: far below any physical scale, far
#: above the rounding of coordinates of tens of metres (~1e-14 m).
CONTACT_TOL_M = 1e-9


def wrap_angle(angle: ArrayLike) -> FloatArray:
    """Wrap angles (rad) to (-pi, pi].

    :param angle: angles in rad
    """
    wrapped = np.mod(np.asarray(angle, dtype=np.float64) + np.pi, 2.0 * np.pi) - np.pi
    return np.where(wrapped <= -np.pi, np.pi, wrapped)


def unwrap_shortest(yaw: FloatArray) -> FloatArray:
    """Continuous headings: each step taken along the shortest arc.

    :param yaw: headings (rad), one per sample
    """
    if yaw.shape[0] == 0:
        return yaw.astype(np.float64)
    steps = wrap_angle(np.diff(yaw))
    unwrapped: FloatArray = yaw[0] + np.concatenate(([0.0], np.cumsum(steps)))
    return unwrapped


def box_corners(x: ArrayLike, y: ArrayLike, yaw: ArrayLike, length: float,
                width: float) -> FloatArray:
    """Corners of oriented boxes, shape (n, 4, 2), counter-clockwise from front-left.

    :param x: centre x (m)
    :param y: centre y (m)
    :param yaw: heading of the long axis (rad)
    :param length: box length along the heading (m)
    :param width: box width (m)
    """
    x_arr, y_arr, yaw_arr = np.broadcast_arrays(np.asarray(x, dtype=np.float64),
                                                np.asarray(y, dtype=np.float64),
                                                np.asarray(yaw, dtype=np.float64))
    cos, sin = np.cos(yaw_arr), np.sin(yaw_arr)
    half_l, half_w = 0.5 * length, 0.5 * width
    local = np.array([[half_l, half_w], [-half_l, half_w], [-half_l, -half_w],
                      [half_l, -half_w]])
    out = np.empty((*x_arr.shape, 4, 2))
    for i, (fwd, left) in enumerate(local):
        out[..., i, 0] = x_arr + fwd * cos - left * sin
        out[..., i, 1] = y_arr + fwd * sin + left * cos
    return out


def circumradius(length: float, width: float) -> float:
    """Half the diagonal of a box: the radius of the circle through its corners.

    :param length: box length (m)
    :param width: box width (m)
    """
    return 0.5 * float(np.hypot(length, width))


def boxes_intersect(ax: FloatArray, ay: FloatArray, a_cos: FloatArray, a_sin: FloatArray,
                    a_length: float, a_width: float,
                    bx: FloatArray, by: FloatArray, b_cos: FloatArray, b_sin: FloatArray,
                    b_length: float, b_width: float, tol: float = 0.0) -> BoolArray:
    """Separating-axis test of oriented boxes, element by element; touching counts.

    Two rectangles are disjoint iff one of the four edge normals separates their
    projections. Boxes are closed sets, so equal projection bounds do not separate.
    With ``tol > 0`` the first box is grown by ``tol`` on every side, so a gap of about
    ``tol`` counts as touching: the outcome test uses :data:`CONTACT_TOL_M`, so that boxes
    that touch exactly (as at the first contact of a case) are not at the mercy of
    rounding in the last bit. Locate first contacts with the exact test (``tol = 0``).
    Headings are given by their cosine and sine (computed once by the caller).

    :param ax: centre x of the first boxes (m)
    :param ay: centre y of the first boxes (m)
    :param a_cos: cosine of the yaw of the first boxes
    :param a_sin: sine of the yaw of the first boxes
    :param a_length: length of the first box (m)
    :param a_width: width of the first box (m)
    :param bx: centre x of the second boxes (m)
    :param by: centre y of the second boxes (m)
    :param b_cos: cosine of the yaw of the second boxes
    :param b_sin: sine of the yaw of the second boxes
    :param b_length: length of the second box (m)
    :param b_width: width of the second box (m)
    :param tol: contact tolerance (m), 0 for the exact test
    """
    a_hl, a_hw = 0.5 * a_length + tol, 0.5 * a_width + tol
    b_hl, b_hw = 0.5 * b_length, 0.5 * b_width
    ca, sa, cb, sb = a_cos, a_sin, b_cos, b_sin
    dx = bx - ax
    dy = by - ay
    # |cos| and |sin| of the relative heading
    c = np.abs(ca * cb + sa * sb)
    s = np.abs(ca * sb - sa * cb)
    ok = np.abs(dx * ca + dy * sa) <= a_hl + b_hl * c + b_hw * s
    ok &= np.abs(dy * ca - dx * sa) <= a_hw + b_hl * s + b_hw * c
    ok &= np.abs(dx * cb + dy * sb) <= b_hl + a_hl * c + a_hw * s
    ok &= np.abs(dy * cb - dx * sb) <= b_hw + a_hl * s + a_hw * c
    return np.asarray(ok, dtype=np.bool_)


def prepared_polygons(polygons: Sequence[FloatArray]) -> list[tuple[shapely.Polygon,
                                                                    FloatArray]]:
    """Shapely polygons, prepared for repeated predicates, with their bounds.

    :param polygons: footprints as (n, 2) arrays of x, y
    """
    out = []
    for ring in polygons:
        poly = shapely.Polygon(ring)
        shapely.prepare(poly)
        out.append((poly, np.asarray(poly.bounds, dtype=np.float64)))
    return out


def segments_blocked(sx: FloatArray, sy: FloatArray, px: FloatArray, py: FloatArray,
                     polygons: Sequence[tuple[shapely.Polygon, FloatArray]]) -> BoolArray:
    """Whether each closed segment S-P meets any polygon (boundary included).

    A bounding-box prefilter selects the segments that can meet a polygon; only those
    become shapely LineStrings and get the exact test.

    :param sx: segment start x (the sensor)
    :param sy: segment start y
    :param px: segment end x (the target)
    :param py: segment end y
    :param polygons: output of :func:`prepared_polygons`
    """
    blocked = np.zeros(np.shape(sx), dtype=np.bool_)
    if not polygons:
        return blocked
    lo_x, hi_x = np.minimum(sx, px), np.maximum(sx, px)
    lo_y, hi_y = np.minimum(sy, py), np.maximum(sy, py)
    near = [(hi_x >= b[0]) & (lo_x <= b[2]) & (hi_y >= b[1]) & (lo_y <= b[3])
            for _, b in polygons]
    idx = np.flatnonzero(np.logical_or.reduce(near))
    if idx.size == 0:
        return blocked
    coords = np.empty((idx.size, 2, 2))
    coords[:, 0, 0] = sx[idx]
    coords[:, 0, 1] = sy[idx]
    coords[:, 1, 0] = px[idx]
    coords[:, 1, 1] = py[idx]
    lines = shapely.linestrings(coords)
    hit = np.zeros(idx.size, dtype=np.bool_)
    for (poly, _), cand in zip(polygons, near, strict=True):
        sub = np.flatnonzero(cand[idx] & ~hit)
        if sub.size:
            hit[sub] = shapely.intersects(poly, lines[sub])
    blocked[idx] = hit
    return blocked
