# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Time-to-collision models of ``fcw.ttc`` (SPEC-models M2, SPEC-models-2 M9).

- ``ideal`` (the paper): ``TTC(t) = -t``, the reconstructed future is known;
- ``estimated``: at each sample both agents are predicted at constant velocity with constant
  yaw (car: centre, speed and yaw at t; cyclist: centre at t, velocity ``(p(t) - p(t - dt))
  / dt``, a forward difference on the first sample, yaw at t), and TTC is the first
  ``tau >= 0`` at which the two predicted boxes touch: :func:`first_contact`. Unlimited at
  the default ``fcw.horizon_s``; with another horizon a TTC beyond it is infinite;
- ``ctrv`` / ``ctra`` (M9): constant turn rate and velocity (and acceleration): each agent
  is advanced on the grid ``tau_j = j dt`` by the midpoint rule from its speed, yaw, yaw
  rate and (``ctra``) acceleration at t, and TTC is the first ``tau_j <= fcw.horizon_s``
  at which the predicted boxes touch: :func:`turn_rate_ttc`.

Every model also gives the length of the car's predicted path up to its TTC
(:meth:`TurnRate.path_length`...), the distance the brake threat number of M10 divides by.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import math

import numpy as np

from fcw_ros.core.case import Case, DT
from fcw_ros.core.geometry import BoolArray, CONTACT_TOL_M, wrap_angle
from fcw_ros.core.models.stages import FloatArray, IntArray, TTC

__all__ = ['Estimated', 'Ideal', 'Motion', 'TurnRate', 'estimated_ttc', 'first_contact',
           'original_path_length', 'predicted_offsets', 'turn_rate_ttc', 'turn_rate_ttc_at',
           'turn_rate_ttc_many']

#: |w dt| below which the closed forms of :func:`predicted_offsets` take their series limit.
_SMALL_TURN = 1e-9


def first_contact(dx: FloatArray, dy: FloatArray, wx: FloatArray, wy: FloatArray,
                  yaw_a: FloatArray, len_a: float, wid_a: float, yaw_b: FloatArray,
                  len_b: float, wid_b: float) -> FloatArray:
    """First time ``tau >= 0`` at which two translating rectangles touch (inf: never).

    Box A is centred at the origin with yaw ``yaw_a``; box B is centred at ``(dx, dy) +
    tau (wx, wy)`` with yaw ``yaw_b`` (the relative position and velocity of B). By the
    separating-axis theorem two rectangles overlap iff their projections overlap on each
    of the four edge normals; on axis n that holds for the ``tau`` with
    ``|d.n + tau w.n| <= r_A(n) + r_B(n)``, an interval (all tau, or none, when w.n = 0).
    The first contact is the start of the intersection of the four intervals, clipped to
    ``tau >= 0``. Every argument is an array over samples (or a scalar), vectorised.
    """
    ca, sa = np.cos(yaw_a), np.sin(yaw_a)
    cb, sb = np.cos(yaw_b), np.sin(yaw_b)
    axes_x = np.stack([ca, -sa, cb, -sb], axis=-1)
    axes_y = np.stack([sa, ca, sb, cb], axis=-1)
    # half extents of each box projected on each axis
    def extent(c: FloatArray, s: FloatArray, length: float, width: float) -> FloatArray:
        along = np.abs(c[..., None] * axes_x + s[..., None] * axes_y)
        across = np.abs(-s[..., None] * axes_x + c[..., None] * axes_y)
        result: FloatArray = 0.5 * length * along + 0.5 * width * across
        return result

    radius = extent(ca, sa, len_a, wid_a) + extent(cb, sb, len_b, wid_b)
    dist = np.asarray(dx)[..., None] * axes_x + np.asarray(dy)[..., None] * axes_y
    rate = np.asarray(wx)[..., None] * axes_x + np.asarray(wy)[..., None] * axes_y
    moving = rate != 0.0
    safe = np.where(moving, rate, 1.0)
    t1 = (-radius - dist) / safe
    t2 = (radius - dist) / safe
    inside = np.abs(dist) <= radius
    lo = np.where(moving, np.minimum(t1, t2), np.where(inside, -np.inf, np.inf))
    hi = np.where(moving, np.maximum(t1, t2), np.where(inside, np.inf, -np.inf))
    start = np.maximum(lo.max(axis=-1), 0.0)
    end = hi.min(axis=-1)
    out: FloatArray = np.where(start <= end, start, np.inf)
    return out


def _cyclist_velocity(case: Case) -> tuple[FloatArray, FloatArray]:
    """``(p_k - p_{k-1}) / dt`` per sample, a forward difference on the first (M2)."""
    cyc = case.cyclist.track
    vx = np.empty_like(cyc.x)
    vy = np.empty_like(cyc.y)
    vx[1:] = np.diff(cyc.x) / DT
    vy[1:] = np.diff(cyc.y) / DT
    if cyc.x.shape[0] > 1:
        vx[0], vy[0] = vx[1], vy[1]
    else:
        vx[0] = vy[0] = 0.0
    return vx, vy


def estimated_ttc(case: Case, horizon_s: float | None = None) -> FloatArray:
    """TTC_est at every sample of the case (s; inf where the prediction never touches).

    :param horizon_s: None: exact, unlimited (M2); else a TTC beyond it is inf (K2)
    """
    car = case.car.track
    cyc = case.cyclist.track
    vx, vy = _cyclist_velocity(case)
    wx = vx - car.speed * np.cos(car.yaw)
    wy = vy - car.speed * np.sin(car.yaw)
    out = first_contact(cyc.x - car.x, cyc.y - car.y, wx, wy, car.yaw, case.car.length,
                        case.car.width, cyc.yaw, case.cyclist.length, case.cyclist.width)
    if horizon_s is not None:
        out[out > horizon_s] = np.inf
    return out


def _forward(diff: FloatArray) -> FloatArray:
    """Backward differences per sample, the first sample taking the forward one."""
    out = np.empty(diff.shape[0] + 1)
    out[1:] = diff
    out[0] = diff[0]
    return out


@dataclass(frozen=True)
class Motion:
    """The M9 state of one agent at every sample (arrays of equal length).

    :param v: speed (m/s): the car's ``speed``; the cyclist's ``|p_k - p_{k-1}| / dt``
    :param psi: yaw (rad)
    :param w: yaw rate ``wrap(yaw_k - yaw_{k-1}) / dt`` (rad/s)
    :param a: acceleration ``(v_k - v_{k-1}) / dt`` (m/s^2; zeros for ``ctrv``)

    Differences are backward, the first sample taking the forward one; a one-sample track
    has ``w = a = 0`` (and a cyclist ``v = 0``).
    """

    v: FloatArray
    psi: FloatArray
    w: FloatArray
    a: FloatArray

    @classmethod
    def of(cls, x: FloatArray, y: FloatArray, yaw: FloatArray, speed: FloatArray | None, *,
           accel: bool) -> Motion:
        """The state from a track (``speed`` None: differenced from the positions)."""
        n = x.shape[0]
        psi = np.asarray(yaw, dtype=np.float64)
        if n < 2:
            v = np.zeros(n) if speed is None else np.asarray(speed, dtype=np.float64)
            return cls(v, psi, np.zeros(n), np.zeros(n))
        v = (_forward(np.hypot(np.diff(x), np.diff(y)) / DT) if speed is None
             else np.asarray(speed, dtype=np.float64))
        w = _forward(wrap_angle(np.diff(psi)) / DT)
        a = _forward(np.diff(v) / DT) if accel else np.zeros(n)
        return cls(v, psi, w, a)

    def take(self, index: IntArray) -> Motion:
        """The samples ``index``."""
        return Motion(self.v[index], self.psi[index], self.w[index], self.a[index])

    def moving_steps(self) -> FloatArray:
        """Steps with ``v + a (i + 1/2) dt > 0`` (inf when the speed never reaches 0)."""
        with np.errstate(divide='ignore', invalid='ignore'):
            count = np.where(self.a < 0.0, np.ceil(self.v / (-self.a * DT) - 0.5), np.inf)
        out: FloatArray = np.maximum(count, 0.0)
        return out


def predicted_offsets(motion: Motion, steps: IntArray, *, accel: bool
                      ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Displacement ``p_j - p_0`` and yaw ``yaw_j`` after ``j = steps`` midpoint-rule steps.

    The sum ``p_j - p_0 = dt sum_{i<j} v_i e^{i psi_i}``, with ``v_i = max(0, v + a (i +
    1/2) dt)`` and ``psi_i = psi + w (i + 1/2) dt``, in closed form: with ``theta = w dt``
    and ``m = min(j, the steps with v_i > 0)``, ``sum_{i<m} e^{i psi_i} = e^{i(psi + m
    theta / 2)} sin(m theta / 2) / sin(theta / 2)`` and (summation by parts)
    ``sum_{i<m} (i + 1/2) e^{i psi_i} = e^{i psi} ((m - 1/2) e^{i m theta} - e^{i (m - 1)
    theta / 2} sin(m theta / 2) / sin(theta / 2) + 1/2) / (2 i sin(theta / 2))``; for
    ``|theta| < 1e-9`` their series limits ``m e^{i psi}`` and ``e^{i psi} (m^2 / 2 + i
    theta m (4 m^2 - 1) / 12)``. ``yaw_j = psi + w j dt``. ``motion`` and ``steps``
    broadcast (``motion`` arrays may carry a trailing axis of length 1).
    """
    theta = motion.w * DT
    turning = np.abs(theta) >= _SMALL_TURN
    half = np.where(turning, np.sin(0.5 * theta), 1.0)
    m = (np.minimum(steps, motion.moving_steps()) if accel else steps).astype(np.float64)
    ratio = np.where(turning, np.sin(0.5 * m * theta) / half, m)
    chord = motion.psi + 0.5 * m * theta
    scale = DT * motion.v * ratio
    dx = scale * np.cos(chord)
    dy = scale * np.sin(chord)
    if accel:
        turn = ((m - 0.5) * np.exp(1j * m * theta) - ratio * np.exp(0.5j * (m - 1.0) * theta)
                + 0.5) / (2j * half)
        straight = 0.5 * m * m + 1j * theta * m * (4.0 * m * m - 1.0) / 12.0
        weighted = np.exp(1j * motion.psi) * np.where(turning, turn, straight)
        dx = dx + DT * DT * motion.a * weighted.real
        dy = dy + DT * DT * motion.a * weighted.imag
    yaw = motion.psi + motion.w * steps * DT
    return dx, dy, yaw


def predicted_path_length(motion: Motion, steps: IntArray, *, accel: bool) -> FloatArray:
    """``sum_{i<j} dt v_i`` for ``j = steps`` (the length of the predicted path, m)."""
    if not accel:
        out: FloatArray = DT * motion.v * steps
        return out
    m = np.minimum(steps, motion.moving_steps())
    length: FloatArray = DT * (m * motion.v + 0.5 * DT * motion.a * m * m)
    return length


def _separation(dx: FloatArray, dy: FloatArray, ca: FloatArray, sa: FloatArray,
                cb: FloatArray, sb: FloatArray, a_hl: float, a_hw: float, b_hl: float,
                b_hw: float) -> FloatArray:
    """The largest gap between the projections of two boxes on their four edge normals.

    ``<= 0`` iff the boxes touch or overlap (the test of
    :func:`fcw_ros.core.geometry.boxes_intersect`, same expressions); when positive, a lower
    bound on the distance between the boxes (a projection does not lengthen distances).
    """
    c = np.abs(ca * cb + sa * sb)
    s = np.abs(ca * sb - sa * cb)
    gap_1 = np.abs(dx * ca + dy * sa) - (a_hl + b_hl * c + b_hw * s)
    gap_2 = np.abs(dy * ca - dx * sa) - (a_hw + b_hl * s + b_hw * c)
    gap_3 = np.abs(dx * cb + dy * sb) - (b_hl + a_hl * c + a_hw * s)
    gap_4 = np.abs(dy * cb - dx * sb) - (b_hw + a_hl * s + a_hw * c)
    out: FloatArray = np.maximum(np.maximum(gap_1, gap_2), np.maximum(gap_3, gap_4))
    return out


def _step_velocity(motion: Motion, steps: IntArray, *, accel: bool
                   ) -> tuple[FloatArray, FloatArray]:
    """The velocity of step ``j`` (from ``p_j`` to ``p_{j+1}``)."""
    speed = np.maximum(0.0, motion.v + motion.a * (steps + 0.5) * DT) if accel else motion.v
    heading = motion.psi + motion.w * (steps + 0.5) * DT
    return speed * np.cos(heading), speed * np.sin(heading)


def _bounds(mover: Motion, rider: Motion, half: FloatArray, *, horizon_s: float,
            limit_s: float | None) -> tuple[int, FloatArray, FloatArray]:
    """The last step tested and the two bounds of the conservative advancement per sample:
    ``spin`` (the speed the rotation gives a corner) and ``q`` (half a step times the bound
    of how fast the relative velocity changes); see :func:`turn_rate_ttc_many`."""
    last = round(horizon_s / DT)
    if limit_s is not None:
        last = min(last, math.floor(limit_s / DT + 1e-9))
    spin = (np.abs(mover.w) * np.hypot(half[0], half[1])
            + np.abs(rider.w) * np.hypot(half[2], half[3]))
    top_car = np.maximum(mover.v, mover.v + mover.a * horizon_s)
    top_cyc = np.maximum(rider.v, rider.v + rider.a * horizon_s)
    q: FloatArray = 0.5 * DT * (np.abs(mover.a) + np.abs(rider.a) + top_car * np.abs(mover.w)
                                + top_cyc * np.abs(rider.w))
    return last, spin, q


def _advance(mover: Motion, rider: Motion, start: FloatArray, half: FloatArray,
             spin: FloatArray, q: FloatArray, steps: IntArray, *, accel: bool, last: int
             ) -> tuple[BoolArray, IntArray]:
    """One pass of the conservative advancement at step ``steps``: whether the predicted
    boxes touch there, and the first later step at which they can (``> last``: none).

    Every value depends on its own element only, so testing one sample at many steps gives
    bit for bit what testing it at each of those steps among other samples gives.
    """
    ax, ay, a_yaw = predicted_offsets(mover, steps, accel=accel)
    bx, by, b_yaw = predicted_offsets(rider, steps, accel=accel)
    a_hl, a_hw, b_hl, b_hw = half
    gap = _separation(start[0] + bx - ax, start[1] + by - ay, np.cos(a_yaw), np.sin(a_yaw),
                      np.cos(b_yaw), np.sin(b_yaw), a_hl, a_hw, b_hl, b_hw)
    hit: BoolArray = gap <= CONTACT_TOL_M
    avx, avy = _step_velocity(mover, steps, accel=accel)
    bvx, bvy = _step_velocity(rider, steps, accel=accel)
    b = np.hypot(bvx - avx, bvy - avy) + spin
    reach = np.maximum(gap - CONTACT_TOL_M, 0.0) / DT
    with np.errstate(divide='ignore', invalid='ignore', over='ignore'):
        bq = b - q
        root = np.sqrt(bq * bq + 4.0 * q * reach)
        # the root of q n^2 + (b - q) n = reach, in its cancellation-free form
        n = np.where(q > 0.0, np.where(bq >= 0.0, 2.0 * reach / (root + bq),
                                       (root - bq) / (2.0 * q)), reach / b)
        advance = np.ceil(n * (1.0 - 1e-9) - 1e-6)
    advance = np.where(np.isnan(advance), np.inf, np.maximum(advance, 1.0))
    after: IntArray = steps + np.minimum(advance, last + 1).astype(np.int64)
    return hit, after


def _first_contacts(mover: Motion, rider: Motion, start: FloatArray, half: FloatArray, *,
                    accel: bool, horizon_s: float, limit_s: float | None) -> FloatArray:
    """The conservative advancement of :func:`turn_rate_ttc_many` over samples: the car's and
    the cyclist's M9 states, their relative start ``(2, n)`` and box half sizes ``(4, n)``
    (car length, width, cyclist length, width)."""
    last, spin, q_all = _bounds(mover, rider, half, horizon_s=horizon_s, limit_s=limit_s)
    out = np.full(mover.v.shape[0], np.inf)
    todo = np.arange(mover.v.shape[0])
    steps = np.zeros(todo.shape[0], dtype=np.int64)
    while todo.shape[0]:
        hit, after = _advance(mover.take(todo), rider.take(todo), start[:, todo], half[:, todo],
                              spin[todo], q_all[todo], steps, accel=accel, last=last)
        out[todo[hit]] = steps[hit] * DT
        keep = ~hit & (after <= last)
        todo, steps = todo[keep], after[keep]
    return out


def _first_contact_one(mover: Motion, rider: Motion, start: FloatArray, half: FloatArray, *,
                       accel: bool, horizon_s: float, limit_s: float | None) -> float:
    """:func:`_first_contacts` of one sample: :func:`_advance` at every step up to the last
    in one pass, then the same walk over its values (a stream step's TTC: a few passes of
    one element each cost more than one pass over every step)."""
    last, spin, q = _bounds(mover, rider, half, horizon_s=horizon_s, limit_s=limit_s)
    steps = np.arange(max(last, 0) + 1, dtype=np.int64)
    hit, after = _advance(mover, rider, start, half, spin, q, steps, accel=accel, last=last)
    step = 0
    while True:
        if hit[step]:
            return float(steps[step] * DT)
        step = int(after[step])
        if step > last:
            return math.inf


def turn_rate_ttc_at(car_x: FloatArray, car_y: FloatArray, car_yaw: FloatArray,
                     car_speed: FloatArray, cyc_x: FloatArray, cyc_y: FloatArray,
                     cyc_yaw: FloatArray, car_size: tuple[float, float],
                     cyc_size: tuple[float, float], *, accel: bool, horizon_s: float,
                     limit_s: float | None = None) -> float:
    """The M9 TTC at the last of a few consecutive samples (a stream node's step).

    The arrays hold the track up to the current sample: two samples for ``ctrv``, three for
    ``ctra`` (the cyclist's acceleration differences two differenced speeds) give the value
    :func:`turn_rate_ttc` has at that sample of the whole track (fewer: the first samples of
    a track, where the whole track's forward difference needs the next sample).

    >>> t = np.array([-0.02, -0.01, 0.0])
    >>> turn_rate_ttc_at(10.0 * t, 0.0 * t, 0.0 * t, 10.0 + 0.0 * t, 20.0 + 0.0 * t,
    ...                  0.0 * t, 0.0 * t, (4.0, 1.8), (1.9, 0.5), accel=False, horizon_s=5.0)
    1.71
    """
    mover = Motion.of(np.asarray(car_x, dtype=np.float64), np.asarray(car_y, dtype=np.float64),
                      np.asarray(car_yaw, dtype=np.float64), np.asarray(car_speed,
                                                                       dtype=np.float64),
                      accel=accel)
    rider = Motion.of(np.asarray(cyc_x, dtype=np.float64), np.asarray(cyc_y, dtype=np.float64),
                      np.asarray(cyc_yaw, dtype=np.float64), None, accel=accel)
    now = np.array([mover.v.shape[0] - 1])
    start = np.array([[float(cyc_x[-1]) - float(car_x[-1])],
                      [float(cyc_y[-1]) - float(car_y[-1])]])
    half = 0.5 * np.array([[car_size[0]], [car_size[1]], [cyc_size[0]], [cyc_size[1]]])
    return _first_contact_one(mover.take(now), rider.take(now), start, half, accel=accel,
                              horizon_s=horizon_s, limit_s=limit_s)


def turn_rate_ttc(case: Case, *, accel: bool, horizon_s: float,
                  limit_s: float | None = None) -> FloatArray:
    """TTC of M9 (``ctrv``, with ``accel`` ``ctra``) at every sample of the case (s, inf: none).

    :func:`turn_rate_ttc_many` of the one case (the same values).
    """
    return turn_rate_ttc_many([case], accel=accel, horizon_s=horizon_s, limit_s=limit_s)[0]


def turn_rate_ttc_many(cases: Sequence[Case], *, accel: bool, horizon_s: float,
                       limit_s: float | None = None) -> list[FloatArray]:
    """TTC of M9 (``ctrv``, with ``accel`` ``ctra``) at every sample of each case (inf: none).

    Every sample of every case at once: the first step ``j <= horizon / dt`` at which the
    two predicted boxes touch (:func:`predicted_offsets`, :func:`_separation`; touching: a
    gap of at most :data:`~fcw_ros.core.geometry.CONTACT_TOL_M`, as the outcome test, so
    that the exact touching a case has at its first contact, which a constant motion
    predicts again on the grid, is not left to the last bit of rounding), found by
    conservative advancement. From a step j where the boxes are apart by ``gap`` (a lower
    bound of their distance), no contact can come before ``j + n`` with ``dt (n b + q n (n
    - 1)) >= gap - tol``: b bounds the relative speed at step j plus the speed the rotation
    gives a corner (``|v_rel(j)| + |w_car| r_car + |w_cyc| r_cyc``, r the half diagonals),
    ``2 q / dt`` bounds how fast the relative velocity changes (``|a_car| + |a_cyc| +
    v_max,car |w_car| + v_max,cyc |w_cyc|``). Each pass tests every unresolved sample at its
    next possible step, so a sample needs a few box tests, not ``horizon / dt``. Each value
    depends on its own sample only: a case gets the same series alone or among others.

    :param accel: ``ctra`` (the acceleration of each agent) instead of ``ctrv``
    :param horizon_s: the prediction horizon (s, a multiple of dt)
    :param limit_s: when given, a TTC beyond it is reported as inf (for decisions that only
        compare the TTC with thresholds up to ``limit_s``; values up to it are exact)
    """
    if not cases:
        return []
    sizes = [case.car.track.x.shape[0] for case in cases]

    def joined(values: list[FloatArray]) -> FloatArray:
        out: FloatArray = np.concatenate(values) if len(values) > 1 else values[0]
        return out

    def motion(parts: list[Motion]) -> Motion:
        return Motion(joined([m.v for m in parts]), joined([m.psi for m in parts]),
                      joined([m.w for m in parts]), joined([m.a for m in parts]))

    def per_sample(values: list[float]) -> FloatArray:
        return np.repeat(np.asarray(values, dtype=np.float64), sizes)

    mover = motion([Motion.of(c.car.track.x, c.car.track.y, c.car.track.yaw, c.car.track.speed,
                              accel=accel) for c in cases])
    rider = motion([Motion.of(c.cyclist.track.x, c.cyclist.track.y, c.cyclist.track.yaw, None,
                              accel=accel) for c in cases])
    half = np.stack([per_sample([0.5 * c.car.length for c in cases]),
                     per_sample([0.5 * c.car.width for c in cases]),
                     per_sample([0.5 * c.cyclist.length for c in cases]),
                     per_sample([0.5 * c.cyclist.width for c in cases])])
    start = np.stack([joined([c.cyclist.track.x - c.car.track.x for c in cases]),
                      joined([c.cyclist.track.y - c.car.track.y for c in cases])])
    out = _first_contacts(mover, rider, start, half, accel=accel, horizon_s=horizon_s,
                          limit_s=limit_s)
    return np.split(out, np.cumsum(sizes)[:-1])


def original_path_length(case: Case) -> FloatArray:
    """The car's arc length from each sample to t = 0 along its original path (m)."""
    car = case.car.track
    steps = np.hypot(np.diff(car.x), np.diff(car.y))
    out: FloatArray = np.concatenate((np.cumsum(steps[::-1])[::-1], [0.0]))
    return out


@dataclass(frozen=True)
class Ideal:
    """``TTC(t) = -t`` (SPEC 3)."""

    ideal: bool = True

    def ttc(self, case: object, horizon_s: float | None, limit_s: float | None = None
            ) -> FloatArray:
        """``-t`` at every sample."""
        assert isinstance(case, Case)
        out: FloatArray = -case.t
        return out

    def ttc_many(self, cases: Sequence[object], horizon_s: float | None,
                 limit_s: float | None = None) -> list[FloatArray]:
        """:meth:`ttc` of each case."""
        return [self.ttc(case, horizon_s, limit_s) for case in cases]

    def path_length(self, case: object, ttc: FloatArray) -> FloatArray:
        """The car's arc length to the original contact (:func:`original_path_length`)."""
        assert isinstance(case, Case)
        return original_path_length(case)


@dataclass(frozen=True)
class Estimated:
    """Constant-velocity prediction, exact first contact (:func:`estimated_ttc`)."""

    ideal: bool = False

    def ttc(self, case: object, horizon_s: float | None, limit_s: float | None = None
            ) -> FloatArray:
        """:func:`estimated_ttc` of the case (``limit_s`` unused: exact and cheap)."""
        assert isinstance(case, Case)
        return estimated_ttc(case, horizon_s)

    def ttc_many(self, cases: Sequence[object], horizon_s: float | None,
                 limit_s: float | None = None) -> list[FloatArray]:
        """:meth:`ttc` of each case."""
        return [self.ttc(case, horizon_s, limit_s) for case in cases]

    def path_length(self, case: object, ttc: FloatArray) -> FloatArray:
        """``v_car TTC``: the straight predicted path (inf TTC: inf)."""
        assert isinstance(case, Case)
        finite = np.isfinite(ttc)
        out: FloatArray = np.where(finite, case.car.track.speed * np.where(finite, ttc, 0.0),
                                   np.inf)
        return out


@dataclass(frozen=True)
class TurnRate:
    """Constant turn rate and velocity (``ctrv``) or acceleration (``ctra``), M9."""

    accel: bool
    ideal: bool = False

    def ttc(self, case: object, horizon_s: float | None, limit_s: float | None = None
            ) -> FloatArray:
        """:func:`turn_rate_ttc` of the case."""
        assert isinstance(case, Case) and horizon_s is not None
        return turn_rate_ttc(case, accel=self.accel, horizon_s=horizon_s, limit_s=limit_s)

    def ttc_many(self, cases: Sequence[object], horizon_s: float | None,
                 limit_s: float | None = None) -> list[FloatArray]:
        """:func:`turn_rate_ttc_many` of the cases."""
        assert all(isinstance(case, Case) for case in cases) and horizon_s is not None
        return turn_rate_ttc_many([case for case in cases if isinstance(case, Case)],
                                  accel=self.accel, horizon_s=horizon_s, limit_s=limit_s)

    def path_length(self, case: object, ttc: FloatArray) -> FloatArray:
        """The length of the car's predicted path up to the TTC (inf TTC: inf)."""
        assert isinstance(case, Case)
        car = case.car.track
        mover = Motion.of(car.x, car.y, car.yaw, car.speed, accel=self.accel)
        finite = np.isfinite(ttc)
        steps = np.rint(np.where(finite, ttc, 0.0) / DT).astype(np.int64)
        out = predicted_path_length(mover, steps, accel=self.accel)
        out[~finite] = np.inf
        return out


TTC.register('ideal', lambda _value: Ideal())
TTC.register('estimated', lambda _value: Estimated())
TTC.register('ctrv', lambda _value: TurnRate(False))
TTC.register('ctra', lambda _value: TurnRate(True))
